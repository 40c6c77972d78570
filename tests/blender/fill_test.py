"""The quadpatch add-on in a headless Blender, against a started server.

Run by tests/blender/run.sh:
  blender -b --factory-startup -noaudio --python-exit-code 1 --python fill_test.py -- \
      --url URL --dead-url URL --addons DIR [--zip FILE] [--docs DIR]

Enables the add-on from the tree (DIR holds quadpatch_blender/), fills real holes and checks
each result; prints one line per check and "N passed, N failed". --zip also installs the
add-on from that zip into the user scripts folder and fills with it. Then compare.py fills
every hole of holes.py once with Grid Fill and once with the add-on and prints the table, and
remesh_test.py runs Remesh Faces on its cages; --docs DIR also writes one SVG view per fill and
per remesh into DIR.
"""

import argparse
import math
import os
import socket
import statistics
import sys
import threading
import time

import addon_utils
import bmesh
import bpy

argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
parser = argparse.ArgumentParser()
parser.add_argument("--url", required=True)
parser.add_argument("--dead-url", required=True)
parser.add_argument("--addons", required=True)
parser.add_argument("--zip")
parser.add_argument("--docs")
args = parser.parse_args(argv)

sys.path.insert(0, args.addons)
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # holes.py, compare.py
addon_utils.enable("quadpatch_blender", default_set=True, handle_error=None)
from quadpatch_blender import geometry as geo  # noqa: E402
from holes import (cylinder, grid_hole, key, l_hole, ngon_grid, polygon_hole,  # noqa: E402
                   suzanne, uv_sphere)

ADDON = "quadpatch_blender"
passed = 0
failed = 0
figures = []  # (name, value) reported at the end, not asserted


def prefs():
    return bpy.context.preferences.addons[ADDON].preferences


def check(name, ok, detail=""):
    global passed, failed
    if ok:
        passed += 1
    else:
        failed += 1
        print(f"FAIL: {name}" + (f": {detail}" if detail else ""))


def figure(name, value):
    figures.append((name, value))
    print(f"FIGURE {name}: {value}")


# -- scenes -------------------------------------------------------------------------------


def clear_scene():
    if bpy.context.object and bpy.context.object.mode != 'OBJECT':
        bpy.ops.object.mode_set(mode='OBJECT')
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    for me in list(bpy.data.meshes):
        bpy.data.meshes.remove(me)


hole_keys = set()


def make_object(name, built):
    """Links a builder's (bmesh, hole keys) as a new active mesh object and enters Edit
    Mode; the keys are what select_boundary selects."""
    global hole_keys
    bm, hole_keys = built if isinstance(built, tuple) else (built, set())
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


def edit_bm(obj):
    bm = bmesh.from_edit_mesh(obj.data)
    bm.verts.ensure_lookup_table()
    bm.edges.ensure_lookup_table()
    bm.faces.ensure_lookup_table()
    return bm


def select_edges(obj, edge_test):
    bm = edit_bm(obj)
    for seq in (bm.verts, bm.edges, bm.faces):
        for item in seq:
            item.select = False
    for e in bm.edges:
        if edge_test(e):
            e.select_set(True)
    bmesh.update_edit_mesh(obj.data)


def select_boundary(obj):
    """Selects the border edges of the object's hole."""
    select_edges(obj, lambda e: e.is_boundary and all(key(v.co) in hole_keys for v in e.verts))


def select_ngon(obj):
    bm = edit_bm(obj)
    for seq in (bm.verts, bm.edges, bm.faces):
        for item in seq:
            item.select = False
    big = max(bm.faces, key=lambda f: len(f.verts))
    big.select_set(True)
    bmesh.update_edit_mesh(obj.data)
    return len(big.verts)


# -- what a fill must satisfy -------------------------------------------------------------


def snapshot(obj):
    """Everything an error must leave alone: positions, faces, selection."""
    bm = edit_bm(obj)
    return ([tuple(v.co) for v in bm.verts],
            sorted(tuple(v.index for v in f.verts) for f in bm.faces),
            [e.select for e in bm.edges], [f.select for f in bm.faces])


