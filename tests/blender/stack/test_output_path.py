"""The output path (addon/stack/output.py): the holder mesh and the node
groups that show the stack's result, where the modifier sits, old files."""
import bpy
import numpy as np

from conftest import evaluated_positions, rest_positions
from test_stack import bend, bent  # noqa: F401  (bent is a fixture)

from marionette.stack import evaluate, output


def _kind(obj):
    return obj.modifiers[output.MODIFIER].node_group.get(output.GROUP_KIND)


def _move(obj, name, index):
    with bpy.context.temp_override(object=obj):
        assert bpy.ops.object.modifier_move_to_index(modifier=name, index=index) == {'FINISHED'}


def test_first_in_the_stack_the_holder_holds_the_result(bent):
    obj, lat = bent
    assert obj.modifiers[0].name == output.MODIFIER and _kind(obj) == output.POSITIONS
    held = output.holder(obj, create=False)
    co = np.empty(len(held.data.vertices) * 3, np.float32)
    held.data.vertices.foreach_get("co", co)
    assert np.abs(co.reshape(-1, 3) - evaluated_positions(obj)).max() < 1e-6


def test_below_another_modifier_it_keeps_that_modifier_s_result(bent):
    """Moved below the user's Displace (a uniform 0.1 along local Z without a
    texture), the modifier adds the deformers' offsets to the displaced
    positions instead of replacing them; moved back, it holds positions again."""
    obj, lat = bent
    deformed = evaluated_positions(obj)
    lift = np.array([0.0, 0.0, 0.1])
    disp = obj.modifiers.new("Displace", 'DISPLACE')
    disp.direction, disp.strength, disp.mid_level = 'Z', 0.2, 0.5
    assert np.abs(evaluated_positions(obj) - (deformed + lift)).max() < 1e-5
    _move(obj, "Displace", 0)
    assert np.abs(evaluated_positions(obj) - (deformed + lift)).max() < 1e-5
    assert _kind(obj) == output.OFFSETS
    bend(lat, 0.5)  # live below it too
    moved = evaluated_positions(obj)
    assert np.abs(moved - deformed).max() > 1e-2
    _move(obj, output.MODIFIER, 0)
    assert _kind(obj) == output.POSITIONS
    assert np.abs(evaluated_positions(obj) - moved).max() < 1e-5
    obj.modifiers.remove(obj.modifiers["Displace"])
    assert np.abs(evaluated_positions(obj) - (moved - lift)).max() < 1e-5


def test_a_file_from_before_the_holder_held_positions_is_upgraded(bent, tmp_path):
    """Files saved while the holder held offsets: a "Marionette Output" group
    with no kind mark, adding the holder's positions as offsets. Such a file
    opens with its saved shape, and the first evaluation switches it over."""
    obj, lat = bent
    deformed = evaluated_positions(obj)
    mod = obj.modifiers[output.MODIFIER]
    held = output.holder(obj, create=False)
    current = mod.node_group
    old = output.node_group(output.OFFSETS)
    del old[output.GROUP_KIND]
    current.name, old.name = "unused", output.NODE_GROUP
    mod.node_group = old
    mod[old.inputs[1].identifier] = held
    mod.node_group = old
    held.data.vertices.foreach_set("co", (deformed - rest_positions(obj)).astype(np.float32).ravel())
    held.data.update_tag()
    assert np.abs(evaluated_positions(obj) - deformed).max() < 1e-5
    path, name = str(tmp_path / "old.blend"), obj.name
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path, load_ui=False)
    obj = bpy.data.objects[name]
    assert np.abs(evaluated_positions(obj) - deformed).max() < 1e-5
    assert _kind(obj) == output.POSITIONS


def test_duplicated_object_gets_its_own_holder(bent):
    obj, lat = bent
    deformed = evaluated_positions(obj)
    copy = obj.copy()  # what Shift+D does: the modifier still points at obj's holder
    copy.data = obj.data.copy()
    bpy.context.scene.collection.objects.link(copy)
    copy.marionette.deformers[0].strength = 0.5
    half = evaluated_positions(copy)
    assert np.abs(half - deformed).max() > 1e-3
    assert np.array_equal(evaluated_positions(obj), deformed)


def test_a_file_from_before_the_offsets_holder_is_upgraded(bent):
    """Session-one files kept offsets in a `marionette_offset` attribute read by
    a one-input node group; opening one must still deform, and drop the attribute."""
    obj, lat = bent
    deformed = evaluated_positions(obj)
    old = bpy.data.node_groups.new("Marionette Output", 'GeometryNodeTree')
    old.inputs.new('NodeSocketGeometry', "Geometry")
    old.outputs.new('NodeSocketGeometry', "Geometry")
    obj.modifiers["Marionette"].node_group = old
    obj.data.attributes.new("marionette_offset", 'FLOAT_VECTOR', 'POINT')
    from marionette.stack import evaluate
    evaluate.forget()
    evaluate.evaluate(obj, force=True)
    assert np.abs(evaluated_positions(obj) - deformed).max() < 1e-6
    assert "marionette_offset" not in obj.data.attributes
    assert len(obj.modifiers["Marionette"].node_group.inputs) == 2
