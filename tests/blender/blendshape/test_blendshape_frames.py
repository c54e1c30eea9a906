"""Blendshapes evaluated before Blender's evaluation (stack/handlers.py,
blendshape/predict.py): frame changes with F-curve modifiers, subframes and
slider clamping, values set from Python, and the cases that fall back to
evaluating after Blender (drivers, NLA, other deformer kinds in the stack, a
handler changing a value after the guess), each against Blender's own shape-key mix; and `blender -b -a` renders
against a render of Blender's mix without the add-on."""
import bpy
import numpy as np
from mathutils import Vector

from conftest import evaluated_positions, render_animation, save_render_scene
from test_blendshape import add_blendshapes, blender_mix, face  # noqa: F401  (face is a fixture)


def counters():
    from marionette.blendshape import predict
    from marionette.stack import evaluate, handlers
    return evaluate.stats["evaluations"], handlers.stats["prepared"], predict.stats["declined"]


def step(action):
    """(our evaluations, stacks evaluated before Blender, guesses declined) during action()."""
    before = counters()
    action()
    return tuple(b - a for a, b in zip(before, counters()))


def curve(obj, name):
    path = 'key_blocks["%s"].value' % name
    return next(fc for fc in obj.data.shape_keys.animation_data.action.fcurves if fc.data_path == path)


def assert_matches_blender(obj):
    assert np.abs(evaluated_positions(obj) - blender_mix(obj)).max() < 1e-5


def test_frame_changes_with_fcurve_modifiers_evaluate_once_before_blender(face):
    add_blendshapes(face)
    noise = curve(face, "AI").modifiers.new('NOISE')
    noise.strength, noise.scale = 0.8, 2.0
    o = curve(face, "O")
    o.modifiers.new('CYCLES')  # frames past 10 repeat 1-10
    ramp = o.modifiers.new('GENERATOR')
    ramp.use_additive, ramp.coefficients = True, (0.0, 0.08)  # climbs past the slider's 1.0
    scene = bpy.context.scene
    clamped = False
    for frame, sub in ((2, 0.0), (3, 0.5), (7, 0.25), (14, 0.0), (19, 0.75), (6, 0.0)):
        assert step(lambda: scene.frame_set(frame, subframe=sub)) == (1, 1, 0), frame
        value = face.data.shape_keys.evaluated_get(bpy.context.evaluated_depsgraph_get()).key_blocks["O"].value
        clamped |= o.evaluate(frame + sub) > 1.0 and value == 1.0
        assert_matches_blender(face)
    assert clamped, "some frame should have the slider clamp O's curve"


def test_values_set_from_python_evaluate_once(face):
    add_blendshapes(face)
    blocks = face.data.shape_keys.key_blocks
    for name, value in (("etc", 0.9), ("FV", -0.8), ("muted", 0.2)):
        blocks[name].value = value
        assert step(bpy.context.view_layer.update) == (1, 1, 0), name
        assert_matches_blender(face)
    blocks["E"].mute = True
    assert step(bpy.context.view_layer.update)[0] == 1
    assert_matches_blender(face)
    blocks["AI"].value = 0.7  # animated: Blender decides what it evaluates, the stack follows
    bpy.context.view_layer.update()
    assert_matches_blender(face)


def assert_frames_evaluate_after_blender(obj, frames):
    """Each frame_set declines to predict, evaluates once (after Blender) and matches Blender's mix."""
    for frame in frames:
        evaluations, prepared, declined = step(lambda: bpy.context.scene.frame_set(frame))
        assert (evaluations, prepared) == (1, 0) and declined >= 1
        assert_matches_blender(obj)


def test_drivers_fall_back_to_evaluating_after_blender(face):
    add_blendshapes(face)
    driven = face.data.shape_keys.key_blocks["E"].driver_add("value")
    driven.driver.type = 'SCRIPTED'
    driven.driver.expression = "frame / 12"  # a simple expression: no Python needed
    bpy.context.view_layer.update()
    assert_frames_evaluate_after_blender(face, (2, 6, 9))


def test_nla_strips_fall_back_to_evaluating_after_blender(face):
    add_blendshapes(face)
    adt = face.data.shape_keys.animation_data
    strip = adt.nla_tracks.new().strips.new("visemes", 1, adt.action)
    strip.scale, strip.repeat = 1.5, 2.0  # the action's frames are not the scene's
    adt.action = None
    assert_frames_evaluate_after_blender(face, (4, 11, 20))


def test_stacks_with_other_kinds_fall_back_to_evaluating_after_blender(face):
    add_blendshapes(face)
    assert bpy.ops.marionette.ffd_add(resolution=(2, 2, 2)) == {'FINISHED'}  # an untouched lattice: identity
    for frame in (3, 8):
        assert step(lambda: bpy.context.scene.frame_set(frame))[:2] == (1, 0)
        assert_matches_blender(face)


def test_a_wrong_guess_is_evaluated_again_after_blender(face):
    add_blendshapes(face)
    blocks = face.data.shape_keys.key_blocks

    def late(scene, _depsgraph=None):  # runs after Marionette's guess, before Blender's evaluation
        blocks["E"].value = 0.05 * scene.frame_current
    bpy.app.handlers.frame_change_pre.append(late)
    try:
        for frame in (3, 8):
            assert step(lambda: bpy.context.scene.frame_set(frame))[:2] == (2, 1)
            assert_matches_blender(face)
    finally:
        bpy.app.handlers.frame_change_pre.remove(late)


def _render_scene(face_obj, tmp_path, ours):
    if ours:
        add_blendshapes(face_obj)
    noise = curve(face_obj, "AI").modifiers.new('NOISE')
    noise.strength, noise.scale = 1.5, 3.0
    for o in bpy.data.objects:
        if o.type == 'MESH':
            o.hide_render = o != face_obj
    corners = [face_obj.matrix_world @ Vector(c) for c in face_obj.bound_box]
    target = sum(corners, Vector()) / 8
    size = max((c - target).length for c in corners)
    eye = target + Vector((0.0, -3.0, 0.8)) * size
    return save_render_scene(str(tmp_path / ("ours.blend" if ours else "theirs.blend")), eye, target, 32)


def test_rendered_frames_match_blenders_shape_keys(open_fixture, tmp_path):
    frames = (2, 9)
    paths = {}
    for ours in (True, False):
        open_fixture("blendshape")
        paths[ours] = _render_scene(bpy.data.objects["test_bs_face"], tmp_path, ours)
    got = render_animation(paths[True], tmp_path / "ours", addon=True, frames=frames)
    want = render_animation(paths[False], tmp_path / "theirs", addon=False, frames=frames)
    assert np.abs(got[2] - got[9]).max() > 0.05, "frames 2 and 9 should differ"
    for f in frames:
        assert np.abs(got[f] - want[f]).max() < 1e-3, "frame %d" % f
