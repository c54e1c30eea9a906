"""The handlers find the stacks to evaluate without scanning every object on
each update (addon/registry.py), and miss none: stacks made from Python,
renamed objects, objects in a reopened file."""
import bpy
import numpy as np

from conftest import evaluated_positions, rest_positions
from test_stack import bend, bent  # noqa: F401  (bent is a fixture)

from marionette.stack import handlers


def test_a_stack_made_from_python_properties_is_live(bent):
    """No operator, no stack_ops: only the properties, as a script might."""
    obj, lat = bent
    other = obj.copy()
    other.data = obj.data.copy()
    other.marionette.deformers.clear()
    other.modifiers.clear()
    bpy.context.scene.collection.objects.link(other)
    evaluated_positions(other)
    d = other.marionette.deformers.add()
    d.kind, d.name, d.control = 'FFD', "FFD", lat
    assert np.abs(evaluated_positions(other) - evaluated_positions(obj)).max() < 1e-5
    bend(lat, 0.6)
    assert np.abs(evaluated_positions(other) - evaluated_positions(obj)).max() < 1e-5


def test_a_renamed_object_stays_live(bent):
    obj, lat = bent
    obj.name = "renamed"
    before = evaluated_positions(obj)
    bend(lat, 0.6)
    after = evaluated_positions(obj)
    assert np.abs(after - before).max() > 1e-2
    assert np.array_equal(rest_positions(obj), rest_positions(bpy.data.objects["renamed"]))


def test_an_unrelated_update_tests_no_other_object(bent):
    """Moving an object without a stack, in a scene of many, re-tests only the
    known stacks: the cost of an update doesn't grow with the scene."""
    obj, lat = bent
    empties = [bpy.data.objects.new("empty%d" % i, None) for i in range(200)]
    for e in empties:
        bpy.context.scene.collection.objects.link(e)
    evaluated_positions(obj)
    tested = []
    real = handlers.stacks.test
    handlers.stacks.test = lambda o: tested.append(o.name) or real(o)
    try:
        empties[0].location.x = 1.0
        evaluated_positions(obj)
    finally:
        handlers.stacks.test = real
    assert 0 < len(tested) <= 3, tested
