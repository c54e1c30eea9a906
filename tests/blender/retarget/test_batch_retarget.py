"""scripts/marionette-batch retarget: a folder of BVH takes onto a rig.blend, one .blend per
take, checked in the written files against Blender's evaluation of the imported take."""
import os
import subprocess
import sys

import bpy
import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))
import rigs  # noqa: E402
from conftest import SOURCE  # noqa: E402

BATCH = os.path.join(SOURCE, "scripts", "marionette-batch")
FRAMES = 30


def _bvh_take(seed):
    """The biped as a BVH take dict (Y up: Blender (x, y, z) is BVH (x, z, -y)), smooth random
    ZXY rotations in degrees and a moving root."""
    import marionette.native as mn
    rng = np.random.default_rng(seed)
    names = [r[0] for r in rigs.BIPED]
    rows = {r[0]: r for r in rigs.BIPED}
    to_bvh = lambda v: np.array([v[0], v[2], -v[1]], float)  # noqa: E731
    parents = np.array([names.index(rows[n][1]) if rows[n][1] else -1 for n in names], np.int32)
    offsets = np.array([to_bvh(rows[n][2]) - (to_bvh(rows[rows[n][1]][2]) if rows[n][1] else 0) for n in names])
    leaves = set(names) - {rows[n][1] for n in names}
    end_sites = np.array([to_bvh(rows[n][3]) - to_bvh(rows[n][2]) if n in leaves else [np.nan] * 3 for n in names])
    channels = [["Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation"] if p < 0
                else ["Zrotation", "Xrotation", "Yrotation"] for p in parents]
    start = np.cumsum([0] + [len(c) for c in channels[:-1]]).astype(np.int32)
    t = np.arange(FRAMES, dtype=float)[:, None]
    C = start[-1] + 3
    motion = 25.0 * np.sin(0.15 * t * rng.uniform(0.5, 1.5, C) + rng.uniform(0, 6.3, C))
    motion[:, :3] = offsets[0] + 0.2 * np.sin(0.1 * t + np.array([0.0, 1.0, 2.0]))
    take = {"names": names, "parents": parents, "offsets": offsets, "end_sites": end_sites, "channels": channels,
            "channel_start": start, "axes": np.tile([1.0, 0, 0, 0], (len(names), 1)), "frame_time": 1 / 24,
            "motion": motion}
    return take, mn


@pytest.fixture
def takes(tmp_path):
    """Two takes in takes/, and rig.blend: the imported take's skeleton 1.3x, A-pose,
    Rigify names and random rolls."""
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.context.scene.render.fps = 24
    folder = tmp_path / "takes"
    folder.mkdir()
    for seed, name in ((1, "walk_a"), (2, "walk_b")):
        take, mn = _bvh_take(seed)
        mn.bvh_write(str(folder / (name + ".bvh")), take)
    assert bpy.ops.marionette.bvh_import(filepath=str(folder / "walk_a.bvh")) == {'FINISHED'}
    imported = bpy.context.active_object
    rows = [(b.name, b.parent.name if b.parent else None, tuple(b.head_local), tuple(b.tail_local), b.use_connect)
            for b in imported.data.bones]
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.context.scene.render.fps = 24
    target_rows = rigs.target_bones(1.3, bones=rows)
    rigs.armature("rig", target_rows, rigs.random_rolls(np.random.default_rng(3), [r[0] for r in target_rows]))
    rig = str(tmp_path / "rig.blend")
    bpy.ops.wm.save_as_mainfile(filepath=rig)
    return folder, rig


def run(*args):
    env = dict(os.environ, BLENDER=bpy.app.binary_path)
    return subprocess.run([BATCH, "retarget", *args], capture_output=True, text=True, timeout=300, env=env)


def test_every_take_onto_the_rig(takes, tmp_path):
    folder, rig = takes
    out = tmp_path / "out"
    result = run("--source", str(folder), "--target", rig, "--output", str(out), "--keep-source")
    assert result.returncode == 0, result.stdout + result.stderr
    assert sorted(os.listdir(out)) == ["walk_a.blend", "walk_b.blend"]
    for name in ("walk_a", "walk_b"):
        bpy.ops.wm.open_mainfile(filepath=str(out / (name + ".blend")))
        target = bpy.data.objects["rig"]
        source = next(o for o in bpy.data.objects if o.type == 'ARMATURE' and o != target)
        action = target.animation_data.action
        assert action.name == name and tuple(action.frame_range) == tuple(source.animation_data.action.frame_range)
        frames = range(int(action.frame_range[0]), int(action.frame_range[1]) + 1)
        names = [b.name for b in source.data.bones]
        ps = rigs.joint_positions(source, frames, names)
        pt = rigs.joint_positions(target, frames, [rigs.RIGIFY[n] for n in names])
        assert np.abs(ps - ps[:1]).max() > 0.1
        err = np.abs(pt - 1.3 * ps).max()
        assert err <= 1e-4, "%s: target joints off 1.3 x the take's by %g" % (name, err)


def test_without_keep_source_only_the_rig_is_saved(takes, tmp_path):
    folder, rig = takes
    out = tmp_path / "out"
    result = run("--source", str(folder), "--target", rig, "--output", str(out), "--contacts")
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.count(" contacts -> ") == 2, result.stdout
    bpy.ops.wm.open_mainfile(filepath=str(out / "walk_b.blend"))
    assert [o.name for o in bpy.data.objects if o.type == 'ARMATURE'] == ["rig"]
    assert [a.name for a in bpy.data.actions] == ["walk_b"]


def test_failures_are_clear_and_exit_non_zero(takes, tmp_path):
    folder, rig = takes
    out = tmp_path / "out"
    r = run("--source", str(tmp_path / "missing"), "--target", rig, "--output", str(out))
    assert r.returncode != 0 and "no such folder" in r.stdout + r.stderr
    r = run("--source", str(folder), "--target", str(tmp_path / "nope.blend"), "--output", str(out))
    assert r.returncode != 0 and "no such file" in r.stdout + r.stderr
    r = run("--source", str(folder), "--target", rig, "--output", str(out), "--object", "zz")
    assert r.returncode != 0 and "no armature object named 'zz'" in r.stdout + r.stderr
    r = run("--source", str(folder), "--target", rig)
    assert r.returncode != 0 and "--output" in r.stdout + r.stderr
    # A bad take fails alone: the good ones are still written, the exit status says so.
    (folder / "broken.bvh").write_text("HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n")
    r = run("--source", str(folder), "--target", rig, "--output", str(out))
    assert r.returncode != 0
    text = r.stdout + r.stderr
    assert "retarget broken.bvh failed" in text and "1 of 3 takes failed" in text, text
    assert sorted(os.listdir(out)) == ["walk_a.blend", "walk_b.blend"]
