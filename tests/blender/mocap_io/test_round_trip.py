"""Import, export (bpy.ops.marionette.bvh_export), import again: the same world joint positions
on every frame, and with rotation_order='NATIVE' the file's own channel orders."""
import bpy
import pytest

import marionette.native as mn
from mocap_io_common import (assert_same_positions, clear_scene, marionette_import, mg,
                             oracle_positions, world_positions)


@pytest.fixture(autouse=True)
def scene():
    clear_scene()
    yield
    clear_scene()


@pytest.mark.parametrize("mode", ['QUATERNION', 'NATIVE', 'YZX'])
def test_import_export_import_keeps_the_motion(tmp_path, rng, mode):
    take = mg.random_take(rng, joints=10, frames=24, roots=2)  # positions on the roots only
    take['frame_time'] = 1 / 24
    first = str(tmp_path / "first.bvh")
    mg.write_bvh(first, take)
    ours = marionette_import(first, rotation_mode=mode, scale=0.01)
    frames = range(1, 25)
    assert_same_positions(world_positions(ours, take['names'], frames), 0.01 * oracle_positions(take))
    second = str(tmp_path / "second.bvh")
    assert bpy.ops.marionette.bvh_export(filepath=second, frame_start=1, frame_end=24,
                                         rotation_order='NATIVE', scale=100.0) == {'FINISHED'}
    written = mn.bvh_read(second)
    assert written['names'] == take['names']
    assert written['channels'] == take['channels']  # NATIVE: the orders the import recorded
    again = marionette_import(second)
    assert_same_positions(world_positions(again, take['names'], frames), oracle_positions(take))
