"""The mesh side of the add-on: the loop from the selection, the ring outside it, and the
answer built into the mesh (bmesh). Nothing here talks to the server; every check that can
fail runs before the mesh is touched, so an error leaves it as it was."""

import math

import bmesh

from . import geometry as geo

CORNER_GROUP = "quadpatch_corners"
# Where the surface around the loop rises more steeply than this from the loop's plane (the
# wall of a cylinder around its end cap), it is a crease: the fill starts flat there instead
# of continuing the wall.
DEFAULT_CREASE_DEGREES = 60.0


class FillError(Exception):
    """A selection or answer the add-on cannot fill; the message says what to do."""


class Loop:
    """The boundary to fill: `verts` in the fill's orientation (the new faces run
    counter-clockwise around the loop seen along `normal`), `face` the N-gon being replaced
    (None for a hole), `edges` the loop's edges (edges[i] joins verts[i] and verts[i + 1])."""

    def __init__(self, verts, edges, face):
        self.verts = verts
        self.edges = edges
        self.face = face
        self.points = [tuple(v.co) for v in verts]
        self.normal = geo.plane_normal(self.points)

    def rotated(self, start):
        """The same loop starting at index `start`."""
        out = Loop.__new__(Loop)
        out.verts = geo.rotate(self.verts, start)
        out.edges = geo.rotate(self.edges, start)
        out.face = self.face
        out.points = geo.rotate(self.points, start)
        out.normal = self.normal
        return out


def _walk(edges):
    """The vertices of one closed chain of `edges` in order, starting at the lowest index and
    stepping to its lower-indexed neighbour; FillError when they are not one closed loop."""
    around = {}
    for e in edges:
        for v in e.verts:
            around.setdefault(v, []).append(e)
    for v, es in around.items():
        if len(es) != 2:
            what = "ends an open chain" if len(es) == 1 else f"has {len(es)} selected edges"
            raise FillError(f"the selection is not one closed loop: vertex {v.index} {what}. "
                            "Select the edges around one hole (Alt+click its border) or one face")
    start = min(around, key=lambda v: v.index)
    first = min(around[start], key=lambda e: e.other_vert(start).index)
    verts, chain = [start], [first]
    v, e = first.other_vert(start), first
    while v is not start:
        verts.append(v)
        e = around[v][0] if around[v][1] is e else around[v][1]
        chain.append(e)
        v = e.other_vert(v)
    if len(chain) != len(edges):
        raise FillError(f"the selection is not one closed loop: {len(edges)} edges form more than "
                        f"one loop (one has {len(chain)} edges). Select the edges of one hole")
    return verts, chain


def _runs_along(face, a, b):
    """True when `face` traverses its edge a-b from a to b."""
    for corner in face.loops:
        if corner.vert is a:
            return corner.link_loop_next.vert is b
    return False


def find_loop(bm):
    """The loop to fill from the selection: one selected face (an N-gon to replace), or
    selected edges forming one closed loop whose edges have at most one face each (a hole)."""
    faces = [f for f in bm.faces if f.select]
    edges = [e for e in bm.edges if e.select]
    if len(faces) == 1 and all(e in set(faces[0].edges) for e in edges):
        face = faces[0]
        verts = list(face.verts)  # the face's own winding: the new faces keep it
        ring = list(face.edges)
        by_pair = {frozenset(e.verts): e for e in ring}
        chain = [by_pair[frozenset((verts[i], verts[(i + 1) % len(verts)]))]
                 for i in range(len(verts))]
        return Loop(verts, chain, face)
    if faces:
        raise FillError(f"{len(faces)} faces are selected: select one face (an N-gon to replace) "
                        "or only the edges around one hole")
    if not edges:
        raise FillError("nothing is selected: select the edges around one hole (Alt+click its "
                        "border) or one face")
    for e in edges:
        if len(e.link_faces) > 1:
            a, b = e.verts
            raise FillError(f"the edge between vertices {a.index} and {b.index} has "
                            f"{len(e.link_faces)} faces: select the border of a hole (edges with "
                            "at most one face) or one face")
    verts, chain = _walk(edges)
    # The new faces must run along each loop edge opposite to the face already there.
    along = against = 0
    for i, e in enumerate(chain):
        a, b = verts[i], verts[(i + 1) % len(verts)]
        for f in e.link_faces:
            if _runs_along(f, a, b):
                along += 1
            else:
                against += 1
    if along > against:
        verts = [verts[0]] + verts[:0:-1]
        chain = chain[::-1]
    return Loop(verts, chain, None)


def corner_group_indices(obj, bm, loop):
    """Loop indices of the vertices in the vertex group `quadpatch_corners`, or None when the
    object has no such group."""
    group = obj.vertex_groups.get(CORNER_GROUP)
    if group is None:
        return None
    layer = bm.verts.layers.deform.active
    if layer is None:
        return []
    return [i for i, v in enumerate(loop.verts)
            if v[layer].get(group.index, 0.0) > 0.0]


