"""The character rig of bench_playback: one builder, two sides that differ only in
who evaluates them.

A 316 x 316 quad grid (99,856 vertices, the grid of scenes.grid) in the XY plane,
16 dense shape keys whose values are all animated, 30 deform bones (root, a
9-bone spine, a 2-bone neck and head, two 2-bone arms, two 2-bone legs, a
10-bone tail), 4 influences a vertex from vertex groups named after the bones.
The spine, neck, head and arms are keyed (FK); the legs and the tail follow
animated empties by IK. Every side lives in its own collection, so that the
other side can be excluded from the view layer (and from the depsgraph).

    marionette: shape-key pin + Blendshapes deformer -> Skin (LBS) on the rig,
                Marionette IK: LIMB on each leg, a 10-bone DLS chain on the tail
    blender:    Blender's shape-key mix -> Armature modifier, IK constraints
                (Standard solver) on the same bones and targets
"""
import math

import bpy
import numpy as np

import scenes

FRAMES = 100
KEYS = 16
SIDE = 316  # vertices along each edge of the grid
RANK_WEIGHTS = (0.4, 0.3, 0.2, 0.1)
LEGS = ("leg.L", "leg.R")


def _bones():
    """[(name, head, tail, parent)], 30 bones in the XY plane (z 0.05 above the grid),
    the knees and tail bent a little so that each IK chain has a bend to keep."""
    z = 0.05
    out = [("root", (0, -0.1, z), (0, 0.0, z), None)]
    spine = np.linspace(0.0, 0.6, 10)
    parent = "root"
    for i in range(9):
        name = "spine.%02d" % i
        out.append((name, (0, spine[i], z), (0, spine[i + 1], z), parent))
        parent = name
    out.append(("neck", (0, 0.6, z), (0, 0.75, z), parent))
    out.append(("head", (0, 0.75, z), (0, 0.95, z), "neck"))
    for side, sx in (("L", 1), ("R", -1)):
        out.append(("arm.%s" % side, (0.05 * sx, 0.5, z), (0.4 * sx, 0.55, z), "spine.07"))
        out.append(("forearm.%s" % side, (0.4 * sx, 0.55, z), (0.8 * sx, 0.6, z), "arm.%s" % side))
        out.append(("thigh.%s" % side, (0.05 * sx, -0.05, z), (0.4 * sx, -0.35, z + 0.25), "root"))
        out.append(("shin.%s" % side, (0.4 * sx, -0.35, z + 0.25), (0.75 * sx, -0.7, z), "thigh.%s" % side))
    tail = [(0.3 * math.sin(2.2 * t), -0.1 - 0.85 * t, z + 0.02 * math.sin(5 * t)) for t in np.linspace(0, 1, 11)]
    parent = "root"
    for i in range(10):
        name = "tail.%02d" % i
        out.append((name, tail[i], tail[i + 1], parent))
        parent = name
    assert len(out) == 30
    return out


FK_BONES = ["spine.%02d" % i for i in range(9)] + ["neck", "head", "arm.L", "forearm.L", "arm.R", "forearm.R"]
IK_TIPS = (("shin.L", 2, 'LIMB'), ("shin.R", 2, 'LIMB'), ("tail.09", 10, 'DLS'))


def _armature(prefix, collection):
    arm = bpy.data.objects.new(prefix + " rig", bpy.data.armatures.new(prefix + " rig"))
    collection.objects.link(arm)
    bpy.context.view_layer.objects.active = arm
    bpy.ops.object.mode_set(mode='EDIT')
    for name, head, tail, parent in _bones():
        eb = arm.data.edit_bones.new(name)
        eb.head, eb.tail, eb.roll = head, tail, 0.0
        if parent is not None:
            eb.parent = arm.data.edit_bones[parent]
            eb.use_connect = (eb.parent.tail - eb.head).length < 1e-6
    bpy.ops.object.mode_set(mode='OBJECT')
    for pb in arm.pose.bones:
        pb.rotation_mode = 'QUATERNION' if pb.name.startswith(("shin", "thigh", "tail")) else 'XYZ'
    return arm


def _key_fk(arm):
    """Every FK bone keyed every 10 frames on all three Euler angles (smooth, Bezier)."""
    rng = np.random.default_rng(11)
    for name in FK_BONES:
        pb = arm.pose.bones[name]
        amp, phase = rng.uniform(0.05, 0.25, 3), rng.uniform(0, 2 * math.pi, 3)
        for f in range(1, FRAMES + 2, 10):
            pb.rotation_euler = tuple(amp * np.sin(2 * math.pi * f / FRAMES + phase))
            pb.keyframe_insert("rotation_euler", frame=f)


