"""An armature's IK state is its own by name_full: a rig linked from a library
beside a local rig of the same name each solve for their own targets, live on
frame changes (the linked rig's target is animated in its library), and a
deleted rig's solves are dropped. Checked against Blender's own FK: the tip
bone's tail as Blender evaluated the written pose."""
import bpy
import numpy as np

from ik_common import add_chain, reach, reachable_target

RIG, TARGET = "test_chain10", "target_chain10"


def _tip(obj):
    """The tip bone's tail in world space, from Blender's evaluated pose."""
    e = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    return np.array(e.matrix_world @ e.pose.bones[-1].tail, dtype=np.float64)


def _position(obj):
    e = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    return np.array(e.matrix_world.translation, dtype=np.float64)


def _linked_rig_beside_a_local_one(open_fixture, tmp_path):
    """(local rig, its target, linked rig, its target): the linked rig, from a saved copy
    of the fixture with a chain, solves for the fixture's animated target; the local rig
    of the same name solves for a still target of its own, moved by the test."""
    open_fixture("ik")
    add_chain(RIG, TARGET)
    path = str(tmp_path / "rig_library.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    open_fixture("ik")
    local, chain = add_chain(RIG, TARGET)
    local_target = bpy.data.objects[TARGET]
    local_target.animation_data_clear()
    local.location.x += 1.5  # another place, so the two poses differ
    with bpy.data.libraries.load(path, link=True) as (_source, target):
        target.objects = [RIG]
    linked = target.objects[0]
    linked_target = linked.marionette_ik.chains[0].target
    for o in (linked, linked_target):
        bpy.context.scene.collection.objects.link(o)
    assert linked.name == local.name and linked.name_full != local.name_full
    assert linked_target.library is not None and linked_target.animation_data is not None
    return local, local_target, linked, linked_target


def test_a_linked_rig_and_a_local_rig_of_one_name_each_solve_their_own_targets(open_fixture, tmp_path, rng):
    local, local_target, linked, linked_target = _linked_rig_beside_a_local_one(open_fixture, tmp_path)
    scene = bpy.context.scene
    tol = 2e-5 * reach(local)
    seen = []
    for frame in (7, 1, 13, 4):
        local_target.location = reachable_target(rng, local)
        scene.frame_set(frame)
        for rig, target in ((local, local_target), (linked, linked_target)):
            assert np.linalg.norm(_tip(rig) - _position(target)) < tol, (rig.name_full, frame)
        seen.append(_position(linked_target))
        # (the two rigs aim at different points: one's solve would not do for the other)
        assert np.linalg.norm(_position(linked_target) - _position(local_target)) > 1e-2
    assert min(np.linalg.norm(a - b) for i, a in enumerate(seen) for b in seen[:i]) > 1e-2  # it moved
    from marionette.ik import solve
    assert {key[0] for key in solve._states} == {local.name_full, linked.name_full}


def test_a_deleted_rig_drops_its_solves(open_fixture, rng):
    open_fixture("ik")
    obj, _chain = add_chain(RIG, TARGET)
    bpy.data.objects[TARGET].location = reachable_target(rng, obj)
    bpy.context.view_layer.update()
    from marionette.ik import solve
    assert (RIG, 0) in solve._states
    bpy.data.objects.remove(obj)
    bpy.data.objects[TARGET].location.x += 0.1  # any update: the registry finds the rig gone
    bpy.context.view_layer.update()
    assert not any(key[0] == RIG for key in solve._states)
    assert not any(key[0] == RIG for key in solve._predicted)
