"""Shared fixtures for the Blender suites (pytest running inside `blender -b`).

The fixture files follow Blender's own mesh_test.py: a .blend in blend_fixtures/
holds `test*` objects and, where a test compares meshes, `expected*` objects
computed by Blender's own implementation. `make fixtures` rebuilds them from
scripts/fixtures/; nothing here ever writes Marionette's output into them.
"""
import os

import bpy
import numpy as np
import pytest

SOURCE = os.environ.get("MARIONETTE_SOURCE",
                        os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
FIXTURES = os.path.join(SOURCE, "blend_fixtures")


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
    """Compare an evaluated mesh with the fixture's expected object, Blender's result."""
    got = evaluated_positions(test_obj)
    want = evaluated_positions(bpy.data.objects[expected_name])
    assert got.shape == want.shape, "vertex count %d != expected %d" % (len(got), len(want))
    err = np.abs(got - want).max() if len(got) else 0.0
    assert err <= atol, "mesh differs from %s by %g (> %g)" % (expected_name, err, atol)


def rest_positions(obj):
    """The mesh's own (rest) vertex positions, #V by 3 float64."""
    co = np.empty(len(obj.data.vertices) * 3, dtype=np.float32)
    obj.data.vertices.foreach_get("co", co)
    return co.reshape(-1, 3).astype(np.float64)


def make_active(obj):
    """Make obj the only selected, active object."""
    for o in bpy.context.selected_objects:
        o.select_set(False)
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)


def evaluated_in_subprocess(blend, object_name, frame=None, addon=False):
    """obj's evaluated positions as another Blender sees them: one without the
    add-on unless asked, like a render node. Returns #V by 3 float32."""
    import subprocess
    import tempfile
    out = tempfile.mktemp(suffix=".npy")
    probe = ("import bpy, numpy as np\n"
             + ("bpy.context.scene.frame_set(%d)\n" % frame if frame is not None else "")
             + "o = bpy.data.objects[%r]\n" % object_name
             + "dg = bpy.context.evaluated_depsgraph_get(); m = o.evaluated_get(dg).data\n"
             "c = np.empty(len(m.vertices) * 3, np.float32); m.vertices.foreach_get('co', c)\n"
             "np.save(%r, c.reshape(-1, 3))\n" % out)
    env = dict(os.environ)
    args = [bpy.app.binary_path, "-b", "--factory-startup", blend]
    if addon:
        args += ["--addons", "marionette"]
    else:
        env["BLENDER_USER_SCRIPTS"] = "/nonexistent"
    run = subprocess.run(args + ["--python-exit-code", "1", "--python-expr", probe],
                         capture_output=True, text=True, timeout=120, env=env)
    assert run.returncode == 0 and os.path.exists(out), run.stdout + run.stderr
    try:
        return np.load(out)
    finally:
        os.remove(out)


def save_render_scene(path, eye, target, resolution):
    """Save the current file at `path` set up for a quick render: a camera at `eye`
    looking at `target` (Vectors), a sun, Cycles at 1 sample without denoising
    (Debian's build has none), `resolution` pixels square. Returns path."""
    from mathutils import Matrix
    scene = bpy.context.scene
    cam = bpy.data.objects.new("cam", bpy.data.cameras.new("cam"))
    scene.collection.objects.link(cam)
    cam.matrix_world = Matrix.Translation(eye) @ (target - eye).to_track_quat('-Z', 'Y').to_matrix().to_4x4()
    scene.camera = cam
    sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", 'SUN'))
    scene.collection.objects.link(sun)
    sun.rotation_euler = (0.6, 0.2, 0.4)
    scene.render.engine = 'CYCLES'
    scene.cycles.samples = 1
    scene.cycles.use_denoising = False
    scene.render.resolution_x = scene.render.resolution_y = resolution
    bpy.ops.wm.save_as_mainfile(filepath=path)
    return path


def render_animation(blend, out_dir, addon, frames=(1, 10)):
    """`blender -b FILE -a` as a render farm runs it, with or without Marionette;
    returns {frame: RGBA pixels} for the first and last of `frames`."""
    import subprocess
    first, last = frames[0], frames[-1]
    args = [bpy.app.binary_path, "-b", "--factory-startup", blend]
    env = dict(os.environ)
    if addon:
        args += ["--addons", "marionette"]
    else:
        env["BLENDER_USER_SCRIPTS"] = "/nonexistent"
    args += ["-o", str(out_dir / "f_####"), "-F", "PNG", "-s", str(first), "-e", str(last),
             "-j", str(max(last - first, 1)), "-a"]
    out = subprocess.run(args, capture_output=True, text=True, timeout=300, env=env)
    assert out.returncode == 0, out.stdout + out.stderr
    pixels = {}
    for f in (first, last):
        img = bpy.data.images.load(str(out_dir / ("f_%04d.png" % f)))
        pixels[f] = np.array(img.pixels[:])
        bpy.data.images.remove(img)
    return pixels