class Before:
    """The selected loop and the mesh around it before a fill."""

    def __init__(self, obj):
        bm = edit_bm(obj)
        self.faces = len(bm.faces)
        self.verts = len(bm.verts)
        selected_faces = [f for f in bm.faces if f.select]
        if len(selected_faces) == 1:
            self.ngon = tuple(v.index for v in selected_faces[0].verts)
            edges = list(selected_faces[0].edges)
        else:
            self.ngon = None
            edges = [e for e in bm.edges if e.select]
        self.loop = {v.index: tuple(v.co) for e in edges for v in e.verts}
        self.old_faces = {tuple(v.index for v in f.verts) for f in bm.faces}
        self.doubles = merged_by_distance(bm)
        # per loop edge: the old faces and which way each runs along it (a -> b)
        self.edges = {}
        for e in edges:
            a, b = (v.index for v in e.verts)
            runs = []
            for f in e.link_faces:
                if self.ngon and f is selected_faces[0]:
                    continue
                idx = [v.index for v in f.verts]
                i = idx.index(a)
                runs.append(idx[(i + 1) % len(idx)] == b)
            self.edges[(a, b)] = runs


def merged_by_distance(bm):
    """How many vertices Merge by Distance would remove."""
    copy = bm.copy()
    n0 = len(copy.verts)
    bmesh.ops.remove_doubles(copy, verts=list(copy.verts), dist=1e-5)
    removed = n0 - len(copy.verts)
    copy.free()
    return removed


def new_faces_of(bm, before):
    return [f for f in bm.faces if tuple(v.index for v in f.verts) not in before.old_faces]


def paper_irregular(bm, new_faces, loop, corners):
    """Irregular vertices of the filled patch with the paper's valence (interior: edges;
    loop vertex: new faces + 2, corner: new faces + 3)."""
    count = 0
    at = {}
    for f in new_faces:
        for v in f.verts:
            at[v] = at.get(v, 0) + 1
    for v, faces in at.items():
        if v.index in loop:
            valence = faces + (3 if v.index in corners else 2)
        else:
            valence = len(v.link_edges)
        count += valence != 4
    return count


def validate(name, obj, before, server_faces=None, server_irregular=None, triangles=0,
             corners=None):
    """The checks every fill passes; returns (bm, new faces)."""
    bm = edit_bm(obj)
    new = new_faces_of(bm, before)
    check(f"{name}: the new faces and only they are selected",
          new and all(f.select == (f in new) for f in bm.faces))
    check(f"{name}: {triangles} triangle(s), every other new face a quad",
          sum(len(f.verts) == 3 for f in new) == triangles
          and all(len(f.verts) in (3, 4) for f in new),
          str(sorted({len(f.verts) for f in new})))
    by_pair = {frozenset((e.verts[0].index, e.verts[1].index)): e for e in bm.edges}
    closed = True
    opposite = True
    for (a, b), runs in before.edges.items():
        e = by_pair.get(frozenset((a, b)))
        if e is None:
            closed = False
            continue
        new_here = [f for f in e.link_faces if f in new]
        if len(new_here) != 1 or len(e.link_faces) != len(runs) + 1:
            closed = False
            continue
        idx = [v.index for v in new_here[0].verts]
        i = idx.index(a)
        new_runs = idx[(i + 1) % len(idx)] == b
        opposite = opposite and all(r != new_runs for r in runs)
    check(f"{name}: hole closed (every loop edge has its new face)", closed)
    check(f"{name}: shared edges used in opposite directions", opposite)
    check(f"{name}: edge-manifold", all(len(e.link_faces) <= 2 for e in bm.edges))
    removed = merged_by_distance(bm) - before.doubles
    check(f"{name}: merge by distance removes nothing (more than before)", removed == 0,
          f"{removed} merged; {before.doubles} before the fill")
    moved = max((max(abs(a - b) for a, b in zip(bm.verts[i].co, co))
                 for i, co in before.loop.items()), default=0.0)
    check(f"{name}: loop vertices did not move", moved == 0.0, f"moved {moved}")
    check(f"{name}: the face replaced is gone",
          before.ngon is None or bm.faces.get([bm.verts[i] for i in before.ngon]) is None)
    last = bpy.context.window_manager.quadpatch_last
    check(f"{name}: face count equals the server's", len(new) == last.faces,
          f"{len(new)} vs {last.faces}")
    corner_set = {int(c) for c in last.corners.split(",") if c}
    irregular = paper_irregular(bm, new, set(before.loop), corner_set)
    check(f"{name}: irregular count equals the server's",
          irregular == last.irregular and (triangles or irregular == last.layout_irregular),
          f"mesh {irregular}, server singularities {last.irregular}, layout "
          f"{last.layout_irregular}")
    return bm, new


