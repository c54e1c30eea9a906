"""Blendshape add-on: the BLENDSHAPE deformer against Blender's own shape-key
evaluation (fixture frames, animated values, values set from Python, the active
key changed), weight solving against the target's known generating weights
(mesh and marker subsets), PCA keys rebuilt by Blender's evaluation within the
reported error and against numpy's SVD, lip-sync keyframes, and errors that
leave the mesh and its keys untouched."""
import json

import bpy
import numpy as np
import pytest

from conftest import evaluated_positions, make_active

VISEMES = ("MBP", "AI", "O", "E", "etc", "FV")


@pytest.fixture
def face(open_fixture):
    open_fixture("blendshape")
    obj = bpy.data.objects["test_bs_face"]
    make_active(obj)
    return obj


def blender_mix(obj):
    """Blender's own evaluation: our deformer off and the pin off, then restored."""
    pin = obj.show_only_shape_key
    enabled = [d.enabled for d in obj.marionette.deformers]
    for d in obj.marionette.deformers:
        d.enabled = False
    obj.show_only_shape_key = False
    got = evaluated_positions(obj)
    obj.show_only_shape_key = pin
    for d, e in zip(obj.marionette.deformers, enabled):
        d.enabled = e
    return got


def add_blendshapes(obj):
    make_active(obj)
    assert bpy.ops.marionette.blendshape_add() == {'FINISHED'}
    d = obj.marionette.deformers[0]
    assert d.kind == 'BLENDSHAPE' and obj.show_only_shape_key
    return d


@pytest.mark.parametrize("frame", [1, 5, 10])
def test_mix_matches_blender_at_fixture_frames(face, frame):
    d = add_blendshapes(face)
    bpy.context.scene.frame_set(frame)
    want = evaluated_positions(bpy.data.objects["expected_bs_frame_%d" % frame])
    got = evaluated_positions(face)
    assert d.error == ""
    assert np.abs(got - want).max() < 1e-5


def test_mix_follows_animation_between_keys_and_values_set_from_python(face):
    add_blendshapes(face)
    for frame in (2, 3, 7, 9):
        bpy.context.scene.frame_set(frame)
        assert np.abs(evaluated_positions(face) - blender_mix(face)).max() < 1e-5
    blocks = face.data.shape_keys.key_blocks
    blocks["etc"].value = 0.9
    blocks["FV"].value = -0.8
    bpy.context.view_layer.update()
    got = evaluated_positions(face)
    assert np.abs(got - blender_mix(face)).max() < 1e-5
    assert np.abs(got - evaluated_positions(bpy.data.objects["expected_bs_frame_1"])).max() > 1e-3


def test_incremental_updates_do_not_drift(face):
    from marionette.blendshape import kind
    from marionette.stack import evaluate
    before = dict(kind.stats)
    add_blendshapes(face)
    blocks = face.data.shape_keys.key_blocks
    scene = bpy.context.scene
    worst = 0.0
    for step in range(60):  # frame changes (one animated pair) and sliders, incremental throughout
        scene.frame_set(1 + step % 10)
        if step % 3 == 0:
            blocks["etc"].value = 0.1 + 0.02 * step
        bpy.context.view_layer.update()
        worst = max(worst, np.abs(evaluated_positions(face) - blender_mix(face)).max())
    assert worst < 1e-5
    assert kind.stats["incremental"] - before["incremental"] > 40 and kind.stats["full"] - before["full"] <= 3
    got = evaluated_positions(face)
    evaluate.forget(face)  # a fresh full mix at the same values: the updates left no drift
    evaluate.evaluate(face, force=True)
    assert np.abs(got - evaluated_positions(face)).max() < 1e-6


def test_mix_is_independent_of_the_active_key(face):
    add_blendshapes(face)
    bpy.context.scene.frame_set(5)
    face.active_shape_key_index = 3
    bpy.context.view_layer.update()
    assert np.abs(evaluated_positions(face) - blender_mix(face)).max() < 1e-5


