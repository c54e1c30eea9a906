"""ik_add at its DEFAULT settings reaches on a long chain: a straight 40-bone chain,
10 random reachable targets (mathutils FK of random poses), every iterative solver,
to 1e-4 of the chain's length. The error is measured on Blender's own evaluated
pose (the tip bone's tail from the depsgraph), not on our FK. Iterations default to
0, automatic: a cap from the solver and the chain's length (properties.iteration_cap),
never from the clock, so a render gives the same frames everywhere.
(LIMB, two bones only and exact, is tested in test_ik_limb.py.)"""
import bpy
import numpy as np
import pytest
from mathutils import Vector

from ik_common import joints, reach, reachable_target, settle
from fixtures.ik import armature, empty  # noqa: E402  (scripts/ is on sys.path via ik_common)

BONES, BONE_LENGTH = 40, 0.1


@pytest.fixture
def straight_chain():
    made = []

    def make(name):
        obj = armature(name, [Vector((0.0, 0.0, BONE_LENGTH * i)) for i in range(BONES + 1)])
        target = empty(name + "_target", (0.0, 0.0, BONE_LENGTH * BONES))
        made.extend([obj, target])
        return obj, target
    yield make
    for obj in made:
        data = obj.data
        bpy.data.objects.remove(obj)
        if data is not None:
            bpy.data.armatures.remove(data)


@pytest.mark.parametrize("solver", ['CCD', 'DLS', 'PINV', 'SDLS'])
def test_defaults_reach_random_targets_on_a_straight_40_bone_chain(straight_chain, solver):
    from marionette.ik.properties import iteration_cap
    obj, target = straight_chain("straight40_" + solver)
    bpy.context.view_layer.objects.active = obj
    obj.data.bones.active = obj.data.bones[-1]
    assert bpy.ops.marionette.ik_add(target=target.name, solver=solver) == {'FINISHED'}
    chain = obj.marionette_ik.chains[-1]
    defaults = bpy.ops.marionette.ik_add.get_rna_type().properties
    assert chain.iterations == defaults["iterations"].default == 0  # automatic
    assert chain.tolerance == pytest.approx(defaults["tolerance"].default)
    length = reach(obj)
    assert length == pytest.approx(BONES * BONE_LENGTH)
    rng = np.random.default_rng(40)  # the same 10 targets for every solver
    errors = []
    for _ in range(10):
        goal = reachable_target(rng, obj)
        target.location = goal
        settle()
        tip = joints(obj)[-1]  # Blender's evaluated pose
        errors.append(float(np.linalg.norm(tip - np.array(goal))))
        assert chain.problem == ""
        assert chain.iterations_used <= iteration_cap(chain, BONES)
    assert max(errors) < 1e-4 * length, (solver, errors)