def fill(**props):
    """Runs the operator; returns (ok, message, seconds)."""
    start = time.perf_counter()
    try:
        bpy.ops.mesh.quadpatch_fill(**props)
        return True, "", time.perf_counter() - start
    except RuntimeError as e:
        return False, str(e), time.perf_counter() - start


def sphere_distance(bm, new_faces, loop):
    inner = {v for f in new_faces for v in f.verts if v.index not in loop}
    assert all(v.index >= 0 for v in inner)
    return max((abs(v.co.length - 1.0) for v in inner), default=0.0)


# -- cases --------------------------------------------------------------------------------


def case_fill(name, build, select, expect_triangles=0, **props):
    obj = make_object(name, build())
    select(obj)
    before = Before(obj)
    ok, message, seconds = fill(**props)
    check(f"{name}: filled", ok, message)
    if not ok:
        return None
    bm, new = validate(name, obj, before, triangles=expect_triangles)
    return obj, bm, new, before, seconds


def test_sphere():
    for use_ring in (True, False):
        name = "sphere cap" + ("" if use_ring else " (no ring)")
        out = case_fill(name, uv_sphere, select_boundary, use_ring=use_ring)
        if out is None:
            continue
        obj, bm, new, before, _ = out
        d = sphere_distance(bm, new, before.loop)
        figure(f"{name}: largest distance from the sphere (radius 1)", f"{d * 100:.2f} %")
        if use_ring:
            check("sphere cap: filled vertices within 1 % of the radius with the ring",
                  d <= 0.01, f"{d * 100:.2f} %")
            check("sphere cap: the ring was sent",
                  bpy.context.window_manager.quadpatch_last.ring.startswith("sent"))
    out = case_fill("sphere cap of 3 rings", lambda: uv_sphere(cap_rings=3), select_boundary)
    if out:
        figure("sphere cap of 3 rings: largest distance from the sphere",
               f"{sphere_distance(out[1], out[2], out[3].loop) * 100:.2f} %")


def test_suzanne():
    out = case_fill("suzanne", suzanne, select_boundary)
    if out:
        bm, before = out[1], out[3]
        pts = [tuple(bm.verts[int(i)].co) for i in
               bpy.context.window_manager.quadpatch_last.loop.split(",")]
        n = geo.plane_normal(pts)
        heights = [geo.dot(p, n) for p in pts]
        notches = sum(t < 0 for t in geo.turning_angles(pts, n))
        figure("suzanne loop", f"{len(pts)} edges, height range {max(heights) - min(heights):.3f} "
               f"along its normal, {notches} notches (negative turns)")
        check("suzanne: the loop is non-planar and non-convex",
              max(heights) - min(heights) > 0.05 and notches > 0)


def server_chooses_corners():
    """True when the server answers boundary.loop with its chosen corners."""
    from quadpatch_blender import quadpatch_client as qpc
    square = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [2, 1, 0], [2, 2, 0], [1, 2, 0], [0, 2, 0],
              [0, 1, 0]]
    try:
        answer = qpc.Client(args.url).quadrangulate(None, boundary={"loop": square})
    except qpc.QuadpatchError:
        return False
    return isinstance(answer.get("loop"), dict)


CHOOSES = False  # set by main: server_chooses_corners()