def test_without_the_pin_keys_are_not_doubled(face):
    d = add_blendshapes(face)
    face.show_only_shape_key = False
    bpy.context.scene.frame_set(5)
    got = evaluated_positions(face)
    assert "pin" in d.error
    assert np.abs(got - evaluated_positions(bpy.data.objects["expected_bs_frame_5"])).max() < 1e-5


def key_values_at(obj, names, frame):
    bpy.context.scene.frame_set(frame)
    key = obj.data.shape_keys.evaluated_get(bpy.context.evaluated_depsgraph_get())
    return np.array([key.key_blocks[n].value for n in names])


def mute_extras(obj):
    """The target's weights generate VISEMES only: take the other keys out of the fit."""
    for b in obj.data.shape_keys.key_blocks:
        if b.name not in VISEMES and b != obj.data.shape_keys.reference_key:
            obj.shape_key_remove(b)


def test_solve_recovers_generating_weights_and_keys_them(face):
    mute_extras(face)
    target = bpy.data.objects["test_bs_target"]
    truth = np.array(target["generating_weights"])
    assert bpy.ops.marionette.blendshape_solve(target=target.name, frame_start=1, frame_end=5) == {'FINISHED'}
    for f in range(1, 6):
        assert np.abs(key_values_at(face, VISEMES, f) - truth[f - 1]).max() < 1e-4
    assert len(face["marionette_fit_residual"]) == 5
    assert max(face["marionette_fit_rms"]) < 1e-5


def test_solve_in_world_space_follows_the_objects(face):
    mute_extras(face)
    target = bpy.data.objects["test_bs_target"]
    truth = np.array(target["generating_weights"])
    assert bpy.ops.marionette.blendshape_solve(target=target.name, frame_start=2, frame_end=2,
                                               space='WORLD') == {'FINISHED'}
    assert np.abs(key_values_at(face, VISEMES, 2) - truth[1]).max() > 0.05  # 3 units away: no fit
    target.matrix_world = face.matrix_world
    assert bpy.ops.marionette.blendshape_solve(target=target.name, frame_start=2, frame_end=2,
                                               space='WORLD') == {'FINISHED'}
    assert np.abs(key_values_at(face, VISEMES, 2) - truth[1]).max() < 1e-4


def test_solve_from_a_subset_of_markers(face):
    mute_extras(face)
    truth = np.array(bpy.data.objects["test_bs_target"]["generating_weights"])
    coll = bpy.data.collections["bs_markers"]
    for e in coll.objects:
        e["marionette_mesh"], e["marionette_vertices"], e["marionette_weights"] = face.name, [e["marker_vertex"]], [1.0]
    assert bpy.ops.marionette.blendshape_solve(markers=coll.name, frame_start=1, frame_end=5) == {'FINISHED'}
    for f in range(1, 6):
        assert np.abs(key_values_at(face, VISEMES, f) - truth[f - 1]).max() < 1e-3


def test_bind_markers_picks_nearest_vertices(face):
    coll = bpy.data.collections["bs_markers"]
    bpy.context.scene.frame_set(1)
    assert bpy.ops.marionette.blendshape_bind_markers(markers=coll.name) == {'FINISHED'}
    co = np.array([v.co[:] for v in face.data.shape_keys.reference_key.data])
    world = co @ np.array(face.matrix_world)[:3, :3].T + np.array(face.matrix_world)[:3, 3]
    for e in coll.objects:
        v = e["marionette_vertices"][0]
        d = np.linalg.norm(world - np.array(e.matrix_world.translation), axis=1)
        assert d[v] == pytest.approx(d.min())


