"""Grid Fill and quadpatch Fill side by side, hole by hole, both with their default options.

Runs inside the Blender process of fill_test.py: `run(check, figure, docs=None, hold=False)`.
Every hole of holes.COMPARISON (an outline with two rings of quads around it) and of
docs/blender.md's own objects is filled once by Grid Fill (`bpy.ops.mesh.fill_grid()`) and
once by the add-on, and both fills are measured by the same rule:

- irregular: new interior vertices of valence other than 4, plus loop vertices whose new faces
  split the hole's angle there badly: no face, or |angle / faces - 90 degrees| > 45 degrees
  (with ANGLE_SLACK for single-precision coordinates), the angle measured in the loop's
  best-fit plane (Newell's normal);
- min SJ: the smallest scaled Jacobian over all quad corners, (e1 x e2) . n / (|e1| |e2|)
  against the quad's own Newell normal n, as the service's quality block; mean SJ: the mean
  over the quads of their smallest corner.

It prints the markdown table of docs/blender.md (stdout, lines starting with "|"); with `docs`
it also writes one SVG top view per fill there. With `hold`, each hole checks that the add-on's
fill is at least as good as Grid Fill's (irregular no more, min SJ at least Grid Fill's - 0.05;
a hole Grid Fill refuses counts as won when the add-on fills it; the holes of KNOWN_LOSSES are
printed instead), that it is better on most of
the holes where the two fills differ at all (where both give the same grid, as on a circle,
neither can be better), and the corner choices of hold_shapes.
"""

import math
import os
import sys
import tempfile
import time

import bmesh
import bpy
from mathutils import Vector

import holes

SJ_SLACK = 0.05
# Holes where the server's default fill still loses to Grid Fill's, with what goes wrong: each
# run prints them (FIGURE lines) instead of failing, and says when one stops losing.
KNOWN_LOSSES = {}
# Slack on the 45-degree bound of a split angle: Blender keeps coordinates in single precision,
# so a regular octagon's 135-degree corner on one face must not turn bad by rounding.
ANGLE_SLACK = 1e-4  # radians


# -- the scene -----------------------------------------------------------------------------


def clear_scene():
    if bpy.context.object and bpy.context.object.mode != 'OBJECT':
        bpy.ops.object.mode_set(mode='OBJECT')
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    for me in list(bpy.data.meshes):
        bpy.data.meshes.remove(me)


def edit_bm(obj):
    bm = bmesh.from_edit_mesh(obj.data)
    bm.verts.ensure_lookup_table()
    bm.edges.ensure_lookup_table()
    bm.faces.ensure_lookup_table()
    return bm


def make_object(name, bm):
    clear_scene()
    me = bpy.data.meshes.new(name)
    bm.to_mesh(me)
    bm.free()
    obj = bpy.data.objects.new(name, me)
    bpy.context.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    bpy.ops.object.mode_set(mode='EDIT')
    bpy.ops.mesh.select_mode(type='EDGE')
    return obj


def deselect_all(bm):
    for seq in (bm.verts, bm.edges, bm.faces):
        for item in seq:
            item.select = False


def select_loop(obj, keys):
    """Selects the border edges whose both ends are loop vertices; returns the loop's vertex
    indices in order."""
    bm = edit_bm(obj)
    deselect_all(bm)
    edges = [e for e in bm.edges if e.is_boundary and all(holes.key(v.co) in keys
                                                          for v in e.verts)]
    for e in edges:
        e.select_set(True)
    bmesh.update_edit_mesh(obj.data)
    return loop_order(edges)


def loop_order(edges):
    """The vertex indices of a closed chain of edges, in order (any start and direction)."""
    around = {}
    for e in edges:
        a, b = (v.index for v in e.verts)
        around.setdefault(a, []).append(b)
        around.setdefault(b, []).append(a)
    start = min(around)
    order, prev = [start], None
    while True:
        cur = order[-1]
        nxt = [v for v in around[cur] if v != prev]
        if not nxt or nxt[0] == start or len(order) > len(around):
            break
        prev = cur
        order.append(nxt[0])
    return order


