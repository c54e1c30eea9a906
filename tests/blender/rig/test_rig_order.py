"""Rigs before meshes (addon/dispatch.py): a mesh skinned by Marionette on a limb
posed by Marionette IK shows the pose of the frame it is on, evaluated once.

The oracle is Blender's: its Armature modifier on a twin of the mesh, and an
LBS computed here in numpy from the armature's evaluated pose matrices and the
vertex groups (v' = sum_i w_i Mo^-1 Ao P_i L_i^-1 Ao^-1 Mo v)."""
import bpy
import numpy as np
import pytest
from mathutils import Vector

from conftest import evaluated_positions, make_active, render_animation, rest_positions, save_render_scene

from marionette.stack import evaluate

FRAMES = (7, 2, 15, 2, 11, 1, 20, 9)  # out of order, one twice
BONES = 3


def _armature(name):
    arm = bpy.data.objects.new(name, bpy.data.armatures.new(name))
    bpy.context.scene.collection.objects.link(arm)
    make_active(arm)
    bpy.ops.object.mode_set(mode='EDIT')
    parent = None
    for i in range(BONES):
        b = arm.data.edit_bones.new("bone%d" % i)
        b.head, b.tail = (0, 0, 2.0 * i / BONES), (0, 0, 2.0 * (i + 1) / BONES)
        if parent is not None:
            b.parent, b.use_connect = parent, True
        parent = b
    bpy.ops.object.mode_set(mode='OBJECT')
    return arm


def _weight(mesh_obj):
    """Two influences per vertex, blended linearly across each joint."""
    groups = [mesh_obj.vertex_groups.new(name="bone%d" % i) for i in range(BONES)]
    seg = 2.0 / BONES
    for v in mesh_obj.data.vertices:
        t = min(max(v.co.z / seg - 0.5, 0.0), BONES - 1.0)
        i = min(int(t), BONES - 2)
        f = t - i
        groups[i].add([v.index], 1.0 - f, 'REPLACE')
        groups[i + 1].add([v.index], f, 'REPLACE')


def _twin(obj, name, arm):
    """A copy of obj's rest mesh (its vertex groups are the mesh's) with Blender's Armature modifier on arm."""
    twin = bpy.data.objects.new(name, obj.data.copy())
    bpy.context.scene.collection.objects.link(twin)
    assert [g.name for g in twin.vertex_groups] == [g.name for g in obj.vertex_groups]
    twin.modifiers.new("Armature", 'ARMATURE').object = arm
    return twin


def _skinned(name, arm):
    mesh = bpy.data.objects["test_limb"].data.copy()
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    _weight(obj)
    make_active(obj)
    assert bpy.ops.marionette.skin_add(armature=arm.name) == {'FINISHED'}
    return obj


def _target(name):
    """An empty keyed along a loop the chain can reach (frames 1-20)."""
    target = bpy.data.objects.new(name, None)
    bpy.context.scene.collection.objects.link(target)
    for f in range(1, 21, 4):
        a = 0.6 * f
        target.location = (0.9 * np.sin(a), 0.4 * np.cos(a), 1.3 + 0.3 * np.cos(0.5 * a))
        target.keyframe_insert("location", frame=f)
    return target


def _ik_scene(open_fixture):
    """Marionette Skin (and Blender's Armature modifier twin) on an armature posed by Marionette IK."""
    open_fixture("limb")
    bpy.context.scene.frame_set(1)
    arm = _armature("ik_rig")
    target = _target("ik_target")
    make_active(arm)
    arm.data.bones.active = arm.data.bones[-1]
    assert bpy.ops.marionette.ik_add(target=target.name) == {'FINISHED'}
    obj = _skinned("skinned", arm)
    twin = _twin(obj, "twin", arm)
    return obj, twin, arm, target


def _constraint_scene(open_fixture):
    """Marionette Skin on an armature posed by Blender's own IK constraint."""
    open_fixture("limb")
    bpy.context.scene.frame_set(1)
    arm = _armature("blender_rig")
    target = _target("blender_target")
    ik = arm.pose.bones[-1].constraints.new('IK')
    ik.target, ik.chain_count = target, BONES
    obj = _skinned("skinned", arm)
    twin = _twin(obj, "twin", arm)
    return obj, twin, arm, target


