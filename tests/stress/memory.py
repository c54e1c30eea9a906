"""10,000 evaluations of a stack with a deformer of every kind keep Blender's resident
memory within 5% of what it was after warm-up.

blender -b --factory-startup --python-exit-code 1 --python tests/stress/memory.py -- [--evaluations N]

The scene is the stress harness's (steps.build_scene: cage, FFD, skin on an animated rig
with an IK chain, blendshapes). Each evaluation is a frame change (the rig's action moves
the skin, IK solves) with a lattice point and a cage vertex moved too, so every kind's
input changes; evaluate.stats counts that the stack really evaluated each time.
Resident memory is /proc/self/statm's second field.
"""
import argparse
import os
import sys
import time

import addon_utils
import bpy

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import steps  # noqa: E402

SOURCE = os.environ.get("MARIONETTE_SOURCE", os.path.abspath(os.path.join(HERE, "..", "..")))
PAGE = os.sysconf("SC_PAGE_SIZE")


def resident():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * PAGE


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    ap = argparse.ArgumentParser()
    ap.add_argument("--evaluations", type=int, default=10000)
    ap.add_argument("--warmup", type=int, default=1000)
    ap.add_argument("--tolerance", type=float, default=0.05)
    args = ap.parse_args(argv)
    addon_utils.enable("marionette", default_set=True, handle_error=None)
    if not addon_utils.check("marionette")[1]:
        raise RuntimeError("the marionette add-on could not be enabled: is it built and staged?")
    from marionette.stack import evaluate
    bpy.ops.wm.open_mainfile(filepath=os.path.join(SOURCE, "blend_fixtures", "cage.blend"), load_ui=False)
    steps.build_scene()
    body = bpy.data.objects[steps.BODY]
    kinds = sorted({d.kind for d in body.marionette.deformers})
    lattice = next(d.control for d in body.marionette.deformers if d.kind == 'FFD')
    cage = next(d.control for d in body.marionette.deformers if d.kind == 'CAGE')
    point, vertex = lattice.data.points[0], cage.data.vertices[0]
    p0, v0 = tuple(point.co_deform), tuple(vertex.co)
    scene = bpy.context.scene

    def evaluate_once(i):
        wiggle = 0.01 * (i % 7)
        point.co_deform = (p0[0] + wiggle, p0[1], p0[2])
        lattice.data.update_tag()
        vertex.co = (v0[0], v0[1] + wiggle, v0[2])
        cage.data.update()
        scene.frame_set(1 + i % 40)

    for i in range(args.warmup):
        evaluate_once(i)
    before, count, start = resident(), evaluate.stats["evaluations"], time.time()
    peak = before
    for i in range(args.evaluations):
        evaluate_once(args.warmup + i)
        if i % 500 == 0:
            peak = max(peak, resident())
    after = resident()
    peak = max(peak, after)
    evaluated = evaluate.stats["evaluations"] - count
    errors = [d.error for d in body.marionette.deformers if d.error]
    print("memory: %d evaluations of a stack of %s in %.1f s; resident %.1f MB after %d warm-up, "
          "%.1f MB after (%+.2f%%), peak %.1f MB"
          % (evaluated, "/".join(kinds), time.time() - start, before / 2**20, args.warmup, after / 2**20,
             100.0 * (after - before) / before, peak / 2**20))
    assert kinds == ['BLENDSHAPE', 'CAGE', 'FFD', 'SKIN'], kinds
    assert not errors, errors
    assert evaluated >= args.evaluations, "only %d of %d frame changes evaluated the stack" % (
        evaluated, args.evaluations)
    assert after <= before * (1 + args.tolerance), "resident memory grew by %.2f%% (> %g%%)" % (
        100.0 * (after - before) / before, 100 * args.tolerance)


main()
