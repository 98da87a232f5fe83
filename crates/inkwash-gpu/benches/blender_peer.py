"""The Blender peer of `cargo xtask bench`: the same mesh at the same size, cel-shaded with
EEVEE (1 sample; Diffuse BSDF -> Shader to RGB -> a constant colour ramp of 4 tones ->
Emission), one frame or a turntable, PNG out. Timed from outside as a whole process.

Run: xvfb-run -a blender -b --factory-startup -P blender_peer.py -- MESH.obj W H OUT FRAMES
(OUT is a file for FRAMES = 1, else a frame pattern such as /tmp/t/####.png).
Exit status 3 when the mesh cannot be imported.
"""

import math
import sys

import bpy
from mathutils import Vector

NO_MESH = 3


def main(argv):
    mesh, width, height, out, frames = argv[0], int(argv[1]), int(argv[2]), argv[3], int(argv[4])
    bpy.ops.wm.read_factory_settings(use_empty=True)
    try:
        bpy.ops.wm.obj_import(filepath=mesh)
    except Exception as e:  # an unreadable mesh
        print(f"error: {mesh}: {e}", file=sys.stderr)
        sys.exit(NO_MESH)
    objs = [o for o in bpy.context.scene.objects if o.type == "MESH"]
    if not objs:
        print(f"error: {mesh}: no mesh imported", file=sys.stderr)
        sys.exit(NO_MESH)
    obj = objs[0]
    scene = bpy.context.scene

    # The cel material: diffuse lighting quantised to 4 tones by a constant ramp.
    mat = bpy.data.materials.new("cel")
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    nodes.clear()
    diffuse = nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    to_rgb = nodes.new("ShaderNodeShaderToRGB")
    ramp = nodes.new("ShaderNodeValToRGB")
    ramp.color_ramp.interpolation = "CONSTANT"
    elems = ramp.color_ramp.elements
    # inkwash's watercolour band tones (1, 0.84, 0.68, 0.52) of the same blue.
    blue = (0.35, 0.5, 0.8)
    tones = ((0.0, 0.52), (0.25, 0.68), (0.5, 0.84), (0.75, 1.0))
    elems[0].position = tones[0][0]
    elems[1].position = tones[1][0]
    for pos, _ in tones[2:]:
        elems.new(pos)
    for e, (_, t) in zip(elems, tones):
        e.color = (blue[0] * t, blue[1] * t, blue[2] * t, 1.0)
    emission = nodes.new("ShaderNodeEmission")
    output = nodes.new("ShaderNodeOutputMaterial")
    links.new(diffuse.outputs["BSDF"], to_rgb.inputs["Shader"])
    links.new(to_rgb.outputs["Color"], ramp.inputs["Fac"])
    links.new(ramp.outputs["Color"], emission.inputs["Color"])
    links.new(emission.outputs["Emission"], output.inputs["Surface"])
    obj.data.materials.clear()
    obj.data.materials.append(mat)

    # Frame the mesh's bounding sphere, as inkwash's camera does.
    bpy.context.view_layer.update()
    corners = [obj.matrix_world @ Vector(c) for c in obj.bound_box]
    centre = sum(corners, Vector()) / 8.0
    radius = max((c - centre).length for c in corners)
    cam_data = bpy.data.cameras.new("camera")
    cam_data.lens_unit = "FOV"
    cam_data.angle = math.radians(45.0)
    cam = bpy.data.objects.new("camera", cam_data)
    scene.collection.objects.link(cam)
    cam.location = centre + Vector((0.0, -radius * 4.5, radius * 1.0))
    cam.rotation_euler = (centre - cam.location).to_track_quat("-Z", "Y").to_euler()
    scene.camera = cam
    light = bpy.data.lights.new("sun", type="SUN")
    light.energy = 2.5
    sun = bpy.data.objects.new("sun", light)
    scene.collection.objects.link(sun)
    sun.rotation_euler = (math.radians(45.0), 0.0, math.radians(30.0))

    # A dim world, so the sun alone lights the tones.
    world = bpy.data.worlds.new("paper")
    world.color = (0.03, 0.03, 0.03)
    scene.world = world
    scene.view_settings.view_transform = "Standard"
    scene.render.engine = "BLENDER_EEVEE"
    scene.eevee.taa_render_samples = 1
    scene.render.resolution_x, scene.render.resolution_y = width, height
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.compression = 15
    scene.render.filepath = out
    if frames <= 1:
        bpy.ops.render.render(write_still=True)
        return
    # A turntable: one full turn about the vertical over `frames` frames.
    scene.frame_start, scene.frame_end = 0, frames - 1
    obj.rotation_mode = "XYZ"
    obj.rotation_euler = (0.0, 0.0, 0.0)
    obj.keyframe_insert("rotation_euler", frame=0)
    obj.rotation_euler = (0.0, 0.0, 2.0 * math.pi * (frames - 1) / frames)
    obj.keyframe_insert("rotation_euler", frame=frames - 1)
    for fc in obj.animation_data.action.fcurves:
        for k in fc.keyframe_points:
            k.interpolation = "LINEAR"
    bpy.ops.render.render(animation=True)


if __name__ == "__main__":
    main(sys.argv[sys.argv.index("--") + 1:])