def capture_reports(run):
    """Runs `run()` with the process's stdout captured (Blender prints operator reports there
    in background mode); returns (result, text)."""
    sys.stdout.flush()
    saved = os.dup(1)
    with tempfile.TemporaryFile(mode="w+b") as out:
        os.dup2(out.fileno(), 1)
        try:
            result = run()
        except RuntimeError as e:  # an operator's error report, raised
            result = e
        finally:
            sys.stdout.flush()
            os.dup2(saved, 1)
            os.close(saved)
        out.seek(0)
        return result, out.read().decode("utf-8", "replace")


# -- the measure ---------------------------------------------------------------------------


def newell(points):
    n = Vector((0.0, 0.0, 0.0))
    for i, a in enumerate(points):
        b = points[(i + 1) % len(points)]
        n.x += (a.y - b.y) * (a.z + b.z)
        n.y += (a.z - b.z) * (a.x + b.x)
        n.z += (a.x - b.x) * (a.y + b.y)
    return n


def hole_angles(points, normal):
    """The hole's angle at each loop vertex (radians, in the plane orthogonal to `normal`,
    the loop running counter-clockwise around it): pi minus the signed turn."""
    u = normal.orthogonal().normalized()
    v = normal.cross(u)
    flat = [(p.dot(u), p.dot(v)) for p in points]
    out = []
    for i in range(len(flat)):
        p, q, r = flat[i - 1], flat[i], flat[(i + 1) % len(flat)]
        ax, ay = q[0] - p[0], q[1] - p[1]
        bx, by = r[0] - q[0], r[1] - q[1]
        out.append(math.pi - math.atan2(ax * by - ay * bx, ax * bx + ay * by))
    return out


def quad_corners_sj(face):
    p = [v.co for v in face.verts]
    n = newell(p)
    if n.length == 0:
        return [-1.0] * 4
    n.normalize()
    out = []
    for i in range(4):
        e1, e2 = p[(i + 1) % 4] - p[i], p[i - 1] - p[i]
        lengths = e1.length * e2.length
        out.append(e1.cross(e2).dot(n) / lengths if lengths > 0 else -1.0)
    return out


def measure(bm, loop, new):
    """The measure of the faces `new` filling the loop (vertex indices in order)."""
    verts = [bm.verts[i] for i in loop]
    points = [v.co.copy() for v in verts]
    normal = newell(points)
    if new and sum(f.normal.dot(normal) for f in new) < 0:  # the fill's side
        verts, points = verts[::-1], points[::-1]
        normal = newell(points)
    normal.normalize()
    angles = hole_angles(points, normal)
    faces_at = {}
    for f in new:
        for v in f.verts:
            faces_at[v] = faces_at.get(v, 0) + 1
    irregular = []  # (vertex, what: "3", "5", ... for inner vertices, "angle" on the loop)
    for v, angle in zip(verts, angles):
        k = faces_at.get(v, 0)
        if k == 0 or abs(angle / k - math.pi / 2) > math.pi / 4 + ANGLE_SLACK:
            irregular.append((v, "loop"))
    on_loop = set(verts)
    inner = {v for f in new for v in f.verts if v not in on_loop}
    for v in inner:
        if len(v.link_edges) != 4:
            irregular.append((v, str(len(v.link_edges))))
    worst, mins = 1.0, []
    for f in new:
        if len(f.verts) == 4:
            sj = quad_corners_sj(f)
            worst = min(worst, min(sj))
            mins.append(min(sj))
    return {
        "faces": len(new),
        "inner_irregular": sum(what != "loop" for _, what in irregular),
        "quads": sum(len(f.verts) == 4 for f in new),
        "triangles": sum(len(f.verts) == 3 for f in new),
        "irregular": irregular,
        "min_sj": worst if mins else None,
        "mean_sj": sum(mins) / len(mins) if mins else None,
        "normal": normal,
        "verts": verts,
        "inner": inner,
    }


