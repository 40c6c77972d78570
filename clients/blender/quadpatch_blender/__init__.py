"""quadpatch for Blender: fills a hole or an N-gon with quads from a quadpatch server.

Edit Mode, select the border edges of one hole (or one face), then Face > quadpatch Fill
(`bpy.ops.mesh.quadpatch_fill()`); or select faces (a cage, or a region of a model), then
Face > quadpatch Remesh Faces (`bpy.ops.mesh.quadpatch_remesh()`). The sidebar's quadpatch tab
shows the last of each. See docs/blender.md in the quadpatch repository.
"""

bl_info = {
    "name": "quadpatch",
    "author": "quadpatch",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Edit Mode > Face > quadpatch Fill / quadpatch Remesh Faces; "
    "Sidebar > quadpatch",
    "description": "Fill a hole or an N-gon with a pattern-based quad patch from a quadpatch "
    "server",
    "category": "Mesh",
}

if "bpy" in locals():  # script reload (F3 > Reload Scripts): reload the submodules too
    import importlib

    for _name in ("quadpatch_client", "geometry", "fill", "remesh", "operators", "ui"):
        if _name in locals():
            importlib.reload(locals()[_name])

import bpy  # noqa: E402

from . import quadpatch_client, geometry, fill, remesh, operators, ui  # noqa: E402,F401

_classes = ui.classes + operators.classes


def register():
    for cls in _classes:
        bpy.utils.register_class(cls)
    ui.register_extras()


def unregister():
    ui.unregister_extras()
    for cls in reversed(_classes):
        bpy.utils.unregister_class(cls)
