"""The channels layer: mn.fcurve_evaluate against Blender's fcurve.evaluate on F-curves with
mixed interpolation, free handles that overlap, both extrapolations; an action read in bulk
and written to a new action gives back the same keys bit for bit; sampled F-curves."""
import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import motion_testing as mt  # noqa: E402

from marionette.motion import channels as ch  # noqa: E402


def random_action(rng, curves=6, keys=12):
    a = bpy.data.actions.new("random")
    for c in range(curves):
        fc = a.fcurves.new("location", index=c % 3, action_group="g") if c < 3 else a.fcurves.new('["p%d"]' % c)
        t = np.cumsum(rng.uniform(0.5, 6.0, size=keys))
        for i, (x, y) in enumerate(zip(t, rng.normal(size=keys))):
            k = fc.keyframe_points.insert(float(x), float(y))
            k.interpolation = rng.choice(['BEZIER', 'BEZIER', 'LINEAR', 'CONSTANT'])
            if i % 4 == 3:  # key fields that only easing interpolations read, to round-trip as well
                k.easing, k.type, k.back, k.period = 'EASE_IN', 'BREAKDOWN', float(rng.uniform(1, 3)), 2.5
        fc.extrapolation = 'LINEAR' if c % 2 else 'CONSTANT'
        fc.update()
        for k in list(fc.keyframe_points)[1::3]:  # free handles, some reaching past the neighbours
            k.handle_left_type = k.handle_right_type = 'FREE'
            k.handle_left = (k.co[0] - rng.uniform(0.1, 8.0), k.co[1] + rng.normal())
            k.handle_right = (k.co[0] + rng.uniform(0.1, 8.0), k.co[1] + rng.normal())
        fc.update()
    return a


def test_native_evaluation_matches_fcurve_evaluate(rng):
    mt.fresh()
    a = random_action(rng)
    c = ch.read_action(a)
    lo, hi = c.frame_range()
    times = np.concatenate([np.linspace(lo - 10, hi + 10, 3001), c.co[:, 0], c.co[:, 0] + 5e-5])
    Y, D = c.evaluate(times)
    for j, fc in enumerate(a.fcurves):
        want = np.array([fc.evaluate(t) for t in times])
        assert np.abs(Y[:, j] - want).max() <= 2e-5 * (1 + np.abs(want).max()), fc.data_path
    # slopes against Blender's own values by central differences, away from the keys
    t = np.linspace(lo + 0.3, hi - 0.3, 400)
    t = t[np.min(np.abs(t[:, None] - c.co[None, :, 0]), axis=1) > 0.05]
    Y, D = c.evaluate(t)
    for j, fc in enumerate(a.fcurves):
        fd = np.array([(fc.evaluate(x + 1e-2) - fc.evaluate(x - 1e-2)) / 2e-2 for x in t])
        assert np.abs(D[:, j] - fd).max() <= 2e-2 * (1 + np.abs(fd).max())


def test_read_then_write_gives_the_same_keys(rng):
    mt.fresh()
    a = random_action(rng)
    new = ch.write_action("copy", ch.read_action(a), like=a)
    s_old, s_new = mt.snapshot(a), mt.snapshot(new)
    for old, got in zip(s_old, s_new):
        assert old[:4] == got[:4]  # path, index, extrapolation, every key field bit for bit
    assert [fc.group.name if fc.group else "" for fc in new.fcurves] == \
           [fc.group.name if fc.group else "" for fc in a.fcurves]


def test_sampled_curves_read_as_linear_keys(rng):
    mt.fresh()
    a = bpy.data.actions.new("sampled")
    fc = a.fcurves.new("location")
    for f in range(1, 30, 3):
        fc.keyframe_points.insert(f, float(rng.normal()))
    fc.update()
    fc.convert_to_samples(1, 29)
    assert len(fc.keyframe_points) == 0 and len(fc.sampled_points) >= 28
    c = ch.read_action(a)
    times = np.linspace(-3, 33, 500)
    Y, _ = c.evaluate(times)
    want = np.array([fc.evaluate(t) for t in times])
    assert np.abs(Y[:, 0] - want).max() <= 1e-5