def _lbs(obj, arm):
    """Blender's LBS of obj's rest mesh on arm's evaluated pose, in numpy."""
    graph = bpy.context.evaluated_depsgraph_get()
    arm_e, obj_e = arm.evaluated_get(graph), obj.evaluated_get(graph)
    to_mesh = np.array(obj_e.matrix_world.inverted() @ arm_e.matrix_world)
    rest = rest_positions(obj)
    out = np.zeros_like(rest)
    total = np.zeros(len(rest))
    for g in obj.vertex_groups:
        pb = arm_e.pose.bones[g.name]
        M = to_mesh @ np.array(pb.matrix) @ np.linalg.inv(np.array(pb.bone.matrix_local)) @ np.linalg.inv(to_mesh)
        w = np.zeros(len(rest))
        for v in obj.data.vertices:
            for ge in v.groups:
                if ge.group == g.index:
                    w[v.index] = ge.weight
        out += w[:, None] * (rest @ M[:3, :3].T + M[:3, 3])
        total += w
    return out / total[:, None]


def _tip(arm):
    arm_e = arm.evaluated_get(bpy.context.evaluated_depsgraph_get())
    return np.array(arm_e.matrix_world @ arm_e.pose.bones[-1].tail)


def _location(obj):
    return np.array(obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).matrix_world.translation)


def _check_frames(obj, twin, arm):
    """frame_set to FRAMES in turn: each shows its own frame's pose, evaluated by the stack
    once (and not at all for a frame_set to the frame it is on)."""
    scene = bpy.context.scene
    for f in FRAMES:
        for again in (False, True):
            before = evaluate.stats["evaluations"]
            scene.frame_set(f)
            count = evaluate.stats["evaluations"] - before
            got = evaluated_positions(obj)
            assert evaluate.stats["evaluations"] - before == count, "reading it evaluated it again"
            assert count == (0 if again else 1), "frame %d: the stack evaluated %d times" % (f, count)
            assert np.abs(got - _lbs(obj, arm)).max() < 1e-5, "frame %d: not the LBS of frame %d's pose" % (f, f)
            assert np.abs(got - evaluated_positions(twin)).max() < 1e-5, "frame %d: not the Armature modifier's" % f


def test_skin_on_ik_rig_shows_the_frame_it_is_on(open_fixture):
    obj, twin, arm, target = _ik_scene(open_fixture)
    _check_frames(obj, twin, arm)
    # The pose is frame f's solve: the tip is on the target (reachable everywhere).
    for f in (4, 13):
        bpy.context.scene.frame_set(f)
        assert np.linalg.norm(_tip(arm) - _location(target)) < 1e-4


def test_armature_modifier_on_ik_rig_follows_every_frame(open_fixture):
    obj, twin, arm, target = _ik_scene(open_fixture)
    scene = bpy.context.scene
    for f in FRAMES:
        scene.frame_set(f)
        assert np.abs(evaluated_positions(twin) - _lbs(twin, arm)).max() < 1e-5, "frame %d" % f
        assert np.linalg.norm(_tip(arm) - _location(target)) < 1e-4


def test_skin_on_blender_constraint_rig_shows_the_frame_it_is_on(open_fixture):
    obj, twin, arm, target = _constraint_scene(open_fixture)
    _check_frames(obj, twin, arm)


def test_moving_the_target_moves_the_skin_in_the_same_update(open_fixture):
    obj, twin, arm, target = _ik_scene(open_fixture)
    target.animation_data_clear()
    for x in (0.5, -0.4, 0.2):
        before = evaluate.stats["evaluations"]
        target.location = (x, 0.3, 1.4)
        bpy.context.view_layer.update()
        assert evaluate.stats["evaluations"] - before == 1
        got = evaluated_positions(obj)
        assert np.abs(got - _lbs(obj, arm)).max() < 1e-5
        assert np.abs(got - evaluated_positions(twin)).max() < 1e-5