def test_polygons():
    """Regular polygons in a grid: the server chooses four of the hexagon's and the octagon's
    corners (a grid without an interior singularity); Sides = N makes it take N of them. A
    server that does not choose corners gets the add-on's: every turn of the polygon."""
    for corners, cells, sides in ((6, 6, None), (8, 6, None), (11, 8, [3] * 10 + [2])):
        name = f"grid with a {corners}-sided hole"
        out = case_fill(name, lambda: polygon_hole(corners, cells, sides=sides), select_boundary)
        if out:
            last = bpy.context.window_manager.quadpatch_last
            if not CHOOSES:
                check(f"{name}: the add-on's {corners} corners (the server does not choose)",
                      len(last.sides.split(",")) == corners, last.sides)
            else:
                check(f"{name}: the server chose the corners", last.corner_sets >= 1
                      and last.corner_set == 1, f"{last.corner_source}, {last.corner_sets} sets")
            if CHOOSES and corners in (6, 8):
                check(f"{name}: four corners, no interior singularity",
                      len(last.sides.split(",")) == 4 and last.irregular == 0,
                      f"sides {last.sides}, {last.irregular} irregular")
            bm, new = out[1], out[2]
            check(f"{name}: stays planar", all(abs(v.co.z) < 1e-9 for f in new for v in f.verts))
    name = "grid with a 6-sided hole, Sides = 6"
    out = case_fill(name, lambda: polygon_hole(6, 6), select_boundary, num_sides=6)
    if out:
        last = bpy.context.window_manager.quadpatch_last
        check(f"{name}: six corners, 4 edges a side", last.sides == "4, 4, 4, 4, 4, 4",
              last.sides)


def test_corner_sets():
    """Corners = k takes the server's k-th corner set: the sidebar shows which and its score;
    a k beyond the sets offered is an error that changes nothing."""
    def octagon():
        return polygon_hole(8, 6)

    if not CHOOSES:
        return

    obj = make_object("corner sets", octagon())
    select_boundary(obj)
    ok, message, _ = fill()
    last = bpy.context.window_manager.quadpatch_last
    check("corner sets: filled", ok, message)
    total = last.corner_sets
    check("corner sets: the server offers other corner sets", total >= 2, str(total))
    first = (last.corners, last.corner_score)
    check("corner sets: the sidebar has the chosen set's score",
          last.corner_score.startswith("irregular "), last.corner_score)
    if total < 2:
        return
    obj = make_object("corner sets", octagon())
    select_boundary(obj)
    before = Before(obj)
    ok, message, _ = fill(corner_set=2)
    check("corners 2: filled", ok, message)
    if ok:
        validate("corners 2", obj, before)
        last = bpy.context.window_manager.quadpatch_last
        check("corners 2: another corner set, named 2 of the same count",
              last.corner_set == 2 and last.corner_sets == total and last.corners != first[0],
              f"{last.corner_set} of {last.corner_sets}: {last.corners} vs {first[0]}")
    obj = make_object("corner sets", octagon())
    select_boundary(obj)
    snap = snapshot(obj)
    ok, message, _ = fill(corner_set=total + 1)
    check("corners beyond the sets offered: refused naming the range",
          not ok and f"pick 1..{total}" in message, message)
    check("corners beyond the sets offered: mesh unchanged", snapshot(obj) == snap)


def test_cylinder():
    out = case_fill("cylinder end", cylinder, select_boundary)
    if out:
        bm, new = out[1], out[2]
        check("cylinder end: the cap is flat (the wall is a crease)",
              all(abs(v.co.z - 1.0) < 1e-6 for f in new for v in f.verts))


def test_ngon():
    name = "n-gon replaced"
    obj = make_object(name, ngon_grid())
    count = select_ngon(obj)
    check(f"{name}: the N-gon has 14 sides", count == 14, str(count))
    before = Before(obj)
    ok, message, _ = fill()
    check(f"{name}: filled", ok, message)
    if ok:
        validate(name, obj, before)


def test_free_loop():
    """A loop with no faces around it (a circle of edges): filled with the loop's own winding,
    every face pointing along its normal (+z for Blender's circle), no ring sent."""
    def circle():
        bm = bmesh.new()
        bmesh.ops.create_circle(bm, cap_ends=False, segments=24, radius=1.0)
        return bm, {key(v.co) for v in bm.verts}

    obj = make_object("free loop", circle())
    select_edges(obj, lambda e: True)
    before = Before(obj)
    ok, message, _ = fill()
    check("free loop: filled", ok, message)
    if ok:
        bm, new = validate("free loop", obj, before)
        check("free loop: faces point along the loop's normal (+z)",
              all(f.normal.z > 0.99 for f in new))
        check("free loop: no ring sent",
              bpy.context.window_manager.quadpatch_last.ring == "not sent")


