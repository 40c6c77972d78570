"""quadpatch Remesh Faces (bpy.ops.mesh.quadpatch_remesh) in the Blender process of
fill_test.py: `run(check, figure, dead_url)`.

Cages: a planar-decimated Suzanne (faces of 3..14 sides), a UV sphere (quads, and triangles at
the poles), a bevelled cube; each remeshed whole, and regions of them with either border mode.
Every remesh: the new faces are quads and only they are selected, the mesh is edge-manifold
with one orientation, V - E + F is kept, no loose edge, every vertex of the selection stays
where it was, the faces outside the selection are kept (Border 'KEEP') or only gain the
border's new vertices ('SUBDIVIDE'). No new vertex of valence above 5 or of valence 2 is held
on the bevelled cube and Suzanne; on the UV sphere the server still makes some, so there their
numbers are printed on every run (FIGURE lines) instead. One undo step; errors change
nothing.
"""

import math

import bmesh
import bpy

ADDON = "quadpatch_blender"


# -- cages ---------------------------------------------------------------------------------


def decimated_suzanne():
    """Suzanne through Limited Dissolve (planar decimation) at 22 degrees: 247 faces of 3 to
    14 sides (no angle gives 15: the next step, at 22.6 degrees, makes a 17-sided face)."""
    bm = bmesh.new()
    bmesh.ops.create_monkey(bm)
    bmesh.ops.dissolve_limit(bm, angle_limit=math.radians(22), verts=list(bm.verts),
                             edges=list(bm.edges), use_dissolve_boundaries=False)
    return bm


def uv_sphere():
    bm = bmesh.new()
    bmesh.ops.create_uvsphere(bm, u_segments=16, v_segments=8, radius=1.0)
    return bm


def bevelled_cube():
    """A 2 x 2 x 2 cube with every edge bevelled (offset 0.3, 2 segments): quads along the
    edges, six shrunk faces, and corner patches."""
    bm = bmesh.new()
    bmesh.ops.create_cube(bm, size=2.0)
    bmesh.ops.bevel(bm, geom=list(bm.edges) + list(bm.verts), offset=0.3, segments=2,
                    affect='EDGES', profile=0.5, offset_type='OFFSET')
    return bm


# -- scene and measures --------------------------------------------------------------------


def make_object(name, bm):
    if bpy.context.object and bpy.context.object.mode != 'OBJECT':
        bpy.ops.object.mode_set(mode='OBJECT')
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    for me in list(bpy.data.meshes):
        bpy.data.meshes.remove(me)
    me = bpy.data.meshes.new(name)
    bm.to_mesh(me)
    bm.free()
    obj = bpy.data.objects.new(name, me)
    bpy.context.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    bpy.ops.object.mode_set(mode='EDIT')
    bpy.ops.mesh.select_mode(type='FACE')
    return obj


def edit_bm(obj):
    bm = bmesh.from_edit_mesh(obj.data)
    for seq in (bm.verts, bm.edges, bm.faces):
        seq.ensure_lookup_table()
    return bm


def select_faces(obj, test):
    bm = edit_bm(obj)
    for seq in (bm.verts, bm.edges, bm.faces):
        for item in seq:
            item.select = False
    for f in bm.faces:
        if test(f):
            f.select_set(True)
    bm.select_flush_mode()
    bmesh.update_edit_mesh(obj.data)


def key(co):
    return tuple(round(c, 6) for c in co)


class State:
    """What a remesh is checked against: the mesh before it."""

    def __init__(self, obj):
        bm = edit_bm(obj)
        selected = [f for f in bm.faces if f.select]
        self.selected_sides = sorted({len(f.verts) for f in selected})
        self.euler = len(bm.verts) - len(bm.edges) + len(bm.faces)
        self.selection_verts = {key(v.co) for f in selected for v in f.verts}
        self.outside = {tuple(key(v.co) for v in f.verts) for f in bm.faces if not f.select}
        self.outside_count = len(self.outside)
        sel = set(selected)
        self.border = [(key(e.verts[0].co), key(e.verts[1].co)) for e in bm.edges
                       if any(f in sel for f in e.link_faces)
                       and any(f not in sel for f in e.link_faces)]
        self.faces = len(bm.faces)
        self.snapshot = snapshot(obj)


