"""Every bad file reports the reader's error (naming the line) and leaves bpy.data as it was."""
import re

import bpy
import pytest

from mocap_io_common import clear_scene, counts

GOOD = """HIERARCHY
ROOT Hips
{
\tOFFSET 0 1 0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
\tJOINT Spine
\t{
\t\tOFFSET 0 1 0
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0 1 0
\t\t}
\t}
}
MOTION
Frames: 2
Frame Time: 0.0416667
0 1 0 0 0 0 10 20 30
0 1 0 5 0 0 10 20 30
"""

BAD = {
    'truncated': GOOD[:GOOD.index("0 1 0 5")] + "0 1 0 5 0\n",
    'truncated_hierarchy': GOOD[:GOOD.index("\tJOINT Spine")],
    'channel_count': GOOD.replace("CHANNELS 3 Zrotation", "CHANNELS 4 Zrotation"),
    'row_too_long': GOOD.replace("0 1 0 0 0 0 10 20 30", "0 1 0 0 0 0 10 20 30 40"),
    'not_a_number': GOOD.replace("10 20 30\n0 1 0 5", "10 twenty 30\n0 1 0 5"),
    'nan': GOOD.replace("0 1 0 5 0 0 10 20 30", "0 1 0 5 nan 0 10 20 30"),
    'infinite': GOOD.replace("0 1 0 5 0 0 10 20 30", "0 1 0 5 inf 0 10 20 30"),
    'unknown_keyword': GOOD.replace("\tJOINT Spine", "\tBONE Spine"),
    'unknown_channel': GOOD.replace("Zrotation Xrotation Yrotation\n\t\tEnd", "Zrotation Xscale Yrotation\n\t\tEnd"),
    'duplicate_names': GOOD.replace("JOINT Spine", "JOINT Hips"),
    'zero_frames': GOOD.replace("Frames: 2", "Frames: 0").split("0 1 0 0 0 0")[0],
    'frame_count': GOOD.replace("Frames: 2", "Frames: 3"),
}


@pytest.fixture(autouse=True)
def scene():
    clear_scene()
    # something already in the scene, which must stay as it is
    bpy.ops.object.empty_add()
    yield
    clear_scene()


def test_the_good_file_imports(tmp_path):
    path = tmp_path / "good.bvh"
    path.write_text(GOOD)
    assert bpy.ops.marionette.bvh_import(filepath=str(path)) == {'FINISHED'}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_bvh_reports_and_creates_nothing(tmp_path, case):
    path = tmp_path / (case + ".bvh")
    path.write_text(BAD[case])
    before, active = counts(), bpy.context.view_layer.objects.active
    with pytest.raises(RuntimeError) as error:
        bpy.ops.marionette.bvh_import(filepath=str(path))
    assert re.search(r"%s\.bvh:\d+" % case, str(error.value)), "the error names no line: %s" % error.value
    assert counts() == before
    assert bpy.context.view_layer.objects.active == active


def test_missing_file_reports(tmp_path):
    before = counts()
    with pytest.raises(RuntimeError):
        bpy.ops.marionette.bvh_import(filepath=str(tmp_path / "none.bvh"))
    assert counts() == before


def test_a_failure_while_building_leaves_nothing(tmp_path, monkeypatch):
    # past the reader: the builder removes its half-made object, armature and action
    from marionette.mocap import take_armature

    def broken(*args):
        raise RuntimeError("disk full")
    monkeypatch.setattr(take_armature._CurveWriter, "write", broken)
    path = tmp_path / "good.bvh"
    path.write_text(GOOD)
    before, active = counts(), bpy.context.view_layer.objects.active
    with pytest.raises(RuntimeError, match="disk full"):
        bpy.ops.marionette.bvh_import(filepath=str(path))
    assert counts() == before and bpy.context.mode == 'OBJECT'
    assert bpy.context.view_layer.objects.active == active and bpy.context.selected_objects == [active]


def test_imports_from_another_objects_edit_mode(tmp_path):
    bpy.ops.mesh.primitive_cube_add()
    bpy.ops.object.mode_set(mode='EDIT')
    path = tmp_path / "good.bvh"
    path.write_text(GOOD)
    assert bpy.ops.marionette.bvh_import(filepath=str(path)) == {'FINISHED'}
    assert bpy.context.mode == 'OBJECT' and bpy.context.active_object.type == 'ARMATURE'