# -- pictures ------------------------------------------------------------------------------


def svg(path, title, bm, m, new, old):
    """A top view along the loop's normal: new faces blue (a triangle orange), old faces
    grey, the loop red; irregular vertices marked: valence 3 blue, 5 yellow, other purple, a
    loop vertex whose angle is split badly a red ring."""
    normal = m["normal"]
    u = normal.orthogonal().normalized()
    v = normal.cross(u)
    loop_pts = [x.co for x in m["verts"]]
    centre = sum(loop_pts, Vector()) / len(loop_pts)
    coords = [((p - centre).dot(u), (p - centre).dot(v)) for p in loop_pts]
    span = max(max(abs(x), abs(y)) for x, y in coords)
    view = span * 1.45
    size, margin = 420, 16

    def px(co):
        d = co - centre
        x, y = d.dot(u), d.dot(v)
        return (margin + (x + view) / (2 * view) * (size - 2 * margin),
                size - margin - (y + view) / (2 * view) * (size - 2 * margin))

    def poly(face):
        return " ".join(f"{x:.1f},{y:.1f}" for x, y in (px(vv.co) for vv in face.verts))

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{size}" height="{size + 24}" '
           f'viewBox="0 0 {size} {size + 24}">',
           '<rect width="100%" height="100%" fill="#ffffff"/>',
           f'<text x="{margin}" y="{size + 16}" font-family="sans-serif" font-size="11" '
           f'fill="#222">{title}</text>',
           '<g fill="#eeeeee" stroke="#a8a8a8" stroke-width="0.7">']
    reach = span * 2.2
    for f in old:
        c = f.calc_center_median()
        if (c - centre).length < reach and f.normal.dot(normal) > 0.05:
            out.append(f'<polygon points="{poly(f)}"/>')
    out.append('</g><g fill="#dfe8f5" stroke="#33415c" stroke-width="0.9" '
               'stroke-linejoin="round">')
    for f in new:
        colour = ' fill="#f6b26b"' if len(f.verts) == 3 else ""
        out.append(f'<polygon points="{poly(f)}"{colour}/>')
    out.append('</g>')
    loop_px = " ".join(f"{x:.1f},{y:.1f}" for x, y in (px(p) for p in loop_pts))
    out.append(f'<polygon points="{loop_px}" fill="none" stroke="#d7263d" stroke-width="1.6"/>')
    colours = {"3": "#2f6fdf", "5": "#f2c400"}
    for vert, what in m["irregular"]:
        x, y = px(vert.co)
        if what == "loop":
            out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="5" fill="none" '
                       'stroke="#d7263d" stroke-width="1.8"/>')
        else:
            out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="4" stroke="#000" '
                       f'stroke-width="0.7" fill="{colours.get(what, "#9b30d9")}"/>')
    out.append("</svg>")
    with open(path, "w") as fh:
        fh.write("\n".join(out) + "\n")


# -- the holes -----------------------------------------------------------------------------


def docs_holes():
    """docs/blender.md's holes on whole objects: (name, title, kind, builder, how), how being
    'loop' (select the hole's border) or 'ngon' (select the face; Grid Fill gets its border
    after the face is deleted)."""
    return [
        ("sphere", "UV sphere, cap of 2 rings deleted", "curved", holes.uv_sphere, "loop"),
        ("sphere3", "UV sphere, cap of 3 rings deleted", "curved",
         lambda: holes.uv_sphere(cap_rings=3), "loop"),
        ("suzanne", "Suzanne, 13 faces on the head deleted", "curved", holes.suzanne, "loop"),
        ("hexagon", "grid, 6-sided hole", "near-regular", lambda: holes.polygon_hole(6, 6),
         "loop"),
        ("octagon", "grid, 8-sided hole", "near-regular", lambda: holes.polygon_hole(8, 6),
         "loop"),
        ("hendecagon", "grid, 11-sided hole", "many-sided",
         lambda: holes.polygon_hole(11, 8, sides=[3] * 10 + [2]), "loop"),
        ("square", "grid, 10 x 10 hole", "rectangle",
         lambda: holes.grid_hole(10, 10, grid=30), "loop"),
        ("cylinder", "cylinder, end cap removed", "round", holes.cylinder, "loop"),
        ("ngon", "grid, 14-sided N-gon face", "rectangle", lambda: (holes.ngon_grid(), None),
         "ngon"),
    ]