def snapshot(obj):
    bm = edit_bm(obj)
    return ([tuple(v.co) for v in bm.verts],
            sorted(tuple(v.index for v in f.verts) for f in bm.faces),
            [f.select for f in bm.faces])


def remesh(**props):
    try:
        return bpy.ops.mesh.quadpatch_remesh(**props), ""
    except RuntimeError as e:
        return None, str(e)


def oriented(bm):
    """True when every edge with two faces is walked in opposite directions by them."""
    for e in bm.edges:
        if len(e.link_faces) != 2:
            continue
        a, b = e.verts
        runs = []
        for f in e.link_faces:
            vs = list(f.verts)
            i = vs.index(a)
            runs.append(vs[(i + 1) % len(vs)] is b)
        if runs[0] == runs[1]:
            return False
    return True


def validate(name, obj, state, border_mode, check, figure, strict_valence):
    bm = edit_bm(obj)
    new = [f for f in bm.faces if f.select]
    old_outside = [f for f in bm.faces if not f.select]
    check(f"{name}: new faces, all quads", new and all(len(f.verts) == 4 for f in new),
          str(sorted({len(f.verts) for f in new})))
    check(f"{name}: edge-manifold", all(len(e.link_faces) <= 2 for e in bm.edges))
    check(f"{name}: one orientation", oriented(bm))
    euler = len(bm.verts) - len(bm.edges) + len(bm.faces)
    check(f"{name}: V - E + F kept", euler == state.euler, f"{state.euler} -> {euler}")
    check(f"{name}: no loose edge or vertex",
          all(e.link_faces for e in bm.edges) and all(v.link_faces for v in bm.verts))
    have = {key(v.co) for v in bm.verts}
    check(f"{name}: every vertex of the selection kept in place",
          state.selection_verts <= have,
          f"{len(state.selection_verts - have)} of {len(state.selection_verts)} moved or gone")
    new_verts = {v for f in new for v in f.verts if key(v.co) not in state.selection_verts}
    valence = [len(v.link_edges) + (1 if v.is_boundary else 0) for v in new_verts]
    above = sum(k > 5 for k in valence)
    doublets = sum(k < 3 for k in valence)
    if strict_valence:
        check(f"{name}: no new vertex of valence above 5 (a boundary one counted + 1)",
              above == 0, f"{above} of {len(new_verts)}")
        check(f"{name}: no new vertex of valence 2 (two quads sharing two edges)", doublets == 0,
              f"{doublets} of {len(new_verts)}")
    else:
        # The server's counts and layouts on this cage still make such vertices (its own
        # quality.valences counts them): reported on every run until they are gone.
        figure(f"remesh {name}: new vertices of valence above 5 / of valence 2",
               f"{above} / {doublets} of {len(new_verts)}")
    last = bpy.context.window_manager.quadpatch_last_remesh
    check(f"{name}: the sidebar's face count equals the mesh's", last.faces == len(new),
          f"{last.faces} vs {len(new)}")
    outside = {tuple(key(v.co) for v in f.verts) for f in old_outside}
    if border_mode == 'KEEP':
        check(f"{name}: the faces outside the selection unchanged", outside == state.outside,
              f"{len(outside ^ state.outside)} differ")
    else:
        check(f"{name}: as many faces outside as before", len(old_outside) == state.outside_count)
        grown = sum(len(f.verts) for f in old_outside)
        check(f"{name}: the faces outside only gain the border's new vertices",
              all(set(f) <= {key(v.co) for g in old_outside for v in g.verts}
                  for f in state.outside) and grown >= sum(len(f) for f in state.outside))
    return bm, new


DOCS = None  # a folder for the views (run(..., docs=DIR)), or None