def test_pca_keys_rebuild_samples_within_reported_error(face):
    key = face.data.shape_keys
    samples = [b for b in key.key_blocks if b != key.reference_key]
    X = np.array([[c for v in b.data for c in v.co] for b in samples])
    assert bpy.ops.marionette.blendshape_pca(k=3, source='KEYS') == {'FINISHED'}
    max_err = face["marionette_pca_max_error"]
    s = np.linalg.svd(X - X.mean(axis=0), compute_uv=False)
    assert face["marionette_pca_variance_explained"] == pytest.approx(np.sum(s[:3] ** 2) / np.sum(s ** 2), rel=1e-6)
    basis = np.array([v.co[:] for v in key.reference_key.data]).ravel()
    mean = np.array([v.co[:] for v in key.key_blocks["PCA Mean"].data]).ravel()
    comps = [np.array([v.co[:] for v in key.key_blocks["PCA %d" % j].data]).ravel() - basis for j in (1, 2, 3)]
    for b in key.key_blocks:
        b.value = 0.0
    key.animation_data_clear()
    key.key_blocks["PCA Mean"].value = 1.0
    for i in (0, 3, 6):
        for j, c in enumerate(comps):
            key.key_blocks["PCA %d" % (j + 1)].value = (X[i] - mean) @ c / (c @ c)
        bpy.context.view_layer.update()
        err = np.linalg.norm(evaluated_positions(face) - X[i].reshape(-1, 3), axis=1).max()
        assert err <= max_err + 1e-5


def test_pca_from_animation_builds_a_keyed_object(face):
    assert bpy.ops.marionette.blendshape_pca(k=2, source='ANIMATION', frame_start=1, frame_end=10) == {'FINISHED'}
    holder = bpy.data.objects["test_bs_face PCA"]
    assert holder["marionette_pca_variance_explained"] > 0.99  # two keys animated: rank 2 around the mean
    for frame in (1, 4, 10):
        bpy.context.scene.frame_set(frame)
        want = evaluated_positions(face)
        assert np.abs(evaluated_positions(holder) - want).max() <= holder["marionette_pca_max_error"] + 1e-5


def lipsync_values(face, names, frames):
    return {n: key_values_at_many(face, n, frames) for n in names}


def key_values_at_many(face, name, frames):
    return [float(key_values_at(face, [name], f)[0]) for f in frames]


@pytest.mark.parametrize("fmt", ["simple", "rhubarb_tsv", "rhubarb_json"])
def test_lipsync_keys_the_right_visemes_at_the_right_frames(face, tmp_path, fmt):
    scene = bpy.context.scene
    scene.render.fps, scene.render.fps_base = 24, 1.0
    cues = [("X", 0.0, 0.5), ("A", 0.5, 1.0), ("D", 1.0, 1.5), ("E", 1.5, 2.0), ("X", 2.0, 2.5)]
    if fmt == "simple":
        path = tmp_path / "t.tsv"
        arpabet = {"X": "sil", "A": "M", "D": "AA", "E": "AO"}
        path.write_text("phoneme\tstart\tend\n" + "".join("%s\t%g\t%g\n" % (arpabet[p], s, e) for p, s, e in cues))
    elif fmt == "rhubarb_tsv":
        path = tmp_path / "t.tsv"
        path.write_text("".join("%g\t%s\n" % (s, p) for p, s, _ in cues) + "2.5\tX\n")
    else:
        path = tmp_path / "t.json"
        path.write_text(json.dumps({"metadata": {}, "mouthCues": [{"start": s, "end": e, "value": p}
                                                                   for p, s, e in cues]}))
    assert bpy.ops.marionette.lipsync(filepath=str(path), start_frame=1, blend=0.1) == {'FINISHED'}
    frame = lambda t: 1 + round(t * 24)
    # Middle of each cue: its viseme fully on, the others off.
    for viseme, s, e in [("MBP", 0.5, 1.0), ("AI", 1.0, 1.5), ("O", 1.5, 2.0)]:
        mid = frame((s + e) / 2)
        values = key_values_at(face, ["MBP", "AI", "O"], mid)
        for name, v in zip(["MBP", "AI", "O"], values):
            assert v == pytest.approx(1.0 if name == viseme else 0.0, abs=1e-6), (fmt, viseme, name, mid)
    # At a boundary the two neighbours cross-fade and sum to one.
    at = key_values_at(face, ["MBP", "AI"], frame(1.0))
    assert at.sum() == pytest.approx(1.0, abs=1e-6) and 0 < at[0] < 1
    assert key_values_at(face, ["MBP"], frame(0.2))[0] == pytest.approx(0.0, abs=1e-6)


