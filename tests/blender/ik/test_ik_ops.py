"""IK operators and persistence: errors raise from bpy.ops and leave the scene as it
was, ik_bake keys reproduce the live pose once the chain is gone, chains survive save
and reload, and a render (blender -b -a, its own depsgraph) solves for the animated
target of the frame it renders."""
import os
import subprocess
import types

import bpy
import numpy as np
import pytest

from conftest import make_active
from ik_common import add_chain, joints, reach, rotations, settle, tip_error


def _snapshot():
    return ({o.name: rotations(o) for o in bpy.data.objects if o.type == 'ARMATURE'},
            {o.name: len(o.marionette_ik.chains) for o in bpy.data.objects if o.type == 'ARMATURE'},
            sorted(o.name for o in bpy.data.objects))


ERRORS = {
    "target_in_chain": ("test_chain10", dict(target="test_chain10", target_bone="test_chain10_04"),
                        "chain itself"),
    "target_below_chain": ("test_chain10", dict(target="test_chain10", target_bone="test_chain10_09",
                                                chain_length=3), "chain itself"),
    "target_is_armature": ("test_chain10", dict(target="test_chain10"), "armature test_chain10 itself"),
    "zero_length_bone": ("test_tiny", dict(target="target_limb"), "zero length"),
    "chain_too_long": ("test_chain10", dict(target="target_chain10", chain_length=11),
                       "longer than the hierarchy"),
    "limb_needs_two_bones": ("test_chain10", dict(target="target_chain10", solver='LIMB', chain_length=3),
                             "exactly 2 bones"),
    "no_such_target": ("test_chain10", dict(target="nothing"), "no target object"),
}


@pytest.mark.parametrize("case", sorted(ERRORS))
def test_errors_raise_and_leave_scene_untouched(open_fixture, case):
    open_fixture("ik")
    name, kw, message = ERRORS[case]
    obj = bpy.data.objects[name]
    make_active(obj)
    obj.data.bones.active = obj.data.bones[-1]
    before = _snapshot()
    with pytest.raises(RuntimeError, match=message):
        bpy.ops.marionette.ik_add(**kw)
    settle()
    assert _snapshot() == before


def test_no_active_pose_bone(open_fixture):
    open_fixture("ik")
    obj = bpy.data.objects["test_chain10"]
    make_active(obj)
    obj.data.bones.active = None
    before = _snapshot()
    with pytest.raises(RuntimeError, match="No active pose bone"):
        bpy.ops.marionette.ik_add(target="target_chain10")
    assert _snapshot() == before


def test_target_parented_to_chain_is_refused(open_fixture):
    open_fixture("ik")
    obj = bpy.data.objects["test_chain10"]
    t = bpy.data.objects["target_chain10"]
    t.parent, t.parent_type, t.parent_bone = obj, 'BONE', "test_chain10_05"
    make_active(obj)
    obj.data.bones.active = obj.data.bones[-1]
    with pytest.raises(RuntimeError, match="parented to bone test_chain10_05"):
        bpy.ops.marionette.ik_add(target="target_chain10")


def test_target_bone_of_another_armature_works(open_fixture, rng):
    open_fixture("ik")
    obj, chain = add_chain("test_limb", "test_chain10", target_bone="test_chain10_02", solver='LIMB',
                           chain_length=2)
    settle()
    want = np.array(bpy.data.objects["test_chain10"].matrix_world
                    @ bpy.data.objects["test_chain10"].pose.bones["test_chain10_02"].head)
    assert np.linalg.norm(joints(obj)[-1] - want) == pytest.approx(chain.error, abs=1e-5)


def test_add_without_target_creates_one_at_the_tip(open_fixture):
    open_fixture("ik")
    before = set(o.name for o in bpy.data.objects)
    obj, chain = add_chain("test_chain10", "")
    new = set(o.name for o in bpy.data.objects) - before
    assert new == {chain.target.name}
    assert chain.error < 1e-6 * reach(obj)  # it sits on the tip: the rest pose reaches it (float32)