def ring_points(loop, crease_degrees=DEFAULT_CREASE_DEGREES):
    """One point just outside the loop per loop vertex (in the loop's order), or None when
    the loop has nothing around it (a free-standing loop).

    The point is the mean of the vertex's neighbours outside the fill (the far ends of its
    edges that have faces and are neither loop edges nor edges of the face replaced; a loose
    edge left inside the hole does not count). Where there is none,
    where it is not outward of the loop, or where the surface there rises outward from the
    loop's plane by more than `crease_degrees` (a crease such as a cylinder's rim; measured as
    the server does, geometry.outward_slope), a point in the plane, straight outward, stands
    in, so the fill starts flat there. Returns (points, how many got the stand-in).
    """
    n = len(loop.verts)
    loop_edges = set(loop.edges)
    face_edges = set(loop.face.edges) if loop.face else set()
    normal = loop.normal
    found = 0
    out = []
    flat = 0
    lengths = [e.calc_length() for e in loop.edges]
    for i, v in enumerate(loop.verts):
        outside = [e.other_vert(v) for e in v.link_edges
                   if e not in loop_edges and e not in face_edges and e.link_faces]
        p = loop.points[i]
        ring = None
        chord = geo.sub(loop.points[(i + 1) % n], loop.points[i - 1])
        outward = geo.normalized(geo.cross(chord, normal))
        if outside:
            found += 1
            ring = tuple(sum(o.co[d] for o in outside) / len(outside) for d in range(3))
            slope = geo.outward_slope(chord, geo.sub(ring, p), normal, outward)
            if slope is None or math.degrees(math.atan(abs(slope))) > crease_degrees:
                ring = None
        if ring is None:
            flat += 1
            h = 0.5 * (lengths[i] + lengths[i - 1])
            ring = geo.add(p, geo.scale(outward, h))
        out.append(ring)
    if found == 0:
        return None, n
    return out, flat


def _common_attributes(loop):
    """Material index and smooth flag for the new faces: those of the face replaced, else the
    most common among the faces along the loop."""
    if loop.face is not None:
        return loop.face.material_index, loop.face.smooth
    seen = {}
    for e in loop.edges:
        for f in e.link_faces:
            key = (f.material_index, f.smooth)
            seen[key] = seen.get(key, 0) + 1
    if not seen:
        return 0, False
    return max(seen.items(), key=lambda kv: kv[1])[0]


def boundary_ids(mesh):
    """The answer's boundary vertex ids in order from corner 0."""
    out = []
    for side in mesh["sides"]:
        out.extend(side[:-1])
    return out


def apply(bm, loop, result):
    """Builds the answer into `bm`: the loop's vertices are reused for the boundary, interior
    vertices and faces are added, the face replaced (if any) is removed, the new faces are
    selected. Returns the new faces. FillError (mesh untouched) when the answer does not fit."""
    mesh = result.get("mesh") or {}
    positions = mesh.get("vertices") or []
    faces = mesh.get("faces") or []
    ids = boundary_ids(mesh)
    n = len(loop.verts)
    if len(ids) != n or len(set(ids)) != n:
        raise FillError(f"the server's answer has {len(ids)} boundary vertices for a loop of {n}")
    vmap = {vid: loop.verts[p] for p, vid in enumerate(ids)}
    loop_pairs = {frozenset((loop.verts[i], loop.verts[(i + 1) % n])) for i in range(n)}
    for f in faces:
        if len(f) not in (3, 4) or len(set(f)) != len(f) or any(
                not (0 <= x < len(positions)) for x in f):
            raise FillError(f"the server's answer has a face {f} that is not a triangle or quad")
        if not all(x in vmap for x in f):
            continue
        verts = [vmap[x] for x in f]
        existing = bm.faces.get(verts)
        if existing is not None and existing is not loop.face:
            raise FillError("the fill would duplicate an existing face on vertices "
                            + ", ".join(str(v.index) for v in verts))
    for f in faces:
        k = len(f)
        for j in range(k):
            a, b = f[j], f[(j + 1) % k]
            if a in vmap and b in vmap:
                pair = frozenset((vmap[a], vmap[b]))
                if pair in loop_pairs:
                    continue
                edge = bm.edges.get(list(pair))
                if edge is not None and sum(g is not loop.face for g in edge.link_faces) >= 2:
                    raise FillError(f"the fill would add a third face to the edge between "
                                    f"vertices {vmap[a].index} and {vmap[b].index}; choose other "
                                    "corners")
    material, smooth = _common_attributes(loop)
    if loop.face is not None:
        bmesh.ops.delete(bm, geom=[loop.face], context='FACES_ONLY')
    for vid, co in enumerate(positions):
        if vid not in vmap:
            vmap[vid] = bm.verts.new(co)
    new_faces = []
    for f in faces:
        face = bm.faces.new([vmap[x] for x in f])
        face.material_index = material
        face.smooth = smooth
        new_faces.append(face)
    for seq in (bm.verts, bm.edges, bm.faces):
        for item in seq:
            item.select = False
    # Select exactly the new faces (no flush: an old face whose edges are all on the loop
    # would be selected with them).
    for face in new_faces:
        face.select = True
        for e in face.edges:
            e.select = True
        for v in face.verts:
            v.select = True
    bm.normal_update()
    for seq in (bm.verts, bm.edges, bm.faces):  # scripts after us read valid indices
        seq.index_update()
    return new_faces
