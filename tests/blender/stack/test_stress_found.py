"""Regressions for what the stress harness (tests/stress/) found, one test each, with the
shrunk sequence that found it."""
import bpy
import numpy as np
import pytest

from conftest import evaluated_positions, make_active, rest_positions
from stack_testing import bent_ffd


@pytest.mark.parametrize("baked", [False, True])
def test_file_append_leaves_no_holder_in_the_scene(open_fixture, tmp_path, baked):
    """stress: append_to_new_file, then link_mesh found "Marionette output Body" in the
    scene: File > Append puts the loose objects it brings into the scene, the holder too
    (and --seed 48 --steps 7,17,18: the same for a baked object, which never writes it)."""
    obj, lat = bent_ffd(open_fixture)
    if baked:
        frame = bpy.context.scene.frame_current
        assert bpy.ops.marionette.deformer_bake(frame_start=frame, frame_end=frame,
                                                filepath=str(tmp_path / "bake.pc2")) == {'FINISHED'}
    shown, name = evaluated_positions(obj), obj.name
    path = str(tmp_path / "library.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path, copy=True)
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.ops.wm.append(directory=path + "/Object/", filename=name)
    appended = bpy.data.objects[name]
    got = evaluated_positions(appended)
    from marionette.stack import output
    assert [o.name for o in bpy.context.scene.objects if o.name.startswith(output.HOLDER_PREFIX)] == []
    assert np.array_equal(got, shown)
    assert appended.modifiers[output.MODIFIER].show_viewport != baked  # the appended stack still shows


def _rig_with_chain():
    arm = bpy.data.objects.new("rig", bpy.data.armatures.new("rig"))
    bpy.context.scene.collection.objects.link(arm)
    make_active(arm)
    bpy.ops.object.mode_set(mode='EDIT')
    root = arm.data.edit_bones.new("root")
    root.head, root.tail = (0, 0, -1), (0, 0, 0)
    tip = arm.data.edit_bones.new("tip")
    tip.head, tip.tail, tip.parent, tip.use_connect = (0, 0, 0), (0, 0, 1), root, True
    bpy.ops.object.mode_set(mode='OBJECT')
    assert bpy.ops.marionette.ik_add(bone="tip", chain_length=1) == {'FINISHED'}
    chain = arm.marionette_ik.chains[0]
    chain.target.location = (0.6, 0.0, 0.8)  # (within reach of the tip, from its head)
    bpy.context.view_layer.update()
    assert chain.problem == "" and chain.error < 1e-3
    return arm, chain


@pytest.mark.parametrize("where", ["armature", "bone"])
def test_a_nan_rig_transform_is_reported_on_the_chain(open_fixture, where):
    """stress (--seed 3 --steps 21,28): bad_control, a NaN pose location on the bone above a
    chain, made the IK handler raise numpy's LinAlgError from its SVD (printed by Blender,
    the chain's problem left empty): now the chain says why it is not solved."""
    value = float("nan")
    open_fixture("ffd")
    arm, chain = _rig_with_chain()
    if where == "armature":
        arm.location.y = value
    else:
        arm.pose.bones["root"].location.x = value
    bpy.context.view_layer.update()
    assert "NaN" in chain.problem or "infinite" in chain.problem, (chain.problem, chain.error)
    if where == "armature":
        arm.location.y = 0.0
    else:
        arm.pose.bones["root"].location.x = 0.0
    bpy.context.view_layer.update()
    assert chain.problem == "" and chain.error < 1e-3  # and it solves again


def test_a_huge_armature_transform_gives_an_error_not_nans(open_fixture):
    """stress (--seed 68 --steps 1,): bad_control moved the skin's armature to y = inf
    (Blender keeps the largest float): the skinned mesh was NaN and inf, no deformer said
    why. Now the deformer reports it and gives no result; back in place, it skins again."""
    open_fixture("ffd")
    obj = bpy.data.objects["test_ffd_linear"]
    arm, chain = _rig_with_chain()
    obj.vertex_groups.new(name="tip").add(range(len(obj.data.vertices)), 1.0, 'REPLACE')  # (posed by IK)
    make_active(obj)
    assert bpy.ops.marionette.skin_add(armature=arm.name, ignore_unmatched_groups=True) == {'FINISHED'}
    rest, before = rest_positions(obj), evaluated_positions(obj)
    assert np.abs(before - rest).max() > 1e-2
    arm.location.y = float("inf")
    got = evaluated_positions(obj)
    d = obj.marionette.deformers[0]
    assert "not finite" in d.error and np.array_equal(got, rest)
    arm.location.y = 0.0
    got = evaluated_positions(obj)
    assert d.error == "" and np.abs(got - before).max() < 1e-6


def test_a_first_deformer_that_fails_shows_the_rest_not_the_origin(open_fixture):
    """stress (--seed 79 --steps 13,17,19,22): an FFD added to a mesh with a vertex at 1e30
    fails (its lattice's matrix is not finite); its output modifier, made on, but with no
    result written, set every vertex to the origin until some other change."""
    open_fixture("ffd")
    obj = bpy.data.objects["test_ffd_linear"]
    obj.data.vertices[0].co.y = 1e30
    rest = rest_positions(obj)
    make_active(obj)
    assert bpy.ops.marionette.ffd_add(resolution=(3, 3, 3)) == {'FINISHED'}
    got = evaluated_positions(obj)
    assert obj.marionette.deformers[0].error != ""
    assert np.array_equal(got, rest)


def test_applying_on_a_linked_duplicate_updates_the_other(open_fixture):
    """stress (--seed 1019 --steps 3,9,10,22): a linked duplicate (one mesh, two objects) of
    the stress scene's Body, its Skin applied: Body's stack kept what it had made from the
    old rest (turned off and on again, it gave another result). Apply now forgets the
    stacks of every object of the mesh."""
    import os
    import sys
    sys.path.insert(0, os.path.join(os.environ.get("MARIONETTE_SOURCE", "."), "tests", "stress"))
    import steps
    open_fixture("cage")
    steps.build_scene()
    body = bpy.data.objects[steps.BODY]
    evaluated_positions(body)
    make_active(body)
    assert bpy.ops.object.duplicate(linked=True) == {'FINISHED'}
    twin = bpy.context.active_object
    assert twin != body and twin.data == body.data
    index = [d.kind for d in twin.marionette.deformers].index('SKIN')
    evaluated_positions(twin)
    assert bpy.ops.marionette.deformer_apply(index=index) == {'FINISHED'}
    shown = evaluated_positions(body)
    flags = [d.show_viewport for d in body.marionette.deformers]
    for d in body.marionette.deformers:
        d.show_viewport = False
    evaluated_positions(body)
    for d, f in zip(body.marionette.deformers, flags):
        d.show_viewport = f
    assert np.array_equal(evaluated_positions(body), shown)
