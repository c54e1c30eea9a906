"""Regenerates blend_fixtures/: `make fixtures`, or
blender -b --factory-startup --python-exit-code 1 --addons marionette --python scripts/make_fixtures.py -- blend_fixtures [NAME ...]

Each fixture is built from scratch in a factory-empty scene, so the files are
reproducible. Following Blender's mesh_test.py, a fixture holds `test_*`
objects and, where a test compares meshes, `expected_*` objects computed by
Blender's own implementation (never by Marionette).
"""
import math
import os
import sys

import bpy
from mathutils import Euler, Matrix, Vector


def _empty_scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.context.preferences.filepaths.save_version = 0  # no .blend1 backups beside fixtures
    return bpy.context.scene


def _link(obj):
    bpy.context.scene.collection.objects.link(obj)
    return obj


def _apply_modifiers(obj, name):
    """A new object holding obj's evaluated mesh: Blender's result, frozen."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    mesh = bpy.data.meshes.new_from_object(obj.evaluated_get(depsgraph))
    expected = _link(bpy.data.objects.new(name, mesh))
    expected.matrix_world = obj.matrix_world
    return expected


def limb_mesh(name, radius=0.25, length=2.0, segments=32, rings=48):
    """A capped tube along +Z from the origin, `rings` loops high: an arm-like test mesh."""
    verts, faces = [], []
    for r in range(rings + 1):
        z = length * r / rings
        for s in range(segments):
            a = 2 * math.pi * s / segments
            verts.append((radius * math.cos(a), radius * math.sin(a), z))
    for r in range(rings):
        for s in range(segments):
            a, b = r * segments + s, r * segments + (s + 1) % segments
            faces.append((a, b, b + segments, a + segments))
    faces.append(tuple(reversed(range(segments))))
    faces.append(tuple(range(rings * segments, (rings + 1) * segments)))
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    mesh.validate()
    obj = _link(bpy.data.objects.new(name, mesh))
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    return obj


def lattice(name, points, matrix):
    lat = bpy.data.lattices.new(name)
    lat.points_u, lat.points_v, lat.points_w = points
    return _link_obj(name, lat, matrix)


def _link_obj(name, data, matrix):
    obj = _link(bpy.data.objects.new(name, data))
    obj.matrix_world = matrix
    return obj


def build_ffd(path):
    """FFD: meshes beside Blender Lattice modifiers on the same lattices."""
    _empty_scene()
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=4, radius=0.8, location=(0.3, -0.2, 0.1))
    sphere = bpy.context.active_object
    sphere.name = "test_ffd_linear"
    sphere.rotation_euler = (0.2, 0.1, -0.3)
    group = sphere.vertex_groups.new(name="mask")
    group.add([v.index for v in sphere.data.vertices if v.co.x > 0], 1.0, 'REPLACE')
    group.add([v.index for v in sphere.data.vertices if -0.2 < v.co.x <= 0], 0.5, 'REPLACE')
    frame = Matrix.LocRotScale(Vector((0.25, -0.1, 0.2)), Euler((0.3, -0.2, 0.5)).to_quaternion(),
                               Vector((2.2, 2.0, 1.9)))
    lin = lattice("lattice_linear", (2, 2, 2), frame)
    for axis in "uvw":
        setattr(lin.data, "interpolation_type_" + axis, 'KEY_LINEAR')
    for i, p in enumerate(lin.data.points):
        p.co_deform = p.co + Vector((0.13 * math.sin(i), 0.11 * math.cos(2 * i), 0.09 * (i % 3 - 1)))
    mod = sphere.modifiers.new("Lattice", 'LATTICE')
    mod.object = lin
    _apply_modifiers(sphere, "expected_ffd_linear")
    sphere.modifiers.remove(mod)

    # An animated lattice (object motion and point motion) for frame and bake tests.
    limb = limb_mesh("test_ffd_anim", rings=16)
    anim = lattice("lattice_anim", (4, 4, 4), Matrix.LocRotScale(Vector((0, 0, 1)), None, Vector((0.8, 0.8, 2.3))))
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 1, 10
    for f, bend in ((1, 0.0), (10, 0.6)):
        for p in anim.data.points:
            p.co_deform = p.co + Vector((bend * (p.co.z + 0.5) ** 2, 0, 0))
        anim.location = (0.1 * f, 0, 1)
        anim.keyframe_insert("location", frame=f)
    # Lattice points can't be keyframed directly; a shape key animates them.
    for p in anim.data.points:
        p.co_deform = p.co
    anim.shape_key_add(name="Basis")
    bend_key = anim.shape_key_add(name="Bend")
    for p, k in zip(anim.data.points, bend_key.data):
        k.co = p.co + Vector((0.6 * (p.co.z + 0.5) ** 2, 0, 0))
    bend_key.value = 0.0
    bend_key.keyframe_insert("value", frame=1)
    bend_key.value = 1.0
    bend_key.keyframe_insert("value", frame=10)
    _camera_and_light(scene, Vector((5.5, -5.5, 2.0)), Vector((0.5, 0, 1)))
    scene.render.resolution_x = scene.render.resolution_y = 32
    bpy.ops.wm.save_as_mainfile(filepath=path, compress=True)


def _camera_and_light(scene, eye, target):
    direction = target - eye
    cam = _link_obj("Camera", bpy.data.cameras.new("Camera"),
                    Matrix.Translation(eye) @ direction.to_track_quat('-Z', 'Y').to_matrix().to_4x4())
    scene.camera = cam
    sun = bpy.data.lights.new("Sun", 'SUN')
    sun.energy = 4.0
    _link_obj("Sun", sun, Matrix.LocRotScale(Vector((2, -2, 5)), Euler((0.6, 0.2, 0.4)), None))


def build_limb(path):
    """The demo scene: a limb, a camera and a light."""
    scene = _empty_scene()
    limb = limb_mesh("test_limb")
    mat = bpy.data.materials.new("Skin")
    mat.diffuse_color = (0.8, 0.45, 0.3, 1.0)
    limb.data.materials.append(mat)
    bpy.ops.object.shade_smooth()
    floor_mesh = bpy.data.meshes.new("Floor")
    floor_mesh.from_pydata([(-4, -4, 0), (4, -4, 0), (4, 4, 0), (-4, 4, 0)], [], [(0, 1, 2, 3)])
    floor = _link(bpy.data.objects.new("Floor", floor_mesh))
    floor_mat = bpy.data.materials.new("Floor")
    floor_mat.diffuse_color = (0.35, 0.37, 0.4, 1.0)
    floor.data.materials.append(floor_mat)
    _camera_and_light(scene, Vector((5.2, -1.6, 1.6)), Vector((0, 0.35, 0.95)))
    scene.render.resolution_x, scene.render.resolution_y = 320, 240
    bpy.ops.wm.save_as_mainfile(filepath=path, compress=True)


BUILDERS = {"ffd": build_ffd, "limb": build_limb}


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    out = os.path.abspath(argv[0] if argv else "blend_fixtures")
    names = argv[1:] or sorted(BUILDERS)
    os.makedirs(out, exist_ok=True)
    for name in names:
        path = os.path.join(out, name + ".blend")
        BUILDERS[name](path)
        print("marionette: wrote fixture %s" % path)


main()
