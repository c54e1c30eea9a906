"""Shared fixtures for the Blender suites (pytest running inside `blender -b`).

The fixture files follow Blender's own mesh_test.py: a .blend in blend_fixtures/
holds `test*` objects and, where a test compares meshes, `expected*` objects.
Set MARIONETTE_REGENERATE=1 to rewrite expected objects from the current result.
"""
import os

import bpy
import numpy as np
import pytest

SOURCE = os.environ.get("MARIONETTE_SOURCE",
                        os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
FIXTURES = os.path.join(SOURCE, "blend_fixtures")
REGENERATE = os.environ.get("MARIONETTE_REGENERATE") == "1"


@pytest.fixture
def native():
    import marionette.native
    return marionette.native


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)


@pytest.fixture
def open_fixture():
    """Open blend_fixtures/NAME.blend, keeping the add-on enabled."""
    def _open(name):
        path = os.path.join(FIXTURES, name if name.endswith(".blend") else name + ".blend")
        assert os.path.exists(path), "missing fixture %s: run `make fixtures`" % path
        bpy.ops.wm.open_mainfile(filepath=path, load_ui=False)
        return path
    return _open


def evaluated_positions(obj):
    """World-independent (object space) evaluated vertex positions, #V by 3 float64."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    mesh = obj.evaluated_get(depsgraph).to_mesh()
    co = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    obj.evaluated_get(depsgraph).to_mesh_clear()
    return co.reshape(-1, 3).astype(np.float64)


def assert_mesh_matches(test_obj, expected_name, atol):
    """Compare an evaluated mesh with the fixture's expected object (or rewrite it)."""
    got = evaluated_positions(test_obj)
    expected = bpy.data.objects[expected_name]
    if REGENERATE:
        expected.data.vertices.foreach_set("co", got.astype(np.float32).ravel())
        expected.data.update()
        bpy.ops.wm.save_mainfile()
        return
    want = evaluated_positions(expected)
    assert got.shape == want.shape, "vertex count %d != expected %d" % (len(got), len(want))
    err = np.abs(got - want).max() if len(got) else 0.0
    assert err <= atol, "mesh differs from %s by %g (> %g)" % (expected_name, err, atol)
