"""The native BVH reader/writer and the take's forward kinematics (mn.bvh_read, mn.bvh_write,
mn.take_local_rotations, mn.take_world_positions) against independent oracles.

- The reader against scripts/mocap_generate.py's own Python writer: the dict it wrote comes
  back exactly (repr floats), for random takes with every rotation order, several roots, mixed
  3- and 6-channel joints, CRLF and other indents.
- Forward kinematics against the generator's numpy FK (1e-9 relative), against a mathutils
  Euler/Matrix FK (mathutils is float32 inside: 2e-5 of the skeleton's size), and against
  Blender's own BVH importer (its pose bones' heads, BVH (x, y, z) -> Blender (x, -z, y)).
- Writer round trips, exact when the orders are kept, world motion kept (1e-7 of the
  skeleton's size) when they change.
- Bad files raise ValueError naming file:line.
"""
import math
import os
import sys

import numpy as np
import pytest

SOURCE = os.environ.get("MARIONETTE_SOURCE",
                        os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", "..")))
sys.path.insert(0, os.path.join(SOURCE, "scripts"))
import mocap_generate as gen  # noqa: E402

ARRAYS = ("parents", "offsets", "end_sites", "channel_start", "axes", "motion")


def assert_same_take(got, want):
    assert got["names"] == want["names"]
    assert got["channels"] == want["channels"]
    assert got["frame_time"] == want["frame_time"]
    for key in ARRAYS:
        assert got[key].shape == np.shape(want[key]), key
        assert np.array_equal(got[key], want[key], equal_nan=True), key
    assert got["parents"].dtype == np.int32 and got["channel_start"].dtype == np.int32
    assert got["motion"].dtype == np.float64 and got["motion"].flags["C_CONTIGUOUS"]


def size_of(take, positions):
    return max(np.ptp(positions.reshape(-1, 3), axis=0).max(), 1.0)


CASES = [dict(joints=1, roots=1), dict(joints=6, roots=1, positions="ALL"),
         dict(joints=20, roots=3, positions="MIXED"), dict(joints=31, roots=1),
         dict(joints=12, roots=12), dict(joints=15, roots=2, end_sites=False, scale=30.0),
         dict(joints=9, roots=1, rotation_orders="ZXY")]


@pytest.mark.parametrize("case", range(len(CASES)))
@pytest.mark.parametrize("crlf,indent", [(False, "\t"), (True, "  ")])
def test_read_gives_back_the_generated_take(native, rng, tmp_path, case, crlf, indent):
    for n in range(4):
        take = gen.random_take(rng, frames=int(rng.integers(1, 120)), **CASES[case])
        path = str(tmp_path / ("walk%d.bvh" % n))
        gen.write_bvh(path, take, crlf=crlf, indent=indent)
        assert_same_take(native.bvh_read(path), take)


def test_every_rotation_order_is_covered(rng):
    take = gen.random_take(rng, joints=12)
    orders = {"".join(c[0] for c in ch if c.endswith("rotation")) for ch in take["channels"]}
    assert orders == set(gen.ROTATION_ORDERS)


def test_world_positions_match_numpy_fk(native, rng):
    for case in CASES:
        take = gen.random_take(rng, frames=80, **case)
        want = gen.world_positions(take)
        got = native.take_world_positions(take)
        assert got.shape == (80, len(take["names"]), 3)
        assert np.abs(got - want).max() <= 1e-9 * size_of(take, want)


def mathutils_world(take):
    """(F, J, 3) world positions with mathutils: Euler in the reversed channel order is
    BVH's product of rotation channels (CHANNELS Z X Y: R = Rz Rx Ry = Euler order 'YXZ')."""
    from mathutils import Euler, Matrix, Vector
    F = take["motion"].shape[0]
    out = np.zeros((F, len(take["names"]), 3))
    for f in range(F):
        world = []
        for j, ch in enumerate(take["channels"]):
            vals = take["motion"][f, take["channel_start"][j]:take["channel_start"][j] + len(ch)]
            rot = [(c[0], v) for c, v in zip(ch, vals) if c.endswith("rotation")]
            pos = [(c[0], v) for c, v in zip(ch, vals) if c.endswith("position")]
            angles = {"X": 0.0, "Y": 0.0, "Z": 0.0}
            angles.update({a: math.radians(v) for a, v in rot})
            order = "".join(a for a, _ in rot)[::-1]
            R = Euler((angles["X"], angles["Y"], angles["Z"]), order).to_matrix().to_4x4() if len(rot) == 3 \
                else Matrix.Identity(4)
            if len(rot) != 3:
                for a, v in rot:
                    R = R @ Matrix.Rotation(math.radians(v), 4, a)
            t = Vector(take["offsets"][j])
            if pos:
                t = Vector((0, 0, 0))
                for a, v in pos:
                    t["XYZ".index(a)] = v
            local = Matrix.Translation(t) @ R
            p = take["parents"][j]
            world.append(local if p < 0 else world[p] @ local)
            out[f, j] = world[j].translation
    return out


def test_world_positions_match_mathutils_fk(native, rng):
    for case in CASES[:5]:
        take = gen.random_take(rng, frames=12, **case)
        want = mathutils_world(take)
        got = native.take_world_positions(take)
        assert np.abs(got - want).max() <= 2e-5 * size_of(take, want)


def test_local_rotations_match_mathutils(native, rng):
    from mathutils import Euler
    take = gen.random_take(rng, joints=12, frames=20, positions="MIXED")
    q = native.take_local_rotations(take)
    assert q.shape == (20, 12, 4)
    assert np.abs(np.linalg.norm(q, axis=2) - 1).max() < 1e-14
    for f in range(0, 20, 3):
        for j, ch in enumerate(take["channels"]):
            rot = [(c[0], take["motion"][f, take["channel_start"][j] + k])
                   for k, c in enumerate(ch) if c.endswith("rotation")]
            angles = {a: math.radians(v) for a, v in rot}
            order = "".join(a for a, _ in rot)[::-1]
            want = np.array(Euler((angles["X"], angles["Y"], angles["Z"]), order).to_quaternion())
            assert min(np.abs(q[f, j] - want).max(), np.abs(q[f, j] + want).max()) < 2e-6


def test_world_positions_match_blenders_importer(native, rng, tmp_path):
    """Blender's bundled importer (one root: it assumes one) reads the same file to the same
    world joint positions, with its default axes BVH (x, y, z) -> Blender (x, -z, y)."""
    import bpy
    from mocap_testing import blender_import
    take = gen.random_take(rng, joints=15, frames=25, positions="MIXED")
    path = str(tmp_path / "oracle.bvh")
    gen.write_bvh(path, take)
    arm = blender_import(path, frame_start=1, use_fps_scale=False, rotate_mode="NATIVE")
    want = native.take_world_positions(native.bvh_read(path))
    scale = size_of(take, want)
    for f in range(25):
        bpy.context.scene.frame_set(f + 1)
        for j, name in enumerate(take["names"]):
            head = np.array(arm.matrix_world @ arm.pose.bones[name].head)
            x, y, z = want[f, j]
            assert np.abs(head - (x, -z, y)).max() <= 1e-5 * scale, (f, name)


@pytest.mark.parametrize("positions", ["ROOT", "MIXED", "ALL"])
def test_write_keeping_the_orders_round_trips_exactly(native, rng, tmp_path, positions):
    take = gen.random_take(rng, joints=14, frames=60, roots=2, positions=positions)
    path = str(tmp_path / "kept.bvh")
    native.bvh_write(path, take)
    assert_same_take(native.bvh_read(path), take)


def test_write_with_other_orders_keeps_the_world_motion(native, rng, tmp_path):
    take = gen.random_take(rng, joints=18, frames=90, roots=2, positions="MIXED")
    want = gen.world_positions(take)
    scale = size_of(take, want)
    per_joint = [gen.ROTATION_ORDERS[int(i)] for i in rng.integers(0, 6, 18)]
    per_joint[3] = None  # keeps its own
    for order, positions in [("XYZ", "ROOT"), ("ZYX", "ALL"), (per_joint, "ROOT")]:
        path = str(tmp_path / "changed.bvh")
        native.bvh_write(path, take, rotation_order=order, positions=positions)
        back = native.bvh_read(path)
        assert back["names"] == take["names"]
        for j, ch in enumerate(back["channels"]):
            o = order if isinstance(order, str) else (order[j] or
                                                      "".join(c[0] for c in take["channels"][j] if "rot" in c))
            assert "".join(c[0] for c in ch if c.endswith("rotation")) == o
            assert len(ch) == (6 if positions == "ALL" or any("pos" in c for c in take["channels"][j]) else 3)
        assert back["frame_time"] == take["frame_time"]
        assert np.abs(native.take_world_positions(back) - want).max() <= 1e-7 * scale
        # Continuous tracks: the smooth generated motion has no frame-to-frame jump near 360.
        assert np.abs(np.diff(back["motion"], axis=0)).max() < 90


GOOD = ("HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition "
        "Zrotation Xrotation Yrotation\n  JOINT Leg\n  {\n    OFFSET 0 -1 0\n    CHANNELS 3 Zrotation "
        "Xrotation Yrotation\n    End Site\n    {\n      OFFSET 0 -1 0\n    }\n  }\n}\nMOTION\n"
        "Frames: 2\nFrame Time: 0.0333333\n0 1 0 10 20 30 1 2 3\n0 1 0 10 20 30 1 2 3\n")

BAD = [
    (GOOD[:GOOD.rindex("0 1 0")], ":19: the file ends after 1 of the 2 frames"),
    (GOOD.replace("1 2 3\n0", "1 2\n0", 1), ":19: expected 9 numbers (one per channel) in frame 1, got 8"),
    (GOOD.replace("1 2 3\n0", "1 2 3 4\n0", 1), ":19: more than 9 numbers"),
    (GOOD.replace("10 20", "10 abc", 1), ":19: expected a number, got 'abc'"),
    (GOOD.replace("10 20", "10 nan", 1), ":19: value 5 of frame 1 is not finite"),
    (GOOD.replace("10 20", "10 inf", 1), ":19: value 5 of frame 1 is not finite"),
    (GOOD.replace("JOINT Leg", "JOYNT Leg"), ":6: unknown keyword 'JOYNT'"),
    (GOOD.replace("JOINT Leg", "JOINT Hips"), ":6: duplicate joint name 'Hips'"),
    (GOOD.replace("Frames: 2", "Frames: 0"), ":17: the take has zero frames"),
    (GOOD.replace("CHANNELS 3 Zrotation", "CHANNELS 3 Zrot"), ":9: expected 3 channel names"),
    (GOOD.replace("  }\n}\nMOTION", "  }\nMOTION"), ":15: expected '}' closing joint 'Hips' before MOTION"),
    (GOOD.replace("  JOINT Leg\n  {", "  JOINT Leg\n"), ":8: expected '{' after JOINT Leg"),
]


@pytest.mark.parametrize("case", range(len(BAD)))
def test_bad_files_raise_naming_the_line(native, tmp_path, case):
    text, message = BAD[case]
    path = str(tmp_path / "bad.bvh")
    with open(path, "w") as f:
        f.write(text)
    with pytest.raises(ValueError) as e:
        native.bvh_read(path)
    assert str(e.value).startswith(path + message), str(e.value)
    assert isinstance(e.value, native.InvalidInput)


def test_the_good_file_reads(native, tmp_path):
    # The bad files above are this one with one thing broken.
    path = str(tmp_path / "good.bvh")
    with open(path, "w") as f:
        f.write(GOOD)
    take = native.bvh_read(path)
    assert take["motion"].shape == (2, 9) and take["names"] == ["Hips", "Leg"]


def test_bad_take_dicts_raise_value_error(native, rng, tmp_path):
    take = gen.random_take(rng, joints=4, frames=5)
    path = str(tmp_path / "x.bvh")
    bad = [
        dict(take, motion=take["motion"][:, :-1]),
        dict(take, offsets=take["offsets"][:3]),
        dict(take, channel_start=take["channel_start"] + 1),
        dict(take, channels=take["channels"][:1] + [["Xrot", "Yrotation", "Zrotation"]] + take["channels"][2:]),
        dict(take, parents=np.array([-1, 2, 0, 1], np.int32)),
        dict(take, names=["a", "a", "b", "c"]),
        dict(take, motion=np.where(np.arange(take["motion"].size).reshape(take["motion"].shape) == 7, np.nan,
                                   take["motion"])),
        {k: v for k, v in take.items() if k != "motion"},
        "not a dict",
    ]
    for b in bad:
        for call in (native.take_world_positions, native.take_local_rotations,
                     lambda t: native.bvh_write(path, t)):
            with pytest.raises(ValueError):
                call(b)
    assert not os.path.exists(path)
    for kwargs in (dict(rotation_order="XXZ"), dict(rotation_order=["XYZ"]), dict(positions="SOME")):
        with pytest.raises(ValueError):
            native.bvh_write(path, take, **kwargs)
    assert not os.path.exists(path)
