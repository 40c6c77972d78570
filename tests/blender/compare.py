"""Grid Fill and quadpatch side by side on the test holes (tests/blender/run.sh --docs DIR).

Runs inside the Blender process of fill_test.py (`t` is that module: its builders and
helpers). For every hole and both fills: faces, irregular vertices, minimum and mean corner
scaled Jacobian (3D, against each face's own normal), the largest distance from the sphere
where there is one, and the operator's wall time; one SVG top view per fill (the hole seen
along its loop's normal) into DIR, and the markdown table on stdout.
"""

import math
import os
import tempfile
import time

import bmesh
import bpy

from quadpatch_blender import geometry as geo


def capture_reports(run):
    """Runs `run()` with the process's stdout captured (Blender prints operator reports there
    in background mode); returns (result, text)."""
    import sys
    sys.stdout.flush()
    saved = os.dup(1)
    with tempfile.TemporaryFile(mode="w+b") as out:
        os.dup2(out.fileno(), 1)
        try:
            result = run()
        finally:
            sys.stdout.flush()
            os.dup2(saved, 1)
            os.close(saved)
        out.seek(0)
        return result, out.read().decode("utf-8", "replace")


def loop_order(bm, loop_ids):
    """The loop's vertices in order (any start and direction)."""
    ids = set(loop_ids)
    adj = {i: [] for i in ids}
    for e in bm.edges:
        a, b = e.verts[0].index, e.verts[1].index
        if a in ids and b in ids and e.select:
            adj[a].append(b)
            adj[b].append(a)
    start = min(ids)
    order, prev, cur = [start], None, start
    while True:
        nxt = [v for v in adj[cur] if v != prev]
        if not nxt or nxt[0] == start:
            break
        order.append(nxt[0])
        prev, cur = cur, nxt[0]
        if len(order) > len(ids):
            break
    return order


def measure(t, obj, before, loop, seconds, sphere):
    """Metrics of the faces added since `before`."""
    bm = t.edit_bm(obj)
    new = t.new_faces_of(bm, before)
    points = [tuple(bm.verts[i].co) for i in loop]
    normal = geo.plane_normal(points)
    # The fill's side: new faces should face along +normal; if not, the loop ran the other way.
    if new and sum(geo.dot(tuple(f.normal), normal) for f in new) < 0:
        normal = geo.scale(normal, -1.0)
        points = points[::-1]
        loop = loop[::-1]
    turns = geo.turning_angles(points, normal)
    expected = {loop[i]: max(1, round((math.pi - turns[i]) / (math.pi / 2)))
                for i in range(len(loop))}
    faces_at = {}
    for f in new:
        for v in f.verts:
            faces_at[v] = faces_at.get(v, 0) + 1
    irregular = []
    for v, count in faces_at.items():
        if v.index in expected:
            if count != expected[v.index]:
                irregular.append((v, 4 + count - expected[v.index]))  # like valence 5 or 3
        elif len(v.link_edges) != 4:
            irregular.append((v, len(v.link_edges)))
    qualities, corners = [], []
    for f in new:
        if len(f.verts) != 4:
            continue
        n = f.normal
        p = [v.co for v in f.verts]
        worst = 1.0
        for i in range(4):
            e1, e2 = p[(i + 1) % 4] - p[i], p[i - 1] - p[i]
            l = e1.length * e2.length
            sj = e1.cross(e2).dot(n) / l if l > 0 else -1.0
            corners.append(sj)
            worst = min(worst, sj)
        qualities.append(worst)
    inner = {v for f in new for v in f.verts if v.index not in expected}
    distance = (max((abs(v.co.length - 1.0) for v in inner), default=0.0) if sphere else None)
    return {
        "faces": len(new),
        "triangles": sum(len(f.verts) == 3 for f in new),
        "other": sum(len(f.verts) > 4 for f in new),
        "irregular": irregular,
        "min_sj": min(corners) if corners else None,
        "mean_sj": sum(qualities) / len(qualities) if qualities else None,
        "distance": distance,
        "ms": seconds * 1000.0,
        "normal": normal,
        "loop": loop,
        "new": new,
        "bm": bm,
    }


def svg(path, title, m, old_near):
    """A top view: the hole seen along its normal, new faces blue, old faces around grey,
    the loop red, irregular vertices by valence (3 blue, 5 yellow, others purple)."""
    bm, normal = m["bm"], m["normal"]
    u, v = geo.plane_basis(normal)
    loop_pts = [tuple(bm.verts[i].co) for i in m["loop"]]
    centre = tuple(sum(p[d] for p in loop_pts) / len(loop_pts) for d in range(3))
    radius = max(geo.length(geo.sub(p, centre)) for p in loop_pts)

    def project(co):
        d = geo.sub(tuple(co), centre)
        return geo.dot(d, u), geo.dot(d, v)

    view = radius * 1.45
    size, margin = 420, 16

    def px(co):
        x, y = project(co)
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
    for f in old_near(bm, centre, normal, radius * 1.6):
        out.append(f'<polygon points="{poly(f)}"/>')
    out.append('</g><g fill="#dfe8f5" stroke="#33415c" stroke-width="0.9" '
               'stroke-linejoin="round">')
    for f in m["new"]:
        fill = ' fill="#f6b26b"' if len(f.verts) == 3 else ""
        out.append(f'<polygon points="{poly(f)}"{fill}/>')
    out.append('</g>')
    loop_px = " ".join(f"{x:.1f},{y:.1f}" for x, y in (px(p) for p in loop_pts))
    out.append(f'<polygon points="{loop_px}" fill="none" stroke="#d7263d" stroke-width="1.6"/>')
    colours = {3: "#2f6fdf", 5: "#f2c400"}
    for vert, valence in m["irregular"]:
        x, y = px(vert.co)
        out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="4" stroke="#000" stroke-width="0.7" '
                   f'fill="{colours.get(valence, "#9b30d9")}"/>')
    out.append("</svg>")
    with open(path, "w") as fh:
        fh.write("\n".join(out) + "\n")