def test_a_rig_aiming_at_another_rig_solves_after_it(open_fixture):
    """A chain whose target hangs from a bone of another IK rig solves from that rig's
    pose of this frame: the dispatcher orders the rigs by their reads (and the reads' parents)."""
    obj, twin, arm, target = _ik_scene(open_fixture)
    goal = bpy.data.objects.new("on_lead", None)
    bpy.context.scene.collection.objects.link(goal)
    goal.parent, goal.parent_type, goal.parent_bone = arm, 'BONE', arm.data.bones[-1].name
    follower = _armature("follower")
    follower.location = (0.5, 0.0, 0.5)
    make_active(follower)
    follower.data.bones.active = follower.data.bones[-1]
    assert bpy.ops.marionette.ik_add(target=goal.name) == {'FINISHED'}
    scene, checked = bpy.context.scene, 0
    for f in FRAMES:
        scene.frame_set(f)
        want = _location(goal)
        assert np.linalg.norm(_tip(arm) - _location(target)) < 1e-4
        if np.linalg.norm(want - np.array(follower.location)) < 0.95 * 2.0:  # within reach
            assert np.linalg.norm(_tip(follower) - want) < 1e-4, "frame %d: solved toward a stale target" % f
            checked += 1
    assert checked >= 4


def test_a_cage_that_is_another_stacks_mesh_follows_it_in_the_same_update(open_fixture):
    """A cage deformer whose cage mesh has its own stack (an FFD) runs after that stack, in one
    update: its result equals a fresh evaluation once everything has settled."""
    from marionette.stack import evaluation_context
    open_fixture("cage")
    cage, sheet = bpy.data.objects["cage_cc"], bpy.data.objects["test_cage_sheet"]
    make_active(sheet)
    cage.select_set(True)
    assert bpy.ops.marionette.cage_add(cage=cage.name) == {'FINISHED'}
    make_active(cage)
    assert bpy.ops.marionette.ffd_add(resolution=(3, 3, 3)) == {'FINISHED'}
    lat = cage.marionette.deformers[0].control
    for amount in (0.3, -0.2, 0.45):
        for p in lat.data.points:
            p.co_deform = Vector(p.co) + Vector((amount * p.co.z, 0.5 * amount * p.co.x, 0))
        lat.data.update_tag()
        before = evaluate.stats["evaluations"]
        bpy.context.view_layer.update()
        assert evaluate.stats["evaluations"] - before == 2  # the cage's stack, then the sheet's
        got = evaluated_positions(sheet)
        with evaluation_context.using(None):
            assert evaluate.evaluate(sheet, force=True)
        bpy.context.view_layer.update()
        assert np.abs(got - evaluated_positions(sheet)).max() < 1e-6, "the sheet read the cage before its FFD"
        assert np.abs(got - rest_positions(sheet)).max() > 1e-2


def test_one_walk_of_the_updates_per_update(open_fixture, monkeypatch):
    """The rigs and the stacks share one pass: depsgraph.updates is walked once per update."""
    from marionette import registry
    obj, twin, arm, target = _ik_scene(open_fixture)
    target.animation_data_clear()
    walks = []
    real = registry.updated
    monkeypatch.setattr(registry, "updated", lambda graph: walks.append(1) or real(graph))
    target.location.x += 0.1
    bpy.context.view_layer.update()
    assert len(walks) == 1
    assert np.abs(evaluated_positions(obj) - _lbs(obj, arm)).max() < 1e-5