def test_bake_reproduces_live_pose(open_fixture):
    open_fixture("ik")
    obj, chain = add_chain("test_chain10", "target_chain10")
    scene = bpy.context.scene
    live = {}
    for frame in range(1, 21):
        scene.frame_set(frame)
        live[frame] = joints(obj)
    assert bpy.ops.marionette.ik_bake(frame_start=1, frame_end=20) == {'FINISHED'}
    # Keys are in each bone's own rotation_mode.
    paths = {fc.data_path for fc in obj.animation_data.action.fcurves}
    for pb in obj.pose.bones:
        prop = {'QUATERNION': "rotation_quaternion", 'AXIS_ANGLE': "rotation_axis_angle"}.get(
            pb.rotation_mode, "rotation_euler")
        assert 'pose.bones["%s"].%s' % (pb.name, prop) in paths
    assert bpy.ops.marionette.ik_remove() == {'FINISHED'}
    assert len(obj.marionette_ik.chains) == 0
    for frame in (20, 1, 7, 13, 2):
        scene.frame_set(frame)
        assert np.abs(joints(obj) - live[frame]).max() < 1e-5 * reach(obj), frame
        assert tip_error(obj, "target_chain10") < 2e-5 * reach(obj)


def test_bake_errors(open_fixture):
    open_fixture("ik")
    obj, chain = add_chain("test_chain10", "target_chain10")
    with pytest.raises(RuntimeError, match="before start frame"):
        bpy.ops.marionette.ik_bake(frame_start=10, frame_end=5)
    chain.chain_length = 12
    with pytest.raises(RuntimeError, match="longer than the hierarchy"):
        bpy.ops.marionette.ik_bake(frame_start=1, frame_end=5)
    assert obj.animation_data is None


