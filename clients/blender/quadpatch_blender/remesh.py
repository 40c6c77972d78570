"""The mesh side of Remesh Faces: the selected faces as a patch network (every face a patch,
its vertices the corners, its edges the curves), and the server's welded quad mesh built in
their place. Nothing here talks to the server; every check that can fail runs before the mesh
is touched, so an error leaves it as it was.

The border of a partial selection (edges between a selected and an unselected face):
- 'KEEP' (default): each border edge stays one edge (its count is fixed at 1, what the face
  outside has), so the faces outside are not changed and meet the new mesh edge to edge;
- 'SUBDIVIDE': border edges get the counts the edge length asks for, like every other edge;
  the new vertices are inserted into the faces outside too (their edge is split), so the mesh
  stays connected and those faces gain vertices (a quad next to the border may become an
  N-gon).
Edges of the mesh's own boundary (one face, selected) always follow the edge length.
"""

import bmesh

from .fill import FillError

# An automatic edge length divides the selection's mean edge length by this (with no border
# kept; see Network.automatic_edge_length).
AUTO_DIVISIONS = 3
MAX_SIDES = 16
# The answer's network vertices must sit where the mesh has them (relative to the selection's
# size): the server keeps them, so a larger distance means an answer for another request.
POSITION_TOLERANCE = 1e-6


class Network:
    """The selected faces of `bm` as a patch network.

    `faces`: the selected faces (patch i is faces[i]); `verts`: their vertices (network vertex
    i); `border`: the unordered vertex-index pairs (into `verts`) of edges between a selected and
    an unselected face; `boundary`: pairs of edges with one face only (the mesh's own border).
    """

    def __init__(self, bm):
        faces = [f for f in bm.faces if f.select]
        if not faces:
            raise FillError("no face is selected: select the faces to remesh (a cage, or a "
                            "region of a model)")
        for f in faces:
            if len(f.verts) > MAX_SIDES:
                raise FillError(f"face {f.index} has {len(f.verts)} sides; a patch may have at "
                                f"most {MAX_SIDES}: split it (Knife, or Connect Vertex Path) "
                                "or deselect it")
        self.faces = faces
        index = {}
        self.verts = []
        for f in faces:
            for v in f.verts:
                if v not in index:
                    index[v] = len(self.verts)
                    self.verts.append(v)
        self.index = index
        self.patches = [[index[v] for v in f.verts] for f in faces]
        selected = set(faces)
        self.edges = {}
        for f in faces:
            for e in f.edges:
                self.edges[frozenset(index[v] for v in e.verts)] = e
        self.border = set()
        self.boundary = set()
        for pair, e in self.edges.items():
            outside = [g for g in e.link_faces if g not in selected]
            inside = len(e.link_faces) - len(outside)
            if len(e.link_faces) > 2:
                a, b = (v.index for v in e.verts)
                raise FillError(f"the edge between vertices {a} and {b} has "
                                f"{len(e.link_faces)} faces: Remesh Faces needs a manifold "
                                "selection (every edge in at most two faces)")
            if outside:
                self.border.add(pair)
            elif inside == 1:
                self.boundary.add(pair)

    def mean_edge_length(self):
        lengths = [e.calc_length() for e in self.edges.values()]
        return sum(lengths) / len(lengths)

    def automatic_edge_length(self, border_mode):
        """Edge Length 0: with the border kept, the border edges' mean length (the new mesh as
        dense as the faces around it); else the selection's mean edge length / AUTO_DIVISIONS."""
        if border_mode == 'KEEP' and self.border:
            lengths = [self.edges[pair].calc_length() for pair in self.border]
            return sum(lengths) / len(lengths)
        return self.mean_edge_length() / AUTO_DIVISIONS

    def request(self, edge_length, border_mode):
        """The body of POST /v1/network (without the options the operator adds)."""
        body = {
            "vertices": [list(v.co) for v in self.verts],
            "patches": self.patches,
            "edge_length": edge_length,
        }
        if border_mode == 'KEEP' and self.border:
            body["fixed"] = [{"ends": sorted(pair), "count": 1} for pair in sorted(
                self.border, key=sorted)]
        return body

    def face_name(self, field):
        """'face 12' for a field 'patches[3]...' of the server's error, else None."""
        if not field or not field.startswith("patches["):
            return None
        try:
            i = int(field[len("patches["):field.index("]")])
        except ValueError:
            return None
        return f"face {self.faces[i].index}" if 0 <= i < len(self.faces) else None