def _targets(prefix, collection, arm):
    """An animated empty at each IK tip's tail: the feet step, the tail sways."""
    out = {}
    for tip, _, _ in IK_TIPS:
        e = bpy.data.objects.new("%s target %s" % (prefix, tip), None)
        collection.objects.link(e)
        rest = arm.matrix_world @ arm.data.bones[tip].tail_local
        sway = 0.12 if tip.startswith("tail") else 0.08
        for f in range(1, FRAMES + 2, 5):
            t = 2 * math.pi * f / FRAMES + (math.pi if tip.endswith(".R") else 0.0)
            e.location = rest + type(rest)((sway * math.sin(t), 0.6 * sway * math.cos(t), 0.4 * sway * math.sin(2 * t)))
            e.keyframe_insert("location", frame=f)
        out[tip] = e
    return out


def _weight(obj, arm):
    """4 influences a vertex: its 4 nearest bones (distance to the bone segment), RANK_WEIGHTS."""
    co = np.empty(len(obj.data.vertices) * 3, np.float32)
    obj.data.vertices.foreach_get("co", co)
    p = co.reshape(-1, 3)[:, :2].astype(np.float64)
    bones = list(arm.data.bones)
    dist = np.empty((len(p), len(bones)))
    for j, b in enumerate(bones):
        a, c = np.array(b.head_local[:2]), np.array(b.tail_local[:2])
        t = np.clip((p - a) @ (c - a) / max((c - a) @ (c - a), 1e-12), 0, 1)
        dist[:, j] = np.linalg.norm(p - (a + t[:, None] * (c - a)), axis=1)
    nearest = np.argsort(dist, axis=1)[:, :4]
    groups = [obj.vertex_groups.new(name=b.name) for b in bones]
    for rank, w in enumerate(RANK_WEIGHTS):
        for j in range(len(bones)):
            idx = np.nonzero(nearest[:, rank] == j)[0]
            if len(idx):
                groups[j].add(idx.tolist(), w, 'REPLACE')


def _shape_keys(obj):
    """KEYS dense keys (every vertex moves), each value keyed every 10 frames."""
    rng = np.random.default_rng(7)
    obj.shape_key_add(name="Basis", from_mix=False)
    co = np.empty(len(obj.data.vertices) * 3, np.float32)
    obj.data.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    for i in range(KEYS):
        k = obj.shape_key_add(name="key%02d" % i, from_mix=False)
        moved = co.copy()
        moved[:, 2] += 0.05 * np.sin(co[:, 0] * (i + 1) + co[:, 1] * (KEYS - i))
        k.data.foreach_set("co", moved.ravel())
        for f in range(1, FRAMES + 2, 10):
            k.value = float(rng.uniform(0, 1))
            k.keyframe_insert("value", frame=f)


def _side(prefix):
    collection = bpy.data.collections.new(prefix)
    bpy.context.scene.collection.children.link(collection)
    obj = scenes.grid(SIDE * SIDE, prefix + " body")
    for c in obj.users_collection:
        c.objects.unlink(obj)
    collection.objects.link(obj)
    arm = _armature(prefix, collection)
    _key_fk(arm)
    targets = _targets(prefix, collection, arm)
    _weight(obj, arm)
    _shape_keys(obj)
    return collection, obj, arm, targets


def marionette_side():
    """(collection, mesh, armature): the rig on Marionette's deformers and IK, through its operators."""
    collection, obj, arm, targets = _side("marionette")
    bpy.context.view_layer.objects.active = obj
    assert bpy.ops.marionette.blendshape_add() == {'FINISHED'}
    assert bpy.ops.marionette.skin_add(armature=arm.name, method='LBS') == {'FINISHED'}
    bpy.context.view_layer.objects.active = arm
    for tip, length, solver in IK_TIPS:
        assert bpy.ops.marionette.ik_add(bone=tip, target=targets[tip].name, chain_length=length,
                                         solver=solver) == {'FINISHED'}
    return collection, obj, arm


def blender_side():
    """(collection, mesh, armature): the same rig on shape keys, an Armature modifier and IK constraints."""
    collection, obj, arm, targets = _side("blender")
    mod = obj.modifiers.new("Armature", 'ARMATURE')
    mod.object = arm
    for tip, length, _ in IK_TIPS:
        ik = arm.pose.bones[tip].constraints.new('IK')
        ik.target, ik.chain_count = targets[tip], length
    arm.pose.ik_solver = 'LEGACY'
    return collection, obj, arm


def build():
    """A fresh file with both sides: {'marionette': (collection, mesh, rig), 'blender': ...}."""
    scenes.fresh()
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 1, FRAMES
    scene.frame_set(1)
    sides = {"blender": blender_side(), "marionette": marionette_side()}
    return sides


def show_only(sides, name):
    """Exclude every side but `name` (None: none) from the view layer, so from the depsgraph."""
    layers = bpy.context.view_layer.layer_collection.children
    for other, (collection, _, _) in sides.items():
        want = name is not None and other != name
        if layers[collection.name].exclude != want:
            layers[collection.name].exclude = want