def old_faces_near(before):
    def pick(bm, centre, normal, reach):
        out = []
        for f in bm.faces:
            if tuple(vv.index for vv in f.verts) not in before.old_faces:
                continue
            c = tuple(f.calc_center_median())
            if geo.length(geo.sub(c, centre)) < reach and geo.dot(tuple(f.normal), normal) > 0.05:
                out.append(f)
        return out
    return pick


def run(docs, t, check, figure):
    os.makedirs(docs, exist_ok=True)
    cases = [
        ("sphere", "UV sphere, cap of 2 rings deleted (32 edges)", t.uv_sphere, True, {}),
        ("sphere3", "UV sphere, cap of 3 rings deleted (32 edges)",
         lambda: t.uv_sphere(cap_rings=3), True, {}),
        ("suzanne", "Suzanne, 13 faces on the head deleted (20 edges)", t.suzanne, False, {}),
        ("hexagon", "grid, 6-sided hole (24 edges)", lambda: t.polygon_hole(6, 6), False, {}),
        ("octagon", "grid, 8-sided hole (24 edges)", lambda: t.polygon_hole(8, 6), False, {}),
        ("hendecagon", "grid, 11-sided hole (32 edges)",
         lambda: t.polygon_hole(11, 8, sides=[3] * 10 + [2]), False, {}),
        ("square", "grid, 10 x 10 hole (40 edges)", lambda: t.grid_hole(10, 10, grid=30), False,
         {}),
        ("cylinder", "cylinder, end cap removed (32 edges)", t.cylinder, False, {}),
        ("ngon", "grid, 14-sided N-gon", t.ngon_grid, False, {}),
        ("odd", "UV sphere (31 segments), cap removed (31 edges)", lambda: t.uv_sphere(31), True,
         {"odd": 'TRIANGLE'}),
    ]
    rows = []
    for key, title, build, sphere, props in cases:
        for method in ("grid", "quadpatch"):
            obj = t.make_object(key, build())
            if key == "ngon":
                t.select_ngon(obj)
                if method == "grid":  # Grid Fill fills loops: remove the face, keep its border
                    bm = t.edit_bm(obj)
                    face = [f for f in bm.faces if f.select][0]
                    bmesh.ops.delete(bm, geom=[face], context='FACES_ONLY')
                    bmesh.update_edit_mesh(obj.data)
                    t.select_edges(obj, lambda e: e.is_boundary and all(
                        -2 - 1e-6 <= vv.co.x <= 2 + 1e-6 and -1 - 1e-6 <= vv.co.y <= 2 + 1e-6
                        for vv in e.verts))
            else:
                t.select_boundary(obj)
            before = t.Before(obj)
            loop = loop_order(t.edit_bm(obj), list(before.loop))
            start = time.perf_counter()
            if method == "grid":
                result, text = capture_reports(lambda: bpy.ops.mesh.fill_grid())
            else:
                result, text = capture_reports(lambda: t.fill(**props))
            seconds = time.perf_counter() - start
            m = measure(t, obj, before, loop, seconds, sphere)
            refused = m["faces"] == 0
            reason = " ".join(line.split(":", 1)[-1].strip() for line in text.splitlines()
                              if line.startswith(("Info", "Error", "Warning")))
            if method == "quadpatch":
                check(f"docs {key}: quadpatch filled", not refused, reason)
            name = f"{key}-{method}.svg"
            if not refused:
                label = "Grid Fill" if method == "grid" else "quadpatch"
                svg(os.path.join(docs, name), f"{label}: {title}", m, old_faces_near(before))
            rows.append((key, title, method, refused, reason, m, name))
    lines = ["| hole | fill | faces | irregular | min SJ | mean SJ | sphere dist. | time | view |",
             "|---|---|---|---|---|---|---|---|---|"]
    for key, title, method, refused, reason, m, name in rows:
        label = "Grid Fill" if method == "grid" else "quadpatch"
        if refused:
            lines.append(f"| {title} | {label} | refused: {reason or 'no faces'} | | | | | "
                         f"{m['ms']:.1f} ms | |")
            continue
        faces = str(m["faces"]) + (f" ({m['triangles']} tri)" if m["triangles"] else "")
        dist = f"{m['distance'] * 100:.2f} %" if m["distance"] is not None else ""
        lines.append(f"| {title} | {label} | {faces} | {len(m['irregular'])} | "
                     f"{m['min_sj']:.2f} | {m['mean_sj']:.2f} | {dist} | {m['ms']:.1f} ms | "
                     f"[svg](blender/{name}) |")
    print("\n".join(lines))
    figure("docs", f"{len(rows)} fills compared (the table above), views in {docs}")