def test_lipsync_mapping_override(face, tmp_path):
    path = tmp_path / "t.tsv"
    path.write_text("0\tA\n0.5\tX\n")
    assert bpy.ops.marionette.lipsync(filepath=str(path), mapping="A=FV", start_frame=1) == {'FINISHED'}
    assert key_values_at(face, ["FV"], 7)[0] == pytest.approx(1.0)
    assert face.data.shape_keys.animation_data.action.fcurves.find('key_blocks["MBP"].value') is None


def snapshot(obj):
    key = obj.data.shape_keys
    co = np.array([v.co[:] for v in obj.data.vertices])
    if key is None:
        return co, None, None
    action = key.animation_data.action if key.animation_data else None
    curves = None if action is None else [(fc.data_path, len(fc.keyframe_points)) for fc in action.fcurves]
    return co, [(b.name, b.value, b.slider_min, b.slider_max) for b in key.key_blocks], curves


def assert_untouched(obj, before):
    after = snapshot(obj)
    assert np.array_equal(after[0], before[0]) and after[1:] == before[1:]


def test_errors_leave_mesh_and_keys_untouched(face, tmp_path):
    before = snapshot(face)
    with pytest.raises(RuntimeError, match="vertices"):
        bpy.ops.marionette.blendshape_solve(target="test_bs_other", frame_start=1, frame_end=3)
    with pytest.raises(RuntimeError, match="not a mesh"):
        bpy.ops.marionette.blendshape_solve(target="nonexistent", frame_start=1, frame_end=3)
    with pytest.raises(RuntimeError, match="cannot read"):
        bpy.ops.marionette.lipsync(filepath=str(tmp_path / "missing.tsv"))
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(RuntimeError, match="Rhubarb JSON"):
        bpy.ops.marionette.lipsync(filepath=str(bad))
    garbage = tmp_path / "garbage.tsv"
    garbage.write_text("AA\t0\t0.5\nB\tsoon\tlater\n")
    with pytest.raises(RuntimeError, match=r"garbage\.tsv:2: 'soon' is not a time"):
        bpy.ops.marionette.lipsync(filepath=str(garbage))
    with pytest.raises(RuntimeError, match="out of range"):
        bpy.ops.marionette.blendshape_pca(k=50, source='KEYS')
    assert_untouched(face, before)
    assert bpy.context.scene.frame_current == 1

    cube = bpy.data.objects["test_bs_nokeys"]
    make_active(cube)
    before = snapshot(cube)
    for op, kw in ((bpy.ops.marionette.blendshape_solve, {"target": "test_bs_face"}),
                   (bpy.ops.marionette.blendshape_add, {}), (bpy.ops.marionette.blendshape_pca, {"k": 1}),
                   (bpy.ops.marionette.lipsync, {"filepath": str(garbage)})):
        with pytest.raises(RuntimeError, match="shape keys"):
            op(**kw)
    assert_untouched(cube, before)
    assert len(cube.marionette.deformers) == 0