def test_odd():
    def odd_sphere():
        return uv_sphere(segments=31)

    obj = make_object("odd loop", odd_sphere())
    select_boundary(obj)
    snap = snapshot(obj)
    ok, message, _ = fill()
    check("odd loop: refused by default", not ok)
    check("odd loop: the message says which side to subdivide and names the option",
          "odd" in message and "subdivide one edge of side" in message and "TRIANGLE" in message,
          message)
    check("odd loop: mesh unchanged after the error", snapshot(obj) == snap)
    case_fill("odd loop (odd=TRIANGLE)", odd_sphere, select_boundary, expect_triangles=1,
              odd='TRIANGLE')
    last = bpy.context.window_manager.quadpatch_last
    check("odd loop (odd=TRIANGLE): the server reports one triangle", last.triangles == 1)


def test_errors():
    obj = make_object("errors", grid_hole(4, 4))
    select_boundary(obj)
    snap = snapshot(obj)
    url = prefs().server_url
    prefs().server_url = args.dead_url
    ok, message, _ = fill()
    check("stopped server: error", not ok)
    check("stopped server: the message names the URL", args.dead_url in message, message)
    check("stopped server: mesh unchanged", snapshot(obj) == snap)

    # A server that accepts and never answers.
    silent = socket.socket()
    silent.bind(("127.0.0.1", 0))
    silent.listen(4)
    held = []
    stop = threading.Event()

    def accept():
        silent.settimeout(0.1)
        while not stop.is_set():
            try:
                held.append(silent.accept()[0])
            except OSError:
                pass

    thread = threading.Thread(target=accept, daemon=True)
    thread.start()
    slow_url = f"http://127.0.0.1:{silent.getsockname()[1]}"
    prefs().server_url = slow_url
    timeout = prefs().timeout
    prefs().timeout = 0.5
    ok, message, seconds = fill()
    check("silent server: error", not ok)
    check("silent server: timed out with the URL",
          "did not answer" in message and slow_url in message, message)
    check("silent server: gave up near the timeout", seconds < 3.0, f"{seconds:.1f} s")
    check("silent server: mesh unchanged", snapshot(obj) == snap)
    stop.set()
    thread.join()
    for c in held:
        c.close()
    silent.close()
    prefs().server_url = url
    prefs().timeout = timeout

    select_edges(obj, lambda e: e.is_boundary and max(abs(c) for v in e.verts
                                                     for c in v.co[:2]) < 5
                 and min(v.co.y for v in e.verts) < 1.5)
    snap = snapshot(obj)
    ok, message, _ = fill()
    check("open chain: refused as not one closed loop",
          not ok and "not one closed loop" in message, message)
    check("open chain: mesh unchanged", snapshot(obj) == snap)

    select_boundary(obj)
    bm = edit_bm(obj)
    group = obj.vertex_groups.new(name="quadpatch_corners")
    bpy.ops.object.mode_set(mode='OBJECT')
    loop_verts = sorted({v.index for e in obj.data.edges if e.select for v in
                         [obj.data.vertices[i] for i in e.vertices]})
    group.add(loop_verts[:1], 1.0, 'REPLACE')
    bpy.ops.object.mode_set(mode='EDIT')
    snap = snapshot(obj)
    ok, message, _ = fill()
    check("one corner in the vertex group: refused as fewer than two corners",
          not ok and "fewer than two corners" in message, message)
    check("one corner: mesh unchanged", snapshot(obj) == snap)
    bpy.ops.object.mode_set(mode='OBJECT')
    group.add(loop_verts, 1.0, 'REPLACE')  # all 16 loop vertices ...
    bpy.ops.object.mode_set(mode='EDIT')
    select_boundary(obj)
    ok, message, _ = fill()
    check("16 corners of one edge each: filled", ok, message)


def test_server_error():
    """A typed error of the server reaches the user with its message: 17 corners from the
    vertex group (the server takes at most 16 sides)."""
    obj = make_object("server error", grid_hole(6, 4))
    bpy.ops.object.mode_set(mode='OBJECT')
    loop_verts = [v.index for v in obj.data.vertices if key(v.co) in hole_keys]
    check("server error: a loop of 20 vertices", len(loop_verts) == 20, str(len(loop_verts)))
    group = obj.vertex_groups.new(name="quadpatch_corners")
    group.add(loop_verts[:17], 1.0, 'REPLACE')
    bpy.ops.object.mode_set(mode='EDIT')
    select_boundary(obj)
    snap = snapshot(obj)
    ok, message, _ = fill()
    check("17 corners: the server's typed error is shown",
          not ok and "unsupported_sides" in message and "16 sides" in message, message)
    check("17 corners: mesh unchanged", snapshot(obj) == snap)


