"""Regenerates the glTF fixtures of tests/gltf/ with Blender's own glTF exporter.

    blender -b --factory-startup --python scripts/export-gltf.py -- SHARED_MODELS_DIR OUT_DIR

Writes OUT_DIR/<model>.glb for each OBJ of SHARED_MODELS_DIR (spot, stanford-bunny, ogre,
fandisk, beast), exported without normals so that inkwash computes them as it does for the
OBJ, and OUT_DIR/scene.gltf (+ scene.bin, checker.png): two objects with different
materials, one with a base colour texture, one the child of the other under a non-uniform
scale, a camera, and inkwash parameters in the glaze material's extras. tests/gltf/SHA256SUMS pins what this produces (Blender 3.4.1, Debian
12); `cargo test --test gltf` checks the files against it.
"""

import math
import os
import sys

import bpy

argv = sys.argv[sys.argv.index("--") + 1:]
models, out = argv[0], argv[1]
os.makedirs(out, exist_ok=True)


def clear():
    bpy.ops.wm.read_factory_settings(use_empty=True)


def export(path, fmt, **kw):
    bpy.ops.export_scene.gltf(
        filepath=path,
        export_format=fmt,
        export_yup=True,
        export_apply=True,
        export_animations=False,
        **kw,
    )


for name in ["spot", "stanford-bunny", "ogre", "fandisk", "beast"]:
    clear()
    bpy.ops.import_scene.obj(filepath=os.path.join(models, name + ".obj"))
    export(
        os.path.join(out, name + ".glb"),
        "GLB",
        export_normals=False,
        export_texcoords=False,
        export_materials="NONE",
    )


def material(name, rgba, image=None):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    bsdf = m.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = rgba
    if image is not None:
        tex = m.node_tree.nodes.new("ShaderNodeTexImage")
        tex.image = image
        # Exported as the sampler's NEAREST magnification filter: crisp squares.
        tex.interpolation = "Closest"
        m.node_tree.links.new(tex.outputs["Color"], bsdf.inputs["Base Color"])
    return m


clear()
checker = bpy.data.images.new("checker", 8, 8)
pixels = []
for y in range(8):
    for x in range(8):
        v = 0.9 if (x + y) % 2 == 0 else 0.5
        pixels += [v, v * 0.8, 0.4, 1.0]
checker.pixels = pixels
checker.filepath_raw = os.path.join(out, "checker.png")
checker.file_format = "PNG"
checker.save()

bpy.ops.mesh.primitive_cube_add(size=1.6, location=(0, 0, 0))
table = bpy.context.active_object
table.name = "table"
table.scale = (1.6, 1.0, 0.25)
table.data.materials.append(material("wood", (0.6, 0.4, 0.2, 1.0), checker))
# The checker repeated three times over each face's quarter of the unwrap (REPEAT wrap).
for loop_uv in table.data.uv_layers.active.data:
    loop_uv.uv = (loop_uv.uv[0] * 3.0, loop_uv.uv[1] * 3.0)

bpy.ops.mesh.primitive_ico_sphere_add(radius=0.5, subdivisions=4, location=(0, 0, 2.6))
ball = bpy.context.active_object
ball.name = "ball"
glaze = material("glaze", (0.2, 0.35, 0.8, 1.0))
# A per-material inkwash preset, exported as the material's extras.
glaze["inkwash"] = {"bleeding": 4.0, "granulation": 1.5}
ball.data.materials.append(glaze)
ball.parent = table

bpy.ops.object.camera_add(location=(4.0, -4.0, 3.0))
cam = bpy.context.active_object
cam.name = "view"
cam.data.lens = 40
direction = (table.location - cam.location)
cam.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()
bpy.context.scene.camera = cam
bpy.context.scene.render.resolution_x = 640
bpy.context.scene.render.resolution_y = 480

# Normals are left to inkwash (Blender's smooth normals differ in their last bits from one run
# to the next, which would break the pinned hashes).
export(
    os.path.join(out, "scene.gltf"),
    "GLTF_SEPARATE",
    export_materials="EXPORT",
    export_normals=False,
    export_cameras=True,
    export_extras=True,
)
