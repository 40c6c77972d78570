# Writes the benchmark cages of bench/network_bench.cpp as OBJ files into a folder, with
# Blender's own primitives and modifiers (run headless):
#   blender -b --factory-startup -noaudio --python-exit-code 1 --python bench/network_cages.py -- OUT
# suzanne_planar: Suzanne subdivided twice, then planar-decimated (faces of 3..16 sides);
# uv_sphere: quads with triangle fans at the poles; bevel_cube: a cube with bevelled edges
# (quads, triangles at the corners); cube_sub: a cube subdivided four times (1,536 quads);
# suzanne_sub: Suzanne subdivided twice (7,872 quads); ico: an icosphere (320 triangles).
import os
import sys

import bpy

out = sys.argv[sys.argv.index("--") + 1]
os.makedirs(out, exist_ok=True)


def clear():
    bpy.ops.object.select_all(action="SELECT")
    bpy.ops.object.delete()


def apply(obj, kind, **settings):
    mod = obj.modifiers.new(kind.lower(), kind)
    for k, v in settings.items():
        setattr(mod, k, v)
    bpy.context.view_layer.objects.active = obj
    bpy.ops.object.modifier_apply(modifier=mod.name)


def write(name, obj, max_sides=16):
    mesh = obj.data
    # Faces above max_sides are split (triangle fan of their polygon is too coarse; poke
    # them instead) so that every patch is within the service's limit.
    big = [p.index for p in mesh.polygons if len(p.vertices) > max_sides]
    if big:
        bpy.ops.object.mode_set(mode="EDIT")
        bpy.ops.mesh.select_all(action="DESELECT")
        bpy.ops.object.mode_set(mode="OBJECT")
        for i in big:
            mesh.polygons[i].select = True
        bpy.ops.object.mode_set(mode="EDIT")
        bpy.ops.mesh.poke()
        bpy.ops.object.mode_set(mode="OBJECT")
    path = os.path.join(out, name + ".obj")
    with open(path, "w") as f:
        for v in mesh.vertices:
            f.write("v %.9g %.9g %.9g\n" % tuple(obj.matrix_world @ v.co))
        for p in mesh.polygons:
            f.write("f " + " ".join(str(i + 1) for i in p.vertices) + "\n")
    print(name, len(mesh.vertices), "vertices", len(mesh.polygons), "faces")


clear()
bpy.ops.mesh.primitive_monkey_add()
o = bpy.context.active_object
apply(o, "SUBSURF", levels=2, render_levels=2)
apply(o, "DECIMATE", decimate_type="DISSOLVE", angle_limit=0.35)
write("suzanne_planar", o)

clear()
bpy.ops.mesh.primitive_uv_sphere_add(segments=32, ring_count=16)
write("uv_sphere", bpy.context.active_object)

clear()
bpy.ops.mesh.primitive_cube_add()
o = bpy.context.active_object
apply(o, "BEVEL", width=0.2, segments=2)
write("bevel_cube", o)

clear()
bpy.ops.mesh.primitive_cube_add()
o = bpy.context.active_object
apply(o, "SUBSURF", levels=4, render_levels=4)
write("cube_sub", o)

clear()
bpy.ops.mesh.primitive_monkey_add()
o = bpy.context.active_object
apply(o, "SUBSURF", levels=2, render_levels=2)
write("suzanne_sub", o)

clear()
bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=3)
write("ico", bpy.context.active_object)