def test_vertex_group_l():
    """Corners from the vertex group on an L-shaped hole (its notch made a corner)."""
    obj = make_object("L hole", l_hole())
    bpy.ops.object.mode_set(mode='OBJECT')
    me = obj.data
    turns = {(-3, -3), (3, -3), (3, 0), (0, 0), (0, 3), (-3, 3)}
    group = obj.vertex_groups.new(name="quadpatch_corners")
    group.add([v.index for v in me.vertices if (round(v.co.x), round(v.co.y)) in turns
               and abs(v.co.x - round(v.co.x)) < 1e-6 and abs(v.co.y - round(v.co.y)) < 1e-6],
              1.0, 'REPLACE')
    bpy.ops.object.mode_set(mode='EDIT')
    select_boundary(obj)
    before = Before(obj)
    ok, message, _ = fill()
    check("L hole with the corner group: filled", ok, message)
    if ok:
        validate("L hole", obj, before)
        last = bpy.context.window_manager.quadpatch_last
        check("L hole: six corners from the group", len(last.sides.split(",")) == 6, last.sides)


def test_redo_options():
    """Sides, corner offset, alternative and adjust steps each give a valid, different fill
    (the redo panel re-runs the operator with these properties); on the hexagon's six corners
    (Sides = 6), whose layouts have alternatives and variables."""
    def hexagon():
        return polygon_hole(6, 6)

    layouts = {}
    for label, props in (("default", {}), ("num_sides=3", {"num_sides": 3}),
                         ("corner_offset=1", {"corner_offset": 1}),
                         ("alternative=1", {"alternative": 1}),
                         ("alternative=2", {"alternative": 2})):
        obj = make_object("options", hexagon())
        select_boundary(obj)
        before = Before(obj)
        ok, message, _ = fill(**{"num_sides": 6, **props})
        check(f"options {label}: filled", ok, message)
        if ok:
            validate(f"options {label}", obj, before)
            last = bpy.context.window_manager.quadpatch_last
            layouts[label] = (last.sides, last.corners, last.layout, last.variables)
    if len(layouts) == 5:
        check("num_sides=3 gives three sides", len(layouts["num_sides=3"][0].split(",")) == 3)
        check("corner_offset=1 makes the next corner corner 0",
              layouts["corner_offset=1"][1].split(",")[0] == layouts["default"][1].split(",")[1],
              str(layouts))
        check("alternatives 1 and 2 are other layouts",
              len({layouts[k][2:] for k in ("default", "alternative=1", "alternative=2")}) == 3,
              str(layouts))
    obj = make_object("adjust", hexagon())
    select_boundary(obj)
    ok, message, _ = fill(num_sides=6)
    last = bpy.context.window_manager.quadpatch_last
    variables = dict(kv.split("=") for kv in last.variables.split(", ") if kv)
    can = dict(kv.split(":") for kv in last.controls.split(", ") if kv)
    up = sorted(k for k, v in can.items() if "+" in v)
    down = sorted(k for k, v in can.items() if "-" in v)
    check("adjust: the layout has variables that can step both ways", ok and up and down,
          last.controls)
    if not (up and down):
        return
    for name, steps in ((up[0], 1), (up[0], 2), (down[0], -1)):
        obj = make_object("adjust", hexagon())
        select_boundary(obj)
        before = Before(obj)
        ok, message, _ = fill(num_sides=6, adjust_variable=name, adjust_steps=steps)
        check(f"adjust {name} {steps:+d}: filled", ok, message)
        if not ok:
            continue
        validate(f"adjust {name} {steps:+d}", obj, before)
        after = dict(kv.split("=") for kv in
                     bpy.context.window_manager.quadpatch_last.variables.split(", ") if kv)
        check(f"adjust {name} {steps:+d}: {name} moved by {steps} (or stopped with a warning)",
              int(after[name]) - int(variables[name]) in ((steps, 1) if steps > 1 else (steps,)),
              f"{variables} -> {after}")
    obj = make_object("adjust", hexagon())
    select_boundary(obj)
    ok, message, _ = fill(num_sides=6, adjust_variable="nope", adjust_steps=1)
    check("adjust an unknown variable: refused, naming the layout's variables",
          not ok and "not a variable" in message and up[0] in message, message)


