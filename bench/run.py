"""Runs every bench/bench_*.py inside Blender and writes results.json.

blender -b --factory-startup --python-exit-code 1 --addons marionette \
        --python bench/run.py -- --output build/bench/results.json [--only NAME ...] [--quick]

Each module defines run(ctx) and calls ctx.record(case, n, ours_ms, baseline,
baseline_ms) for every row, timing Marionette beside Blender's built-in
equivalent in this same process. ratio = ours_ms / baseline_ms (< 1 is faster).
"""
import argparse
import importlib.util
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)


class Context:
    def __init__(self, quick):
        self.quick = quick  # smaller sizes, for a smoke run
        self.rows = []

    def record(self, case, n, ours_ms, baseline, baseline_ms, **extra):
        row = {"case": case, "n": int(n), "ours_ms": round(float(ours_ms), 4),
               "baseline": baseline, "baseline_ms": round(float(baseline_ms), 4),
               "ratio": round(float(ours_ms) / float(baseline_ms), 4) if baseline_ms else None}
        row.update(extra)
        self.rows.append(row)
        print("%-44s %9d  ours %10.3f ms  %-34s %10.3f ms  ratio %7.3f"
              % (case, n, ours_ms, baseline, baseline_ms, row["ratio"] or float("nan")), flush=True)


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    ap = argparse.ArgumentParser()
    ap.add_argument("--output", required=True)
    ap.add_argument("--only", nargs="*", default=None, help="benchmark module names, e.g. math")
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    ctx = Context(args.quick)
    names = sorted(f[len("bench_"):-3] for f in os.listdir(HERE)
                   if f.startswith("bench_") and f.endswith(".py"))
    for name in names:
        if args.only and name not in args.only:
            continue
        spec = importlib.util.spec_from_file_location("bench_" + name, os.path.join(HERE, "bench_%s.py" % name))
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        print("== %s" % name, flush=True)
        module.run(ctx)
    os.makedirs(os.path.dirname(os.path.abspath(args.output)), exist_ok=True)
    with open(args.output, "w") as f:
        json.dump(ctx.rows, f, indent=1)
    print("marionette: %d benchmark rows written to %s" % (len(ctx.rows), args.output))


main()
