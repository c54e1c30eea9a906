"""Blendshapes: the BLENDSHAPE deformer against Blender's own shape-key
evaluation end to end (one value animated + a frame change; a value set from
Python; both sides timed in turn on one object), the native mix alone, and the bounded solve per frame against
scipy.optimize.lsq_linear on the same problem."""
import statistics
import time

import bpy
import numpy as np

import scenes
from timing import median_ms


def keyed_grid(n, keys, fraction, seed=3):
    """A grid with `keys` shape keys, each moving `fraction` of the vertices; one value animated."""
    scenes.fresh()
    obj = scenes.grid(n)
    rng = np.random.default_rng(seed)
    obj.shape_key_add(name="Basis", from_mix=False)
    co = np.empty(len(obj.data.vertices) * 3, np.float32)
    obj.data.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    count = len(co)
    for i in range(keys):
        k = obj.shape_key_add(name="key%02d" % i, from_mix=False)
        moved = co.copy()
        if fraction >= 1:
            moved[:, 2] += 0.05 * np.sin(co[:, 0] * (i + 1))
        else:
            start = int(rng.integers(0, count))
            rows = (start + np.arange(int(fraction * count))) % count  # a contiguous region
            moved[rows, 2] += 0.05
        k.data.foreach_set("co", moved.ravel())
        k.value = 0.5 / keys * (i + 1)
    animated = obj.data.shape_keys.key_blocks[1]
    for f, v in ((1, 0.0), (2, 1.0)):
        animated.value = v
        animated.keyframe_insert("value", frame=f)
    return obj


def ready(obj):
    # Twice: a stack write after a depsgraph update is evaluated by the next one.
    scenes.evaluated_count(obj)
    scenes.evaluated_count(obj)


def _ms(fn):
    t0 = time.perf_counter()
    fn()
    return (time.perf_counter() - t0) * 1e3


def _live_handlers():
    from marionette import dispatch
    from marionette.ik import handlers as ik_handlers
    from marionette.stack import handlers as stack_handlers
    return stack_handlers, ik_handlers, dispatch


def blender_side(obj):
    """Blender mixes: the deformer off, the pin off, Marionette's handlers off
    (Blender's side pays nothing for ours; they scan every update)."""
    obj.marionette.deformers[0].enabled = False
    obj.show_only_shape_key = False
    for h in _live_handlers():
        h.unregister()
    ready(obj)


def ours_side(obj):
    for h in _live_handlers():
        h.register()
    obj.show_only_shape_key = True
    obj.marionette.deformers[0].enabled = True
    ready(obj)


def side_by_side(obj, repeat, sides=(("blender", blender_side), ("ours", ours_side))):
    """{(side, case): median ms} of a frame change with one value animated
    ("frame") and a value set from Python ("python"), timed on one object
    with the sides taking turns round after round, so that the machine's
    drift (other jobs on 2 cores) falls on both alike."""
    scene = bpy.context.scene
    block = obj.data.shape_keys.key_blocks[2]
    step = [0]

    def frame():
        step[0] += 1
        scene.frame_set(1 + step[0] % 2)
        ready(obj)

    def python():
        step[0] += 1
        block.value = 0.25 + 0.5 * (step[0] % 2)
        ready(obj)

    times = {}
    for r in range(repeat + 1):  # round 0 warms up
        for side, enter in sides:
            enter(obj)
            for case, fn in (("frame", frame), ("python", python)):
                fn()  # the first step after switching sides re-reads or re-mixes everything
                t = _ms(fn)
                if r:
                    times.setdefault((side, case), []).append(t)
    ours_side(obj)
    return {k: statistics.median(v) for k, v in times.items()}


def marionette_on(obj):
    bpy.context.view_layer.objects.active = obj
    assert bpy.ops.marionette.blendshape_add() == {'FINISHED'}
    ready(obj)


def mixing(ctx, native, n, keys, fraction):
    repeat = 3 if n >= 1_000_000 else 7
    label = "%d keys %s" % (keys, "dense" if fraction >= 1 else "sparse 10%")
    obj = keyed_grid(n, keys, fraction)
    marionette_on(obj)
    t = side_by_side(obj, repeat)
    ctx.record("blendshape mix %s, animated + frame change" % label, n, t["ours", "frame"],
               "blender shape keys, frame change", t["blender", "frame"])
    ctx.record("blendshape mix %s, value set from python" % label, n, t["ours", "python"],
               "blender shape keys, value set from python", t["blender", "python"])
    from marionette.blendshape import kind
    deltas = kind.key_deltas(obj, 0.0)
    base = np.empty((len(obj.data.vertices), 3), np.float32)
    obj.data.shape_keys.reference_key.data.foreach_get("co", base.ravel())
    w = np.linspace(0.1, 0.9, keys).astype(np.float32)
    out = np.empty_like(base)
    k_ms = median_ms(lambda: native.blendshape_mix(base, deltas, w, out=out), repeat=7)
    ctx.record("blendshape native mix %s" % label, n, k_ms, "blender shape keys, frame change", t["blender", "frame"],
               density=round(deltas.density, 4))


def solving(ctx, native, verts, keys):
    from scipy.optimize import lsq_linear
    rng = np.random.default_rng(5)
    B = np.zeros((3 * verts, keys))
    for i in range(keys):  # each key moves a random 10% region
        rows = rng.choice(verts, verts // 10, replace=False)
        for c in range(3):
            B[3 * rows + c, i] = rng.normal(scale=0.05, size=len(rows))
    lo, hi = np.zeros(keys), np.ones(keys)
    truth = rng.uniform(-0.2, 1.2, keys)  # some out of range: the bounds bind
    d = B @ truth + rng.normal(scale=1e-3, size=3 * verts)
    t0 = time.perf_counter()
    solver = native.BlendshapeSolver(B, lo, hi, lambda_=1e-4, mu=1e-3)
    factor_ms = (time.perf_counter() - t0) * 1e3
    prev = np.full(keys, 0.5)
    ours = median_ms(lambda: solver.solve(d, prev), repeat=9)
    A = np.vstack([B, np.sqrt(1e-4) * np.eye(keys), np.sqrt(1e-3) * np.eye(keys)])
    b = np.concatenate([d, np.zeros(keys), np.sqrt(1e-3) * prev])
    theirs = median_ms(lambda: lsq_linear(A, b, bounds=(lo, hi), method="bvls"), repeat=3)
    fit = solver.solve(d, prev)
    ref = lsq_linear(A, b, bounds=(lo, hi), method="bvls").x
    obj_gap = solver.objective(fit["weights"], d, prev) - solver.objective(ref, d, prev)
    ctx.record("blendshape solve per frame %d keys" % keys, verts, ours, "scipy lsq_linear bvls (same problem)",
               theirs, factorisation_ms=round(factor_ms, 2), iterations=fit["iterations"],
               objective_minus_scipy=float(obj_gap))


def run(ctx):
    import marionette.native as native
    sizes = (100_000,) if ctx.quick else (100_000, 1_000_000)
    key_counts = (16,) if ctx.quick else (16, 64)
    for n in sizes:
        for keys in key_counts:
            for fraction in (1.0, 0.1):
                mixing(ctx, native, n, keys, fraction)
    solving(ctx, native, 10_000 if ctx.quick else 50_000, 100)