class RecordingLayout:
    """A UILayout stand-in (background mode has none) that checks every property and
    operator the panel names, including the operator properties it sets."""

    def __init__(self, names):
        self.names = names

    def __getattr__(self, _):  # row, box, column, label, separator, template_list, ...
        return lambda *a, **k: self

    def prop(self, data, name, **_):
        assert name in data.bl_rna.properties, name
        self.names.add(name)

    def prop_search(self, data, name, search_data, search_name, **_):
        assert name in data.bl_rna.properties and search_name in search_data.bl_rna.properties, name
        self.names.add(name)

    def operator(self, idname, **_):
        module, name = idname.split(".")
        props = getattr(getattr(bpy.ops, module), name).get_rna_type().properties
        self.names.add(idname)
        return OperatorProps(props)


class OperatorProps:
    def __init__(self, props):
        object.__setattr__(self, "props", props)

    def __setattr__(self, name, value):
        assert name in self.props, name


@pytest.mark.parametrize("source", ['TARGET', 'MARKERS'])
def test_panel_draws_existing_settings_and_operators(face, source):
    import types
    scene = bpy.context.scene
    scene.marionette_blendshape.source = source
    names = set()
    context = types.SimpleNamespace(active_object=face, scene=scene)
    panel = bpy.types.MARIONETTE_PT_blendshapes
    assert panel.bl_parent_id == "MARIONETTE_PT_main" and panel.poll(context)
    panel.draw(types.SimpleNamespace(layout=RecordingLayout(names)), context)
    assert {"marionette.blendshape_add", "marionette.blendshape_solve", "marionette.blendshape_pca",
            "marionette.lipsync", "lipsync_file"} <= names
    assert ("markers" in names) == (source == 'MARKERS')
    bpy.ops.marionette.lipsync_mapping_reset()
    item = scene.marionette_lipsync_mapping[0]
    bpy.types.MARIONETTE_UL_visemes.draw_item(None, context, RecordingLayout(names), scene, item, 0, None, "", 0)
    assert {"phoneme", "shape_key"} <= names


def test_removing_the_deformer_gives_blender_its_mix_back(face):
    add_blendshapes(face)
    bpy.context.scene.frame_set(5)
    assert bpy.ops.marionette.deformer_remove() == {'FINISHED'}
    bpy.context.view_layer.update()
    assert not face.show_only_shape_key and "marionette_pin_was_on" not in face
    assert np.abs(evaluated_positions(face) - evaluated_positions(bpy.data.objects["expected_bs_frame_5"])).max() < 1e-5


def test_second_blendshapes_deformer_is_refused(face):
    add_blendshapes(face)
    with pytest.raises(RuntimeError, match="already"):
        bpy.ops.marionette.blendshape_add()
    assert len(face.marionette.deformers) == 1


def test_the_first_blendshapes_deformer_shown_in_this_mode_mixes(face):
    """Two (a script can add a second): one shown only in renders, one only in the viewport.
    In the viewport the second mixes, exactly once, and is not refused as a second mix."""
    first = add_blendshapes(face)
    second = face.marionette.deformers.add()
    second.kind, second.name = 'BLENDSHAPE', "Blendshapes viewport"
    first.show_viewport, first.show_render = False, True
    second.show_viewport, second.show_render = True, False
    bpy.context.scene.frame_set(5)
    got = evaluated_positions(face)
    assert second.error == ""
    assert np.abs(got - evaluated_positions(bpy.data.objects["expected_bs_frame_5"])).max() < 1e-5


def test_applying_the_deformer_is_refused_and_changes_nothing(face):
    add_blendshapes(face)
    bpy.context.scene.frame_set(5)
    before = evaluated_positions(face)
    from marionette.stack.inputs import key_positions as key_data
    keys = [key_data(b) for b in face.data.shape_keys.key_blocks]
    with pytest.raises(RuntimeError, match="shape keys are its data"):
        bpy.ops.marionette.deformer_apply()
    assert len(face.marionette.deformers) == 1
    assert all(np.array_equal(k, key_data(b)) for k, b in zip(keys, face.data.shape_keys.key_blocks))
    assert np.array_equal(evaluated_positions(face), before)