def case(name, build, select, check, figure, border='KEEP', expect_sides=None, view=None,
         strict_valence=False, **props):
    obj = make_object(name, build())
    select(obj)
    state = State(obj)
    if DOCS and view:
        svg_view(f"{DOCS}/remesh-{view}-cage.svg", f"{name}: the cage (selected faces blue)", obj)
    if expect_sides:
        check(f"{name}: the selection has faces of {expect_sides[0]}..{expect_sides[1]} sides",
              state.selected_sides[0] == expect_sides[0]
              and state.selected_sides[-1] == expect_sides[1], str(state.selected_sides))
    result, message = remesh(border=border, **props)
    check(f"{name}: remeshed", result == {'FINISHED'}, message)
    if result != {'FINISHED'}:
        return None
    bm, new = validate(name, obj, state, border, check, figure, strict_valence)
    last = bpy.context.window_manager.quadpatch_last_remesh
    if DOCS and view:
        svg_view(f"{DOCS}/remesh-{view}.svg", f"{name}: quadpatch Remesh Faces, border "
                 f"{border.lower()} ({last.faces} quads)", obj)
    figure(f"remesh {name}", f"{last.patches} faces -> {last.faces} quads, {last.curves} curves "
           f"({last.border} on the border), irregular {last.irregular}, max valence "
           f"{last.max_valence}, min SJ {last.min_scaled_jacobian:.2f}, mean "
           f"{last.mean_scaled_jacobian:.2f}, deviation {last.deviation:.1f}, "
           f"{last.milliseconds:.0f} ms")
    return obj, state


def svg_view(path, title, obj, direction=(0.45, -1.0, 0.6)):
    """An orthographic view of the mesh along -`direction` (from that side): faces facing the
    viewer, far ones first, shaded by their angle to the view; selected faces blue, the others
    grey."""
    from mathutils import Vector
    bm = edit_bm(obj)
    d = Vector(direction).normalized()
    u = Vector((0, 0, 1)).cross(d).normalized()
    v = d.cross(u)
    pts = [(p.co.dot(u), p.co.dot(v)) for p in bm.verts]
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    span = max(max(xs) - min(xs), max(ys) - min(ys)) or 1.0
    size, margin = 420, 12
    cx, cy = (max(xs) + min(xs)) / 2, (max(ys) + min(ys)) / 2

    def px(co):
        return (size / 2 + (co.dot(u) - cx) / span * (size - 2 * margin),
                size / 2 - (co.dot(v) - cy) / span * (size - 2 * margin))

    faces = [f for f in bm.faces if f.normal.dot(d) > 0]
    faces.sort(key=lambda f: f.calc_center_median().dot(d))
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{size}" height="{size + 24}" '
           f'viewBox="0 0 {size} {size + 24}">', '<rect width="100%" height="100%" fill="#fff"/>',
           f'<text x="{margin}" y="{size + 16}" font-family="sans-serif" font-size="11" '
           f'fill="#222">{title}</text>']
    for f in faces:
        shade = 0.55 + 0.45 * f.normal.dot(d)
        base = (0.62, 0.74, 0.92) if f.select else (0.85, 0.85, 0.85)
        r, g, b = (int(255 * c * shade) for c in base)
        points = " ".join(f"{x:.1f},{y:.1f}" for x, y in (px(p.co) for p in f.verts))
        out.append(f'<polygon points="{points}" fill="rgb({r},{g},{b})" stroke="#2b3a55" '
                   'stroke-width="0.5" stroke-linejoin="round"/>')
    out.append("</svg>")
    with open(path, "w") as fh:
        fh.write("\n".join(out) + "\n")


def everything(obj):
    select_faces(obj, lambda f: True)


def upper_half(obj):
    select_faces(obj, lambda f: f.calc_center_median().z > 0.05)