def _check_answer(net, answer, border_mode):
    """The answer's parts the build uses, checked: (positions, faces, curves)."""
    mesh = answer.get("mesh") or {}
    positions = mesh.get("vertices")
    faces = mesh.get("faces")
    curves = answer.get("counts")
    patches = answer.get("patches")
    if not isinstance(positions, list) or not isinstance(faces, list) or not isinstance(
            curves, list) or not isinstance(patches, list):
        raise FillError("the server's answer has no mesh (mesh.vertices, mesh.faces), counts or "
                        "patches")
    n = len(net.verts)
    if len(positions) < n or len(patches) != len(net.faces):
        raise FillError(f"the server's answer has {len(positions)} vertices and {len(patches)} "
                        f"patches for {n} network vertices and {len(net.faces)} faces")
    scale = max(1e-12, net.mean_edge_length())
    for i, v in enumerate(net.verts):
        p = positions[i]
        if max(abs(p[d] - v.co[d]) for d in range(3)) > POSITION_TOLERANCE * max(1.0, scale):
            raise FillError(f"the server's answer moved network vertex {i} (mesh vertex "
                            f"{v.index}): it does not answer this selection")
    for f in faces:
        if len(f) != 4 or len(set(f)) != 4 or any(not (0 <= x < len(positions)) for x in f):
            raise FillError(f"the server's answer has a face {f} that is not a quad")
    by_pair = {}
    for c in curves:
        a, b = c["ends"]
        count = int(c["count"])
        first = int(c.get("first_vertex", 0))
        if count > 1 and not (n <= first and first + count - 1 <= len(positions)):
            raise FillError(f"the server's answer places curve {a}-{b}'s vertices outside its "
                            "mesh")
        by_pair[frozenset((a, b))] = (a, b, count, first)
    missing = [p for p in net.edges if p not in by_pair]
    if missing:
        a, b = sorted(missing[0])
        raise FillError(f"the server's answer has no count for the edge {a}-{b}")
    if border_mode == 'KEEP':
        for pair in net.border:
            if by_pair[pair][2] != 1:
                raise FillError("the server's answer changed a border edge's count")
    total = 0
    for p in patches:
        first, count = p["faces"]
        if first != total:
            raise FillError("the server's answer lists the patches' faces out of order")
        total += count
    if total != len(faces):
        raise FillError(f"the server's patches hold {total} faces, its mesh {len(faces)}")
    return positions, faces, by_pair, patches


def apply(bm, net, answer, border_mode, progress=None):
    """Replaces the selected faces by the answer's mesh; returns the new faces. FillError
    (mesh untouched) when the answer does not fit the selection."""
    positions, faces, curves, patches = _check_answer(net, answer, border_mode)
    n = len(net.verts)
    vmap = {i: v for i, v in enumerate(net.verts)}
    selected = set(net.faces)
    # A new face on old vertices only must not be one of the faces that stay.
    for f in faces:
        if all(x < n for x in f):
            existing = bm.faces.get([vmap[x] for x in f])
            if existing is not None and existing not in selected:
                raise FillError("the new mesh would duplicate the face "
                                f"{existing.index} outside the selection")
    attributes = [(f.material_index, f.smooth) for f in net.faces]
    old_edges = set(net.edges.values())
    if progress:
        progress(0.1)
    # The border edges that get vertices: split them (the faces outside gain the vertices).
    for pair in net.border:
        a, b, count, first = curves[pair]
        if count <= 1:
            continue
        edge = net.edges[pair]
        start, end = net.verts[a], net.verts[b]
        current = edge
        for k in range(count - 1):
            remaining = count - k
            _, new_vert = bmesh.utils.edge_split(current, start, 1.0 / remaining)
            new_vert.co = positions[first + k]
            vmap[first + k] = new_vert
            current = bm.edges.get([new_vert, end])
            start = new_vert
            old_edges.add(current)
    bmesh.ops.delete(bm, geom=list(net.faces), context='FACES_ONLY')
    for vid, co in enumerate(positions):
        if vid not in vmap:
            vmap[vid] = bm.verts.new(co)
    new_faces = []
    step = max(1, len(faces) // 20)
    for p, patch in enumerate(patches):
        first, count = patch["faces"]
        material, smooth = attributes[p]
        for i in range(first, first + count):
            face = bm.faces.new([vmap[x] for x in faces[i]])
            face.material_index = material
            face.smooth = smooth
            new_faces.append(face)
            if progress and len(new_faces) % step == 0:
                progress(0.1 + 0.85 * len(new_faces) / len(faces))
    loose = [e for e in old_edges if e.is_valid and not e.link_faces]
    if loose:
        bmesh.ops.delete(bm, geom=loose, context='EDGES')
    for seq in (bm.verts, bm.edges, bm.faces):
        for item in seq:
            item.select = False
    for face in new_faces:
        face.select = True
        for e in face.edges:
            e.select = True
        for v in face.verts:
            v.select = True
    bm.normal_update()
    for seq in (bm.verts, bm.edges, bm.faces):
        seq.index_update()
    return new_faces
