"""The add-on registered by a script, as pipelines and add-on developers do: `import
quadpatch_blender; quadpatch_blender.register()` with no entry in Blender's add-on list, so no
stored preferences. The operator and the sidebar must take the preferences' defaults, the
server URL from $QUADPATCH_URL (read at each call).

Run by tests/blender/run.sh in a Blender of its own:
  QUADPATCH_URL=URL blender -b --factory-startup -noaudio --python-exit-code 1 \
      --python register_test.py -- --addons DIR --dead-url URL
"""

import argparse
import os
import sys

import bmesh
import bpy

argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
parser = argparse.ArgumentParser()
parser.add_argument("--addons", required=True)
parser.add_argument("--dead-url", required=True)
args = parser.parse_args(argv)

passed = 0
failed = 0


def check(name, ok, detail=""):
    global passed, failed
    if ok:
        passed += 1
    else:
        failed += 1
        print(f"FAIL: register by script: {name}" + (f": {detail}" if detail else ""))


def hole_object():
    """A 6 x 6 grid with its middle 2 x 2 faces deleted, in Edit Mode, the hole's border
    selected."""
    bm = bmesh.new()
    bmesh.ops.create_grid(bm, x_segments=6, y_segments=6, size=3)
    middle = [f for f in bm.faces if all(abs(v.co.x) <= 1 + 1e-6 and abs(v.co.y) <= 1 + 1e-6
                                         for v in f.verts)]
    bmesh.ops.delete(bm, geom=middle, context='FACES_ONLY')
    me = bpy.data.meshes.new("hole")
    bm.to_mesh(me)
    bm.free()
    obj = bpy.data.objects.new("hole", me)
    bpy.context.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    bpy.ops.object.mode_set(mode='EDIT')
    bpy.ops.mesh.select_mode(type='EDGE')
    bm = bmesh.from_edit_mesh(me)
    for e in bm.edges:
        e.select_set(e.is_boundary and all(abs(v.co.x) <= 1 + 1e-6 and abs(v.co.y) <= 1 + 1e-6
                                           for v in e.verts))
    bmesh.update_edit_mesh(me)
    return obj


def face_count(obj):
    return len(bmesh.from_edit_mesh(obj.data).faces)


def fill():
    try:
        return bpy.ops.mesh.quadpatch_fill(), ""
    except RuntimeError as e:
        return None, str(e)


class RecordingLayout:
    """Stands in for a panel's UILayout: records what is drawn."""

    def __init__(self, log):
        self.log = log
        self.use_property_split = False

    def prop(self, data, name, **kw):
        self.log.append(("prop", name, getattr(data, name)))

    def label(self, text="", **kw):
        self.log.append(("label", text))

    def operator(self, idname, **kw):
        self.log.append(("operator", idname))

    def row(self, **kw):
        return self

    def box(self):
        return self

    def column(self, **kw):
        return self


def main():
    url = os.environ["QUADPATCH_URL"]
    sys.path.insert(0, args.addons)
    import quadpatch_blender
    quadpatch_blender.register()
    check("Blender lists no add-on entry for it",
          "quadpatch_blender" not in bpy.context.preferences.addons)
    from quadpatch_blender import operators
    prefs = operators.preferences(bpy.context)
    check("the preferences fall back to $QUADPATCH_URL", prefs.server_url == url,
          prefs.server_url)
    check("the timeout falls back to its default", prefs.timeout == operators.DEFAULT_TIMEOUT,
          str(prefs.timeout))

    obj = hole_object()
    before = face_count(obj)
    result, message = fill()
    check("the operator fills", result == {'FINISHED'}, message)
    check("the hole got its 4 faces", face_count(obj) == before + 4,
          f"{before} -> {face_count(obj)}")
    last = bpy.context.window_manager.quadpatch_last
    check("the sidebar's record is kept", last.valid and last.faces == 4, str(last.faces))

    from quadpatch_blender import ui
    log = []
    try:
        ui.VIEW3D_PT_quadpatch.draw(type("Panel", (), {"layout": RecordingLayout(log)})(),
                                    bpy.context)
        drawn = ""
    except Exception as e:  # the panel must draw whatever the preferences are
        drawn = repr(e)
    check("the sidebar draws", drawn == "", drawn)
    check("the sidebar names the server URL",
          any(item[0] == "label" and url in item[1] for item in log), str(log))

    # The redo panel: the fill's properties and, when the server chose the corners, the sets.
    log = []
    props = {"num_sides": 0, "corner_set": 1, "corner_offset": 0, "alternative": 0,
             "prefer": 'SERVER', "odd": 'ERROR', "adjust_variable": "", "adjust_steps": 0,
             "use_ring": True, "crease_angle": 60.0, "layout": RecordingLayout(log)}
    try:
        operators.MESH_OT_quadpatch_fill.draw(type("Redo", (), props)(), bpy.context)
        drawn = ""
    except Exception as e:
        drawn = repr(e)
    check("the redo panel draws", drawn == "", drawn)
    labels = [item[1] for item in log if item[0] == "label"]
    if last.corner_sets:
        check("the redo panel lists the corner sets with their scores",
              f"Corners 1 of {last.corner_sets}" in labels
              and any("irregular" in text for text in labels), str(labels))

    os.environ["QUADPATCH_URL"] = args.dead_url  # read at each call, not once at import
    bpy.ops.object.mode_set(mode='OBJECT')
    bpy.data.objects.remove(obj)
    obj = hole_object()
    before = face_count(obj)
    result, message = fill()
    check("a changed $QUADPATCH_URL is used by the next call",
          result is None and args.dead_url in message, message)
    check("the failed call changed nothing", face_count(obj) == before)
    os.environ["QUADPATCH_URL"] = url

    quadpatch_blender.unregister()
    check("unregister removes the operator", not hasattr(bpy.types, "MESH_OT_quadpatch_fill"))
    print(f"{passed} passed, {failed} failed")
    sys.stdout.flush()
    os._exit(0 if failed == 0 else 1)


main()
