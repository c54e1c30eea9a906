"""`make demo`: a batch job in blender --background showing what Marionette does.

blender -b --factory-startup --python-exit-code 1 --addons marionette --python scripts/demo.py -- --output build/demo

Loads the limb fixture, bends the limb with an FFD lattice (Bernstein volume),
renders one frame with Cycles on the CPU and prints the PNG's path.
"""
import argparse
import math
import os
import sys

import bpy
from mathutils import Vector

HERE = os.path.dirname(os.path.abspath(__file__))
FIXTURE = os.path.join(HERE, "..", "blend_fixtures", "limb.blend")


def bend_with_ffd(limb):
    """A 4x4x6 lattice around the limb; its upper half swings like an elbow."""
    bpy.context.view_layer.objects.active = limb
    limb.select_set(True)
    result = bpy.ops.marionette.ffd_add(resolution=(4, 4, 6), margin=0.1)
    if result != {'FINISHED'}:
        raise RuntimeError("ffd_add failed: %s" % result)
    lat = limb.marionette.deformers[0].control
    zs = sorted({round(p.co.z, 6) for p in lat.data.points})
    z0, z1 = zs[0], zs[-1]
    for p in lat.data.points:
        t = (p.co.z - z0) / (z1 - z0)          # 0 at the shoulder, 1 at the hand
        angle = math.radians(55) * max(0.0, t - 0.35) / 0.65
        c, s = math.cos(angle), math.sin(angle)
        pivot_z = z0 + 0.35 * (z1 - z0)
        y, z = p.co.y, p.co.z - pivot_z
        if t > 0.35:
            p.co_deform = Vector((p.co.x * (1 + 0.15 * math.sin(math.pi * t)), y * c - z * s, pivot_z + y * s + z * c))
        else:
            p.co_deform = Vector((p.co.x * (1 + 0.15 * math.sin(math.pi * t)), y, p.co.z))
    lat.data.update_tag()
    lat.hide_render = True
    return lat


def render(scene, path):
    scene.render.engine = 'CYCLES'
    scene.cycles.device = 'CPU'
    scene.cycles.samples = 16
    scene.cycles.use_denoising = False  # Debian's Blender has no OpenImageDenoise
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = 'PNG'
    scene.render.filepath = path
    world = scene.world or bpy.data.worlds.new("World")
    scene.world = world
    world.color = (0.05, 0.06, 0.08)
    for mat in bpy.data.materials:  # Cycles reads node materials: give each its viewport colour
        mat.use_nodes = True
        mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = mat.diffuse_color
    bpy.ops.render.render(write_still=True)


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    ap = argparse.ArgumentParser()
    ap.add_argument("--output", default=os.path.join(HERE, "..", "build", "demo"))
    args = ap.parse_args(argv)
    bpy.ops.wm.open_mainfile(filepath=FIXTURE, load_ui=False)
    limb = bpy.data.objects["test_limb"]
    bend_with_ffd(limb)
    bpy.context.view_layer.update()
    out = os.path.abspath(args.output)
    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, "marionette_demo.png")
    render(bpy.context.scene, path)
    if not os.path.exists(path):
        raise RuntimeError("the render did not write %s" % path)
    print("marionette: demo image written to %s" % path)


main()
