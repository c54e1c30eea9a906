"""Regenerates blend_fixtures/: `make fixtures`, or
blender -b --factory-startup --python-exit-code 1 --addons marionette --python scripts/make_fixtures.py -- blend_fixtures [NAME ...]

Each fixture NAME.blend is built by scripts/fixtures/NAME.py (its `build(path)`)
from scratch in a factory-empty scene, so the files are reproducible.
Following Blender's mesh_test.py, a fixture holds `test_*` objects and, where a
test compares meshes, `expected_*` objects computed by Blender's own
implementation (never by Marionette).
"""
import importlib
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)


def builders():
    folder = os.path.join(HERE, "fixtures")
    return sorted(f[:-3] for f in os.listdir(folder) if f.endswith(".py") and f not in ("__init__.py", "common.py"))


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    out = os.path.abspath(argv[0] if argv else "blend_fixtures")
    names = argv[1:] or builders()
    os.makedirs(out, exist_ok=True)
    for name in names:
        path = os.path.join(out, name + ".blend")
        importlib.import_module("fixtures." + name).build(path)
        print("marionette: wrote fixture %s" % path)


main()