def test_blender_evaluates_each_object_once_per_frame(open_fixture, tmp_path):
    """What Blender evaluates per frame_set (--debug-depsgraph-eval, in a child Blender with the
    add-on): the rig's pose, the Armature-modifier twin, the holder and the skinned mesh, once each."""
    import os
    import subprocess
    _ik_scene(open_fixture)
    path = str(tmp_path / "rig.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    probe = ("import bpy\n"
             "for f in %r:\n"
             "    print('FRAME', f, flush=True)\n"
             "    bpy.context.scene.frame_set(f)\n"
             "print('FRAME end', flush=True)\n" % (FRAMES,))
    run = subprocess.run([bpy.app.binary_path, "-b", "--factory-startup", path, "--addons", "marionette",
                          "--debug-depsgraph-eval", "--python-exit-code", "1", "--python-expr", probe],
                         capture_output=True, text=True, timeout=120, env=dict(os.environ))
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    frames = run.stdout.split("FRAME ")[1:-1]
    assert len(frames) == len(FRAMES)
    for text in frames:
        f = text.split()[0]
        for what in ("BKE_pose_eval_init on OBik_rig", "BKE_object_eval_uber_data on OBtwin",
                     "BKE_object_eval_uber_data on OBMarionette output skinned",
                     "BKE_object_eval_uber_data on OBskinned "):
            assert text.count(what) == 1, "frame %s: %r %d times" % (f, what, text.count(what))


def test_dispatcher_handlers_are_persistent():
    from marionette import dispatch
    for handler_list, fn in dispatch._handlers:
        assert fn in handler_list and hasattr(fn, "_bpy_persistent")


@pytest.mark.parametrize("rig, shown, persistent", [
    ("ik", "skinned", False), ("ik", "skinned", True), ("ik", "twin", False), ("constraint", "skinned", False)])
def test_rendered_frames_equal_the_viewports(open_fixture, tmp_path, rig, shown, persistent):
    """`blender -b -a`: each frame as rendered equals that frame as the viewport shows it
    (rendered from a file saved on that frame, without the rig or the add-on: the shown
    mesh frozen), for Marionette Skin and the Armature modifier on a Marionette IK rig and
    for Marionette Skin on a rig with Blender's IK constraint. With Persistent Data Cycles
    keeps its scene between frames and syncs only what the frame's evaluation updated: a
    keyed ball shows whether it still sees everything."""
    obj, twin, arm, target = (_ik_scene if rig == "ik" else _constraint_scene)(open_fixture)
    (twin if shown == "skinned" else obj).hide_render = True
    ball = bpy.data.objects.new("ball", bpy.data.meshes.new("ball"))
    ball.data.from_pydata([(x, y, z) for x in (-.2, .2) for y in (-.2, .2) for z in (-.2, .2)], [],
                          [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)])
    bpy.context.scene.collection.objects.link(ball)
    for f, x in ((1, -1.5), (20, 1.5)):
        ball.location = (x, 0.8, 0.5)
        ball.keyframe_insert("location", frame=f)
    bpy.context.scene.render.use_persistent_data = persistent
    bpy.data.objects["test_limb"].hide_render = True
    path = save_render_scene(str(tmp_path / "rig.blend"), Vector((4.0, -4.0, 2.0)), Vector((0, 0, 1.0)), 24)
    rendered = render_animation(path, tmp_path / "anim", addon=True, frames=(3, 11))
    for f in (3, 11):
        bpy.ops.wm.open_mainfile(filepath=path, load_ui=False)
        bpy.context.scene.frame_set(f)
        _freeze(bpy.data.objects[shown])
        bpy.context.scene.frame_start = bpy.context.scene.frame_end = f
        still = str(tmp_path / ("still%d.blend" % f))
        bpy.ops.wm.save_as_mainfile(filepath=still)
        want = render_animation(still, tmp_path / ("still%d" % f), addon=False, frames=(f, f))
        assert np.array_equal(rendered[f], want[f]), \
            "frame %d differs from the viewport's by %g" % (f, np.abs(rendered[f] - want[f]).max())
    assert np.abs(rendered[3] - rendered[11]).max() > 0.05, "frames 3 and 11 should differ"


def _freeze(obj):
    """Give obj a plain mesh of its evaluated shape, without stack or modifiers, and take
    the rigs away: what the viewport shows, frozen."""
    mesh = bpy.data.meshes.new_from_object(obj.evaluated_get(bpy.context.evaluated_depsgraph_get()))
    obj.marionette.deformers.clear()
    obj.modifiers.clear()
    obj.data = mesh
    for o in list(bpy.data.objects):
        if o.type == 'ARMATURE':
            bpy.data.objects.remove(o)