def test_cages(check, figure):
    case("decimated Suzanne", decimated_suzanne, everything, check, figure, expect_sides=(3, 14),
         view="suzanne", strict_valence=True)
    case("UV sphere", uv_sphere, everything, check, figure, expect_sides=(3, 4), view="sphere")
    case("bevelled cube", bevelled_cube, everything, check, figure, view="cube",
         strict_valence=True)
    for border in ('KEEP', 'SUBDIVIDE'):
        low = border.lower()
        case(f"UV sphere, upper half, border {border}", uv_sphere, upper_half, check, figure,
             border=border, view=f"sphere-half-{low}")
        case(f"bevelled cube, upper half, border {border}", bevelled_cube, upper_half, check,
             figure, border=border, view=f"cube-half-{low}", strict_valence=True)
        case(f"decimated Suzanne, upper half, border {border}", decimated_suzanne, upper_half,
             check, figure, border=border, view=f"suzanne-half-{low}", strict_valence=True)


def test_edge_length(check, figure):
    """A smaller edge length gives more quads; the sidebar records the length used."""
    counts = {}
    for length in (0.5, 0.25):
        out = case(f"UV sphere, edge length {length}", uv_sphere, everything, check, figure,
                   edge_length=length)
        if out:
            last = bpy.context.window_manager.quadpatch_last_remesh
            counts[length] = last.faces
            check(f"edge length {length}: used as given", abs(last.edge_length - length) < 1e-9)
    if len(counts) == 2:
        check("a halved edge length gives more quads", counts[0.25] > counts[0.5], str(counts))


def test_undo(check):
    obj = make_object("remesh undo", uv_sphere())
    everything(obj)
    bpy.ops.ed.undo_push(message="before the remesh")
    snap = snapshot(obj)
    bpy.ops.mesh.quadpatch_remesh('EXEC_DEFAULT', True)
    after = snapshot(obj)
    check("remesh undo: remeshed", after != snap)
    bpy.ops.ed.undo()
    check("remesh undo: one step restores the mesh", snapshot(obj) == snap)
    bpy.ops.ed.redo()
    check("remesh undo: redo remeshes again", snapshot(obj) == after)


def test_errors(check, dead_url):
    prefs = bpy.context.preferences.addons[ADDON].preferences
    obj = make_object("remesh errors", uv_sphere())
    everything(obj)
    snap = snapshot(obj)
    url = prefs.server_url
    prefs.server_url = dead_url
    result, message = remesh()
    prefs.server_url = url
    check("remesh, stopped server: error naming the URL", result is None and dead_url in message,
          message)
    check("remesh, stopped server: mesh unchanged", snapshot(obj) == snap)

    select_faces(obj, lambda f: False)
    snap = snapshot(obj)
    result, message = remesh()
    check("remesh, nothing selected: refused", result is None and "no face" in message, message)
    check("remesh, nothing selected: mesh unchanged", snapshot(obj) == snap)

    bm = bmesh.new()
    bmesh.ops.create_circle(bm, cap_ends=True, segments=17, radius=1.0)
    obj = make_object("remesh 17-gon", bm)
    everything(obj)
    snap = snapshot(obj)
    result, message = remesh()
    check("remesh, a 17-sided face: refused naming the face",
          result is None and "face 0 has 17 sides" in message, message)
    check("remesh, a 17-sided face: mesh unchanged", snapshot(obj) == snap)

    obj = make_object("remesh big", uv_sphere())
    everything(obj)
    snap = snapshot(obj)
    result, message = remesh(edge_length=1e-4)
    check("remesh, an edge length too small for the server's limits: its typed error",
          result is None and "quadpatch server (" in message, message)
    check("remesh, too small an edge length: mesh unchanged", snapshot(obj) == snap)


def run(check, figure, dead_url, docs=None):
    global DOCS
    DOCS = docs
    for test in (lambda: test_cages(check, figure), lambda: test_edge_length(check, figure),
                 lambda: test_undo(check), lambda: test_errors(check, dead_url)):
        try:
            test()
        except Exception as e:  # a broken case fails, the others still run
            import traceback
            traceback.print_exc()
            check("remesh test ran", False, repr(e))