def all_holes():
    return ([(n, t, k, b, "loop") for n, t, k, b in holes.COMPARISON] + docs_holes())


def prepare(name, build, how, method):
    """The object with its hole selected for `method`; returns (obj, loop indices)."""
    bm, keys = build()
    obj = make_object(name, bm)
    if how == "ngon":
        bm = edit_bm(obj)
        deselect_all(bm)
        big = max(bm.faces, key=lambda f: len(f.verts))
        ring = {holes.key(v.co) for v in big.verts}
        if method == "quadpatch":
            big.select_set(True)
            loop = loop_order(list(big.edges))
            bmesh.update_edit_mesh(obj.data)
            return obj, loop
        bmesh.ops.delete(bm, geom=[big], context='FACES_ONLY')
        bmesh.update_edit_mesh(obj.data)
        return obj, select_loop(obj, ring)
    return obj, select_loop(obj, keys)


def fill_once(name, build, how, method):
    obj, loop = prepare(name, build, how, method)
    bm = edit_bm(obj)
    old = {tuple(v.index for v in f.verts) for f in bm.faces}
    started = time.perf_counter()
    op = bpy.ops.mesh.fill_grid if method == "grid" else bpy.ops.mesh.quadpatch_fill
    result, text = capture_reports(op)
    seconds = time.perf_counter() - started
    bm = edit_bm(obj)
    new = [f for f in bm.faces if tuple(v.index for v in f.verts) not in old]
    reason = " ".join(line.split(":", 1)[-1].strip() for line in text.splitlines()
                      if line.startswith(("Error", "Warning")))
    if isinstance(result, Exception) and not reason:
        reason = str(result).split("\n")[0]
    m = measure(bm, loop, new) if new else None
    if m:
        m["ms"] = seconds * 1000.0
        m["old"] = [f for f in bm.faces if f not in set(new)]
        m["new"] = new
        m["bm"] = bm
    last = bpy.context.window_manager.quadpatch_last
    chosen = len(last.sides.split(",")) if method == "quadpatch" and m and last.sides else None
    return {"m": m, "reason": reason, "sides": chosen,
            "score": getattr(last, "score", "") if method == "quadpatch" else ""}


def verdict(grid, qp):
    """'better', 'as good' or 'worse' for the add-on against Grid Fill (see the module)."""
    if qp["m"] is None:
        return "worse"
    if grid["m"] is None:
        return "better"
    g, q = grid["m"], qp["m"]
    gi, qi = len(g["irregular"]), len(q["irregular"])
    gs, qs = g["min_sj"] or -1.0, q["min_sj"] or -1.0
    if qi > gi or qs < gs - SJ_SLACK:
        return "worse"
    if qi < gi or qs > gs + SJ_SLACK:
        return "better"
    return "as good"


def differs(grid, qp):
    if grid["m"] is None or qp["m"] is None:
        return True
    g, q = grid["m"], qp["m"]
    return (len(g["irregular"]) != len(q["irregular"])
            or abs((g["min_sj"] or -1.0) - (q["min_sj"] or -1.0)) > SJ_SLACK)