def test_undo():
    """A fill is one undo step: one Undo gives back the mesh before it, Redo the fill."""
    obj = make_object("undo", grid_hole(4, 4))
    select_boundary(obj)
    bpy.ops.ed.undo_push(message="before the fill")
    snap = snapshot(obj)
    faces_before = len(edit_bm(obj).faces)
    bpy.ops.mesh.quadpatch_fill('EXEC_DEFAULT', True)  # True: push an undo step, as the UI does
    filled = len(edit_bm(obj).faces)
    check("undo: filled", filled == faces_before + 16, f"{faces_before} -> {filled}")
    bpy.ops.ed.undo()
    check("undo: one step restores the mesh", snapshot(obj) == snap)
    bpy.ops.ed.redo()
    check("undo: redo fills again", len(edit_bm(obj).faces) == filled)


def test_round_trip():
    """Fill time of a 40-edge loop (10 x 10 hole), Blender -> server -> mesh built."""
    times = []
    for _ in range(7):
        obj = make_object("timing", grid_hole(10, 10, grid=30))
        select_boundary(obj)
        ok, message, seconds = fill()
        if not ok:
            check("40-edge loop: filled", ok, message)
            return
        times.append(seconds)
    check("40-edge loop: filled", len(times) == 7)
    last = bpy.context.window_manager.quadpatch_last
    check("40-edge loop: the loop has 40 edges",
          sum(int(s) for s in last.sides.split(",")) == 40, last.sides)
    figure("40-edge loop fill round trip (operator, 7 runs)",
           f"median {statistics.median(times) * 1000:.1f} ms, min {min(times) * 1000:.1f} ms, "
           f"max {max(times) * 1000:.1f} ms")


def test_zip_install():
    """The zipped folder installs and fills (Blender's own add-on installer)."""
    addon_utils.disable(ADDON, default_set=True)
    for name in [m for m in sys.modules if m == ADDON or m.startswith(ADDON + ".")]:
        del sys.modules[name]
    sys.path.remove(args.addons)
    bpy.ops.preferences.addon_install(filepath=args.zip, overwrite=True)
    addon_utils.enable(ADDON, default_set=True, handle_error=None)
    module = sys.modules.get(ADDON)
    check("zip: installed outside the tree",
          module is not None and not os.path.abspath(module.__file__).startswith(
              os.path.abspath(args.addons)), getattr(module, "__file__", "not loaded"))
    prefs().server_url = args.url
    obj = make_object("zip", grid_hole(4, 4))
    select_boundary(obj)
    before = Before(obj)
    ok, message, _ = fill()
    check("zip: filled with the installed add-on", ok, message)
    if ok:
        validate("zip", obj, before)


def main():
    global CHOOSES
    prefs().server_url = args.url
    CHOOSES = server_chooses_corners()
    # The server under test is this tree's: it must take boundary.loop, so every corner check
    # and the comparison's hold run.
    check("the server chooses the corners of a loop (boundary.loop)", CHOOSES)
    started = time.perf_counter()
    for test in (test_sphere, test_suzanne, test_polygons, test_corner_sets, test_cylinder,
                 test_ngon,
                 test_free_loop, test_odd,
                 test_errors, test_server_error, test_vertex_group_l, test_redo_options,
                 test_undo, test_round_trip):
        try:
            test()
        except Exception as e:  # a broken case fails, the others still run
            import traceback
            traceback.print_exc()
            check(f"{test.__name__} ran", False, repr(e))
    import compare
    try:
        compare.run(check, figure, docs=args.docs, hold=True)
    except Exception as e:
        import traceback
        traceback.print_exc()
        check("compare ran", False, repr(e))
    import remesh_test
    remesh_test.run(check, figure, args.dead_url, docs=args.docs)
    if args.zip:
        try:
            test_zip_install()
        except Exception as e:
            import traceback
            traceback.print_exc()
            check("zip install ran", False, repr(e))
    figure("blender cases wall time", f"{time.perf_counter() - started:.1f} s")
    print(f"{passed} passed, {failed} failed")
    sys.stdout.flush()
    os._exit(0 if failed == 0 else 1)


main()
