"""FFD: Marionette's deformer against Blender's Lattice modifier, end to end,
and the native kernel alone against the lattice deformation's own share."""
import bpy
import numpy as np

import scenes
from timing import alternating_ms, median_ms


def _poke(lat_obj, step):
    """Move one lattice point (a new position every call) and tag the lattice."""
    p = lat_obj.data.points[len(lat_obj.data.points) // 2]
    p.co_deform.z = p.co.z + 0.01 * (step[0] % 7 + 1)
    step[0] += 1
    lat_obj.data.update_tag()


def blender_lattice(n, points, stacked=1, deforming=True):
    scenes.fresh()
    obj = scenes.grid(n)
    lat = scenes.lattice_around(obj, points)
    for _ in range(stacked):
        mod = obj.modifiers.new("Lattice", 'LATTICE')
        mod.object = lat
    if not deforming:  # the lattice sits far away: Blender's fixed re-evaluation cost
        lat.location = (100, 100, 100)
    step = [0]
    return median_ms(lambda: (_poke(lat, step), scenes.evaluated_count(obj)), repeat=9, warmup=2)


def side_by_side(n, points, repeat=None):
    """(ours, Blender's) median ms, measured alternately in one scene: two copies
    of the mesh, one with Marionette's FFD and one with Blender's Lattice
    modifier, each on its own lattice; each poke re-evaluates only its own object."""
    scenes.fresh()
    ours_obj, theirs_obj = scenes.grid(n, "ours"), scenes.grid(n, "theirs")
    ours_lat, theirs_lat = scenes.lattice_around(ours_obj, points), scenes.lattice_around(theirs_obj, points)
    from marionette.stack import stack_ops
    stack_ops.add_deformer(ours_obj, 'FFD', "FFD", ours_lat)
    theirs_obj.modifiers.new("Lattice", 'LATTICE').object = theirs_lat
    steps = ([0], [0])
    # A millisecond apiece below 100k: many rounds, and a long warm-up (the first
    # evaluations build Blender's node-tree and Python caches).
    small = n <= 100_000
    return alternating_ms(lambda: (_poke(ours_lat, steps[0]), scenes.evaluated_count(ours_obj)),
                          lambda: (_poke(theirs_lat, steps[1]), scenes.evaluated_count(theirs_obj)),
                          repeat or (41 if small else 15), warmup=10 if small else 2)


def kernel(native, n, points):
    rng = np.random.default_rng(1)
    rest = rng.uniform(-0.5, 0.5, size=(n, 3)).astype(np.float32)
    grid = np.stack(np.meshgrid(*[np.linspace(-0.5, 0.5, k) for k in points], indexing="ij"), -1)
    control = grid.transpose(2, 1, 0, 3).reshape(-1, 3) + rng.normal(scale=0.02, size=(np.prod(points), 3))
    out = np.empty_like(rest)
    m = np.eye(4)
    return median_ms(lambda: native.ffd(rest, m, points, control, (-0.5,) * 3, (0.5,) * 3, out=out), repeat=9)


def run(ctx):
    import marionette.native as native
    sizes = (10_000, 100_000) if ctx.quick else (10_000, 100_000, 1_000_000)
    for n in sizes:
        ours, theirs = side_by_side(n, (4, 4, 4))
        null = blender_lattice(n, (4, 4, 4), deforming=False)
        ctx.record("ffd 4x4x4 end to end", n, ours, "blender lattice modifier 4x4x4 bspline", theirs,
                   blender_null_ms=round(null, 4))
        twice = blender_lattice(n, (4, 4, 4), stacked=2)
        share = max(twice - theirs, 1e-3)
        for degree in (1, 3, 7):
            points = (degree + 1,) * 3
            k = kernel(native, n, points)
            ctx.record("ffd kernel degree %d" % degree, n, k, "blender lattice deformation share (2x minus 1x)",
                       share, mverts_per_s=round(n / k / 1e3, 1))