def hold_shapes(rows, check):
    """The corner choices of the round and near-regular holes: the octagon gets four corners and no interior
    singularity, a circle a four-sided grid, the rounded triangle three corners."""
    by_name = {r[0]: r[5] for r in rows}
    for name in ("octagon4", "octagon"):
        qp = by_name[name]
        check(f"compare {name}: four corners, no interior singularity",
              qp["m"] is not None and qp["sides"] == 4 and qp["m"]["inner_irregular"] == 0,
              f"N {qp['sides']}, {qp['m'] and qp['m']['inner_irregular']} inside")
    for name in ("circle12", "circle24", "circle32"):
        qp = by_name[name]
        check(f"compare {name}: a four-sided grid",
              qp["m"] is not None and qp["sides"] == 4 and qp["m"]["inner_irregular"] == 0,
              f"N {qp['sides']}, {qp['m'] and qp['m']['inner_irregular']} inside")
    qp = by_name["rounded-triangle"]
    check("compare rounded-triangle: three corners", qp["sides"] == 3, str(qp["sides"]))


def cell(r):
    m = r["m"]
    if m is None:
        return "refused"
    tri = f" (+{m['triangles']} tri)" if m["triangles"] else ""
    return f"{m['quads']}{tri} / {len(m['irregular'])} / {m['min_sj']:.2f}"


def run(check, figure, docs=None, hold=False):
    if docs:
        os.makedirs(docs, exist_ok=True)
    rows = []
    for name, title, kind, build, how in all_holes():
        out = {}
        for method in ("grid", "quadpatch"):
            r = fill_once(name, build, how, method)
            out[method] = r
            if docs and r["m"]:
                label = "Grid Fill" if method == "grid" else "quadpatch"
                file = os.path.join(docs, f"{name}-{method}.svg")
                svg(file, f"{label}: {title}", r["m"]["bm"], r["m"], r["m"]["new"], r["m"]["old"])
            if r["m"]:  # the bmesh goes with the object
                r["edges"] = len(r["m"]["verts"])
                for k in ("bm", "new", "old", "verts", "inner", "normal"):
                    r["m"].pop(k, None)
        edges = out["quadpatch"].get("edges") or out["grid"].get("edges") or 0
        v = verdict(out["grid"], out["quadpatch"])
        rows.append((name, title, kind, edges, out["grid"], out["quadpatch"], v))
        check(f"compare {name}: the add-on fills it", out["quadpatch"]["m"] is not None,
              out["quadpatch"]["reason"])
        if hold and name in KNOWN_LOSSES:
            figure(f"compare {name}", ("still worse than Grid Fill: " + KNOWN_LOSSES[name])
                   if v == "worse" else f"{v} now: take it off KNOWN_LOSSES")
        elif hold:
            check(f"compare {name}: the add-on's fill at least as good as Grid Fill's "
                  "(irregular no more, min SJ at least Grid Fill's - 0.05)", v != "worse",
                  f"Grid Fill {cell(out['grid'])}, quadpatch {cell(out['quadpatch'])}")
    better = sum(r[6] == "better" for r in rows)
    differ = [r for r in rows if differs(r[4], r[5])]
    if hold:
        check("compare: the add-on's fill better than Grid Fill's on most holes where the two "
              "differ (in irregular count or by more than 0.05 in min SJ)",
              2 * better > len(differ), f"better on {better} of {len(differ)}")
        hold_shapes(rows, check)
    lines = ["| hole | kind | edges | Grid Fill quads / irregular / min SJ | "
             "quadpatch quads / irregular / min SJ | N | verdict | views |",
             "|---|---|---|---|---|---|---|---|"]
    for name, title, kind, edges, grid, qp, v in rows:
        views = " ".join(f"[{label}](blender/{name}-{method}.svg)"
                         for method, label, r in (("grid", "grid", grid), ("quadpatch", "qp", qp))
                         if r["m"])
        lines.append(f"| {title} | {kind} | {edges} | {cell(grid)} | {cell(qp)} | "
                     f"{qp['sides'] or ''} | {v} | {views} |")
    print("\n".join(lines))
    worse = sum(r[6] == "worse" for r in rows)
    figure("compare", f"{len(rows)} holes: the add-on better on {better}, as good on "
           f"{len(rows) - better - worse}, worse on {worse}")
    return rows
