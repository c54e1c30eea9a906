"""`blender -b -a` renders every frame's skinning: Marionette's skin (with the
add-on) against Blender's Armature modifier twin (without it)."""
import bpy
import numpy as np
from mathutils import Vector

from conftest import make_active, render_animation, save_render_scene


def _scene(open_fixture, tmp_path, shown):
    open_fixture("skin")
    obj, rig = bpy.data.objects["test_skin_arm"], bpy.data.objects["skin_rig"]
    make_active(obj)
    assert bpy.ops.marionette.skin_add(armature=rig.name) == {'FINISHED'}
    for o in bpy.data.objects:
        if o.type == 'MESH':
            o.hide_render = o.name != shown
    expected = bpy.data.objects["expected_skin_lbs"]
    expected.matrix_world = obj.matrix_world  # the same place, so the images compare
    return save_render_scene(str(tmp_path / (shown + ".blend")), Vector((4.5, -4.5, 2.5)),
                             Vector((0.4, -0.3, 1.2)), 24)


def test_rendered_frames_match_blenders_armature_modifier(open_fixture, tmp_path):
    ours = render_animation(_scene(open_fixture, tmp_path, "test_skin_arm"), tmp_path / "ours", addon=True)
    theirs = render_animation(_scene(open_fixture, tmp_path, "expected_skin_lbs"), tmp_path / "theirs", addon=False)
    assert np.abs(ours[1] - ours[10]).max() > 0.05, "frames 1 and 10 should differ"
    for f in (1, 10):
        assert np.abs(ours[f] - theirs[f]).max() < 1e-3, "frame %d" % f