def test_save_and_reload_keeps_chains(open_fixture, rng, tmp_path):
    open_fixture("ik")
    add_chain("test_limb", "target_limb", solver='LIMB', pole="pole_limb", chain_length=2, pole_angle=0.3)
    add_chain("test_chain10", "target_chain10", solver='CCD', iterations=300, tolerance=1e-4)
    path = str(tmp_path / "ik_saved.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path, load_ui=False)
    limb, chain10 = (bpy.data.objects[n].marionette_ik.chains for n in ("test_limb", "test_chain10"))
    assert len(limb) == 1 and len(chain10) == 1
    c = limb[0]
    assert (c.tip, c.solver, c.chain_length, c.target.name, c.pole.name) == (
        "test_limb_01", 'LIMB', 2, "target_limb", "pole_limb")
    assert c.pole_angle == pytest.approx(0.3)
    c = chain10[0]
    assert (c.solver, c.iterations, c.tolerance) == ('CCD', 300, pytest.approx(1e-4))
    # Still live after the reload.
    bpy.data.objects["target_limb"].location.x += 0.2
    settle()
    assert tip_error(bpy.data.objects["test_limb"], "target_limb") < 1e-6


def test_render_solves_for_the_rendered_frame(open_fixture, tmp_path):
    # The render's depsgraph animates the target; the originals stay on frame 1.
    open_fixture("ik")
    add_chain("test_chain10", "target_chain10")
    scene = bpy.context.scene
    scene.render.engine = 'BLENDER_WORKBENCH'
    scene.camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(scene.camera)
    scene.render.resolution_x = scene.render.resolution_y = 4
    scene.render.filepath = str(tmp_path / "frame_")
    path = str(tmp_path / "ik_render.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    scene.frame_set(11)
    want = [tuple(pb.matrix_basis.to_quaternion()) for pb in bpy.data.objects["test_chain10"].pose.bones]
    out = str(tmp_path / "rendered.npy")
    probe = ("import bpy, numpy as np\n"
             "o = bpy.data.objects['test_chain10']\n"
             "np.save(%r, np.array([tuple(pb.matrix_basis.to_quaternion()) for pb in o.pose.bones]))\n" % out)
    run = subprocess.run([bpy.app.binary_path, "-b", "--factory-startup", path, "--addons", "marionette",
                          "-s", "11", "-e", "11", "-a", "--python-exit-code", "1", "--python-expr", probe],
                         capture_output=True, text=True, timeout=120, env=dict(os.environ))
    assert run.returncode == 0 and os.path.exists(out), run.stdout + run.stderr
    got = np.load(out)
    assert np.abs(np.abs((got * np.array(want)).sum(axis=1)) - 1).max() < 1e-6
    # ... and frame 11's pose is not frame 1's.
    scene.frame_set(1)
    first = np.array([tuple(pb.matrix_basis.to_quaternion()) for pb in bpy.data.objects["test_chain10"].pose.bones])
    assert np.abs(np.abs((got * first).sum(axis=1)) - 1).max() > 1e-3


def test_panel_and_operators_are_registered():
    panel = bpy.types.MARIONETTE_PT_ik
    assert panel.bl_parent_id == "MARIONETTE_PT_main" and panel.bl_category == "Marionette"
    for op in ("ik_add", "ik_remove", "ik_bake"):
        assert getattr(bpy.ops.marionette, op).get_rna_type().bl_rna.identifier
    assert 'UNDO' in bpy.types.MARIONETTE_OT_ik_bake.bl_options


def test_bake_trajectory_reaches_targets_smoothly(open_fixture):
    # native.follow_trajectory frame to frame: every frame on target, no flips between frames.
    open_fixture("ik")
    obj, chain = add_chain("test_chain10", "target_chain10", solver='SDLS')
    assert bpy.ops.marionette.ik_bake(frame_start=1, frame_end=20, method='TRAJECTORY') == {'FINISHED'}
    assert not chain.enabled
    assert bpy.ops.marionette.ik_remove() == {'FINISHED'}
    scene = bpy.context.scene
    previous = None
    for frame in range(1, 21):
        scene.frame_set(frame)
        assert tip_error(obj, "target_chain10") < 2e-5 * reach(obj), frame
        q = [pb.matrix_basis.to_quaternion() for pb in obj.pose.bones]
        if previous is not None:  # the target moves 0.38 per frame on a 5-long chain; measured 0.064
            # (SDLS solved live, each frame from rest, turns joints by up to 0.6 between frames)
            assert max(a.rotation_difference(b).angle for a, b in zip(q, previous)) < 0.15, frame
        previous = q


class _Layout:
    """Stands in for a UILayout (there is none in background mode): every prop, prop_search
    and operator call must name something that exists."""

    def __init__(self, seen):
        self.seen = seen

    def __getattr__(self, name):  # row, column, box, label, separator, template_list...
        return lambda *args, **kw: self

    def prop(self, data, name, **kw):
        assert name in data.bl_rna.properties, name
        self.seen.append(name)

    def prop_search(self, data, name, search_data, search_name, **kw):
        assert name in data.bl_rna.properties and search_name in search_data.bl_rna.properties
        self.seen.append(name)

    def operator(self, idname, **kw):
        module, op = idname.split(".")
        assert hasattr(getattr(bpy.ops, module), op), idname
        self.seen.append(idname)
        return _Anything()  # the operator's properties, set by the panel


class _Anything:
    def __setattr__(self, name, value):
        pass


@pytest.mark.parametrize("solver", ['LIMB', 'DLS'])
def test_panel_draws_every_setting(open_fixture, solver):
    open_fixture("ik")
    kw = dict(solver='LIMB', pole="pole_limb", chain_length=2) if solver == 'LIMB' else {}
    obj, chain = add_chain("test_limb", "target_limb", **kw)
    seen = []
    panel = types.SimpleNamespace(layout=_Layout(seen))
    context = types.SimpleNamespace(active_object=obj)
    assert bpy.types.MARIONETTE_PT_ik.poll(context)
    bpy.types.MARIONETTE_PT_ik.draw(panel, context)
    bpy.types.MARIONETTE_UL_ik_chains.draw_item(None, context, _Layout(seen), obj.marionette_ik, chain, 0,
                                                 None, "active_index", 0)
    assert {"tip", "target", "solver", "marionette.ik_add", "marionette.ik_bake", "enabled"} <= set(seen)
    assert ("pole" in seen) == (solver == 'LIMB') and ("iterations" in seen) == (solver != 'LIMB')
