"""IK: Marionette's live chain against Blender's Standard IK constraint, end to end
(move the target, then the pose is evaluated), on identical chains of 2 (limb), 10,
30 and 100 bones, each in a fresh scene of its own; and the native solve alone.

End to end is one view_layer.update() on both sides: for Marionette it runs the
depsgraph_update_post handler (solve and pose write), and Blender evaluates again
within the same update because the handler tagged the armature. Both sides solve
from the rest pose every time; the targets are reachable (tips of random poses).
Final errors (tip to target, from Blender's evaluated pose bones) are the worst
over the timed moves.
"""
import os
import sys

import bpy
import numpy as np
from mathutils import Vector

import scenes
from timing import median_ms

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
from fixtures.ik import armature, curved, empty, random_tip  # noqa: E402  (the fixture's rig builders)

LENGTH = 5.0


def _chain(n):
    # The limb bends at the knee about its X axis (the limb solver's hinge); longer chains curve gently.
    joints = ([Vector((0, 0, 0)), Vector((0, 0.15, LENGTH / 2)), Vector((0, 0, LENGTH))] if n == 2
              else curved(n, LENGTH, bend=0.15 if n <= 30 else 0.05))
    arm = armature("bench_ik", joints)
    for pb in arm.pose.bones:
        pb.rotation_mode = 'QUATERNION'
    return arm


def _targets(n, count, seed=5):
    """Tips of random poses of the bench chain (FK by mathutils), world space; for the
    limb, random points at distances its hinged knee reaches."""
    rng = np.random.default_rng(seed)
    scenes.fresh()
    arm = _chain(n)
    bones = list(arm.data.bones)
    if n == 2:
        root, (l1, l2) = arm.pose.bones[0].head, (b.length for b in bones)
        return [root + Vector(rng.normal(size=3)).normalized() * rng.uniform(abs(l1 - l2) + 0.05, l1 + l2 - 0.05)
                for _ in range(count)]
    return [random_tip(rng, arm, min(0.6, 3.0 / n)) for _ in range(count)]


def _tip(arm):
    e = arm.evaluated_get(bpy.context.evaluated_depsgraph_get())
    return e.matrix_world @ e.pose.bones[-1].tail


def _measure(arm, target, targets, repeat):
    step, errors = [0], []

    def move():
        p = targets[step[0] % len(targets)]
        step[0] += 1
        target.location = p
        bpy.context.view_layer.update()
        errors.append((_tip(arm) - p).length)

    ms = median_ms(move, repeat=repeat, warmup=2)
    return ms, max(errors[2:])


def marionette(n, targets, repeat):
    scenes.fresh()
    arm = _chain(n)
    target = empty("bench_target", targets[0])
    bpy.context.view_layer.objects.active = arm
    arm.data.bones.active = arm.data.bones[-1]
    solver = 'LIMB' if n == 2 else 'DLS'
    assert bpy.ops.marionette.ik_add(target=target.name, chain_length=n, solver=solver) == {'FINISHED'}
    ms, error = _measure(arm, target, targets, repeat)
    from marionette.ik import solve
    state, chain = solve._states[(arm.name, 0)], arm.marionette_ik.chains[0]
    local = [np.array(arm.matrix_world.inverted() @ p) for p in targets]
    k = [0]

    def native_solve():
        solve.solve_native(state.model, chain, local[k[0] % len(local)], None)
        k[0] += 1

    native_ms = median_ms(native_solve, repeat=max(repeat, 25), warmup=3)
    return ms, error, native_ms, solver


def blender_ik(n, targets, repeat):
    scenes.fresh()
    arm = _chain(n)
    target = empty("bench_target", targets[0])
    ik = arm.pose.bones[-1].constraints.new('IK')
    ik.target, ik.chain_count = target, n
    arm.pose.ik_solver = 'LEGACY'
    return _measure(arm, target, targets, repeat)


def run(ctx):
    sizes = (2, 10, 30) if ctx.quick else (2, 10, 30, 100)
    for n in sizes:
        repeat = 3 if ctx.quick else (5 if n >= 100 else 9)
        targets = _targets(n, repeat + 2)
        ours, ours_err, native_ms, solver = marionette(n, targets, repeat)
        theirs, theirs_err = blender_ik(n, targets, repeat)
        ctx.record("ik %s move target -> pose evaluated" % solver.lower(), n, ours,
                   "blender standard ik constraint", theirs,
                   ours_error=float("%.3g" % ours_err), blender_error=float("%.3g" % theirs_err),
                   native_solve_ms=round(native_ms, 4))
        ctx.record("ik %s native solve" % solver.lower(), n, native_ms, "blender standard ik constraint", theirs,
                   ours_error=float("%.3g" % ours_err))
