"""Preferences, the record of the last fill, the sidebar panel and the menu entry."""

import bpy

from . import operators
from . import quadpatch_client as qpc


class QuadpatchPreferences(bpy.types.AddonPreferences):
    bl_idname = __package__

    server_url: bpy.props.StringProperty(
        name="Server URL", default=qpc.default_url(),
        description="Base URL of the quadpatch server (default: $QUADPATCH_URL when set, else "
        "http://127.0.0.1:8080)")
    timeout: bpy.props.FloatProperty(
        name="Timeout", default=operators.DEFAULT_TIMEOUT, min=0.1, max=600.0,
        unit='TIME_ABSOLUTE',
        description="Seconds to wait for the server before giving up")

    def draw(self, context):
        layout = self.layout
        layout.prop(self, "server_url")
        layout.prop(self, "timeout")
        layout.operator("quadpatch.check_server")


class QuadpatchLastFill(bpy.types.PropertyGroup):
    """What the sidebar shows about the last fill (not saved with the file)."""

    valid: bpy.props.BoolProperty(default=False)
    layout: bpy.props.StringProperty()
    variables: bpy.props.StringProperty()
    controls: bpy.props.StringProperty()  # "p0:+-, x:+": which way each variable can step
    sides: bpy.props.StringProperty()
    corners: bpy.props.StringProperty()  # vertex indices, corner 0 first
    corner_source: bpy.props.StringProperty()  # "server", "vertex group", ...
    corner_sets: bpy.props.IntProperty()  # how many corner sets the server offered
    corner_set: bpy.props.IntProperty()  # which of them (1 = the server's choice)
    corner_score: bpy.props.StringProperty()  # the score of that set, as the server gave it
    loop: bpy.props.StringProperty()  # the loop's vertex indices in order from corner 0
    faces: bpy.props.IntProperty()
    irregular: bpy.props.IntProperty()
    layout_irregular: bpy.props.IntProperty()  # the layout's own count (pattern)
    triangles: bpy.props.IntProperty()
    has_quality: bpy.props.BoolProperty()
    min_scaled_jacobian: bpy.props.FloatProperty()
    mean_scaled_jacobian: bpy.props.FloatProperty()
    poor_quads: bpy.props.IntProperty()
    inverted_quads: bpy.props.IntProperty()
    ring: bpy.props.StringProperty()
    milliseconds: bpy.props.FloatProperty()
    calls: bpy.props.IntProperty()


class QuadpatchLastRemesh(bpy.types.PropertyGroup):
    """What the sidebar shows about the last Remesh Faces (not saved with the file)."""

    valid: bpy.props.BoolProperty(default=False)
    patches: bpy.props.IntProperty()
    faces: bpy.props.IntProperty()
    curves: bpy.props.IntProperty()
    border: bpy.props.IntProperty()
    edge_length: bpy.props.FloatProperty()
    deviation: bpy.props.FloatProperty()
    optimal: bpy.props.BoolProperty()
    irregular: bpy.props.IntProperty()
    max_valence: bpy.props.IntProperty()
    min_scaled_jacobian: bpy.props.FloatProperty()
    mean_scaled_jacobian: bpy.props.FloatProperty()
    inverted_quads: bpy.props.IntProperty()
    milliseconds: bpy.props.FloatProperty()


class VIEW3D_PT_quadpatch(bpy.types.Panel):
    bl_label = "quadpatch"
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "quadpatch"

    def draw(self, context):
        layout = self.layout
        prefs = operators.preferences(context)
        if getattr(prefs, "stored", True):
            layout.prop(prefs, "server_url", text="Server")
        else:  # registered by a script: no stored preferences to edit
            layout.label(text=f"Server: {prefs.server_url} ($QUADPATCH_URL)")
        row = layout.row(align=True)
        row.operator("mesh.quadpatch_fill", icon='MOD_REMESH')
        row.operator("quadpatch.check_server", text="", icon='URL')
        layout.operator("mesh.quadpatch_remesh", icon='MOD_REMESH')
        draw_last_remesh(layout, context.window_manager.quadpatch_last_remesh)
        last = context.window_manager.quadpatch_last
        if not last.valid:
            layout.label(text="No fill yet")
            return
        box = layout.box()
        box.label(text=f"Layout: {last.layout}")
        if last.variables:
            box.label(text=f"Variables: {last.variables}")
        if last.controls:
            box.label(text=f"Can step: {last.controls}")
        box.label(text=f"N = {len(last.sides.split(','))} sides: {last.sides}")
        if last.corner_sets:
            box.label(text=f"Corners {last.corner_set} of {last.corner_sets} (server): "
                      f"{last.corner_score}")
        else:
            box.label(text=f"Corners from the {last.corner_source}")
        box.label(text=f"Irregular vertices: {last.irregular}")
        box.label(text=f"Faces: {last.faces}"
                  + (f" ({last.triangles} triangle)" if last.triangles else ""))
        if last.has_quality:
            box.label(text=f"Scaled Jacobian: min {last.min_scaled_jacobian:.2f}, "
                      f"mean {last.mean_scaled_jacobian:.2f}")
            box.label(text=f"Poor quads: {last.poor_quads}, folded: {last.inverted_quads}")
        box.label(text=f"Ring: {last.ring}")
        box.label(text=f"Round trip: {last.milliseconds:.0f} ms ({last.calls} request"
                  + ("s)" if last.calls != 1 else ")"))


def draw_last_remesh(layout, last):
    if not last.valid:
        return
    box = layout.box()
    box.label(text=f"Remesh: {last.faces} quads from {last.patches} faces")
    box.label(text=f"Curves: {last.curves} ({last.border} on the border), edge length "
              f"{last.edge_length:.3g}")
    box.label(text=f"Deviation: {last.deviation:.1f}" + (" (optimal)" if last.optimal else ""))
    box.label(text=f"Irregular vertices: {last.irregular}, max valence {last.max_valence}")
    box.label(text=f"Scaled Jacobian: min {last.min_scaled_jacobian:.2f}, "
              f"mean {last.mean_scaled_jacobian:.2f}; folded: {last.inverted_quads}")
    box.label(text=f"Round trip: {last.milliseconds:.0f} ms")


def menu_entry(self, context):
    self.layout.operator("mesh.quadpatch_fill")
    self.layout.operator("mesh.quadpatch_remesh")


classes = (QuadpatchPreferences, QuadpatchLastFill, QuadpatchLastRemesh, VIEW3D_PT_quadpatch)


def register_extras():
    bpy.types.WindowManager.quadpatch_last = bpy.props.PointerProperty(type=QuadpatchLastFill)
    bpy.types.WindowManager.quadpatch_last_remesh = bpy.props.PointerProperty(
        type=QuadpatchLastRemesh)
    bpy.types.VIEW3D_MT_edit_mesh_faces.append(menu_entry)


def unregister_extras():
    bpy.types.VIEW3D_MT_edit_mesh_faces.remove(menu_entry)
    del bpy.types.WindowManager.quadpatch_last_remesh
    del bpy.types.WindowManager.quadpatch_last
