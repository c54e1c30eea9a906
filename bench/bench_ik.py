"""IK: Marionette's live chain against Blender's Standard IK constraint, end to end
(move the target, then the pose is evaluated), on identical chains of 2 (limb), 10,
30 and 100 bones, each in a fresh scene of its own; and the native solve alone.

End to end is one view_layer.update() on both sides: for Marionette it runs the
depsgraph_update_post handler (solve and pose write), and Blender evaluates again
within the same update because the handler tagged the armature. Both sides solve
from the rest pose every time; the targets are reachable (tips of random poses).
Final errors (tip to target, from Blender's evaluated pose bones) are the worst
over the timed moves. The native solve row (solve.solve_native, as the handler calls
it) is set against the solve's share of Blender's update (constraint on minus muted)
and records the solver's iterations (mean and most over the timed solves).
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


def _far_targets(count, distance, seed=9):
    """Points `distance` from the root (at the origin), beyond the chain's reach."""
    rng = np.random.default_rng(seed)
    return [Vector(rng.normal(size=3)).normalized() * distance for _ in range(count)]


def _tip(arm):
    e = arm.evaluated_get(bpy.context.evaluated_depsgraph_get())
    return e.matrix_world @ e.pose.bones[-1].tail


def _measure(arm, target, targets, repeat):
    """(ms, worst error) of moving the target then evaluating (drag), and of frame_set
    with the target keyed on those positions (playback)."""
    step, errors = [0], []

    def move():
        p = targets[step[0] % len(targets)]
        step[0] += 1
        target.location = p
        bpy.context.view_layer.update()
        errors.append((_tip(arm) - p).length)

    drag = median_ms(move, repeat=repeat, warmup=2), max(errors[2:])
    for frame, p in enumerate(targets, 1):
        target.location = p
        target.keyframe_insert("location", frame=frame)
    for fc in target.animation_data.action.fcurves:
        for k in fc.keyframe_points:
            k.interpolation = 'CONSTANT'
    step[0], errors[:] = 0, []

    def play():
        k = step[0] % len(targets)
        step[0] += 1
        bpy.context.scene.frame_set(k + 1)
        errors.append((_tip(arm) - targets[k]).length)

    return drag, (median_ms(play, repeat=repeat, warmup=2), max(errors[2:]))


def marionette(n, targets, repeat):
    scenes.fresh()
    arm = _chain(n)
    target = empty("bench_target", targets[0])
    bpy.context.view_layer.objects.active = arm
    arm.data.bones.active = arm.data.bones[-1]
    solver = 'LIMB' if n == 2 else 'DLS'
    assert bpy.ops.marionette.ik_add(target=target.name, chain_length=n, solver=solver) == {'FINISHED'}
    measured = _measure(arm, target, targets, repeat)
    from marionette.ik import solve
    state, chain = solve._states[(arm.name, 0)], arm.marionette_ik.chains[0]
    # Armature-space (x, y, z) tuples, as update_chain passes them (rig.goal_position).
    local = [(arm.matrix_world.inverted() @ p)[:] for p in targets]
    k, results = [0], []

    def native_solve():
        results.append(solve.solve_native(state, chain, local[k[0] % len(local)], None))
        k[0] += 1

    native_ms = median_ms(native_solve, repeat=max(repeat, 25), warmup=3)
    iterations = [r.iterations for r in results]
    return measured, native_ms, solver, (float(np.mean(iterations)), int(max(iterations)))


def blender_ik(n, targets, repeat):
    scenes.fresh()
    arm = _chain(n)
    target = empty("bench_target", targets[0])
    ik = arm.pose.bones[-1].constraints.new('IK')
    ik.target, ik.chain_count = target, n
    arm.pose.ik_solver = 'LEGACY'
    measured = _measure(arm, target, targets, repeat)
    # Blender's cost without the solve: the same evaluation with the constraint muted.
    target.animation_data_clear()
    ik.mute = True
    step = [0]

    def move():
        target.location = targets[step[0] % len(targets)]
        step[0] += 1
        bpy.context.view_layer.update()

    return measured, median_ms(move, repeat=repeat, warmup=2)


def _err(e):
    return float("%.3g" % e)


def run(ctx):
    sizes = (2, 10, 30) if ctx.quick else (2, 10, 30, 100)
    for n in sizes:
        repeat = 3 if ctx.quick else (7 if n >= 100 else 15)
        targets = _targets(n, repeat + 2)
        ours, native_ms, solver, (mean_its, max_its) = marionette(n, targets, repeat)
        theirs, muted_ms = blender_ik(n, targets, repeat)
        name = solver.lower()
        for (case, (o_ms, o_err), (b_ms, b_err)) in zip(("move target -> pose evaluated", "frame_set, keyed target"),
                                                        ours, theirs):
            ctx.record("ik %s %s" % (name, case), n, o_ms, "blender standard ik constraint", b_ms,
                       ours_error=_err(o_err), blender_error=_err(b_err), native_solve_ms=round(native_ms, 4),
                       blender_muted_ms=round(muted_ms, 4))
        # The native solve against the solve's share of Blender's update (constraint on minus muted).
        ctx.record("ik %s native solve" % name, n, native_ms, "blender ik share (update minus muted update)",
                   max(theirs[0][0] - muted_ms, 1e-4), ours_error=_err(ours[0][1]), blender_error=_err(theirs[0][1]),
                   iterations_mean=round(mean_its, 2), iterations_max=max_its)
        if n > 2:
            # Out of reach (1.6 times the chain's length away): the best error is that distance
            # minus the reach; the *_excess fields are what each side ends beyond it.
            far = _far_targets(repeat + 2, 1.6 * LENGTH)
            (o_ms, o_err), _ = marionette(n, far, repeat)[0]
            ((b_ms, b_err), _), _ = blender_ik(n, far, repeat)
            ctx.record("ik %s target out of reach" % name, n, o_ms, "blender standard ik constraint", b_ms,
                       ours_excess=_err(o_err - 0.6 * LENGTH), blender_excess=_err(b_err - 0.6 * LENGTH))
