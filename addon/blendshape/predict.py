"""The shape-key values Blender is about to evaluate, known before it does.

A frame change (or a slider set from Python) used to cost two full evaluations
of the object at a million vertices: Blender evaluated it with the old result,
the stack's handler mixed the keys and wrote the output holder, and Blender
evaluated it again. Before an evaluation (frame_change_pre,
depsgraph_update_pre) the values it will produce can be known in the common
case, so the stack mixes then and Blender evaluates once (stack/handlers.py).

The values are written into the depsgraph's evaluated copy of the Key, where
the stack reads them (evaluation_context.evaluated); Blender overwrites that
copy with the same values moments later (animation, or a copy of the original
after a value was set), so nothing of Blender's changes. When a value can't
be known (drivers, NLA, a muted or non-value F-curve, a key being renamed,
added or removed), nothing is written and the stack evaluates after Blender as
before. A wrong guess costs time, never correctness: the handler after the
evaluation compares the stack's signature (which holds every value) with the
one evaluated before, and evaluates again when they differ.
"""
from ..util import value_path

stats = {"prepared": 0, "declined": 0}


def value_curves(key):
    """{block name: F-curve} when the key's animation is its action's value
    curves alone (each one evaluable as Blender does), else None."""
    adt = key.animation_data
    if adt is None:
        return {}
    if len(adt.drivers) or len(adt.nla_tracks) or adt.use_tweak_mode:
        return None  # NLA blending and drivers depend on more than one curve's time
    action = adt.action
    if action is None:
        return {}
    by_path = {value_path(b): b.name for b in key.key_blocks}
    curves = {}
    for fc in action.fcurves:
        name = by_path.get(fc.data_path)
        if name is None or fc.array_index != 0 or fc.mute or not fc.is_valid or fc.is_empty:
            return None  # something else is animated, or Blender skips this curve
        if fc.group is not None and fc.group.mute:
            return None
        curves[name] = fc
    return curves


def prepare(obj, graph, time):
    """Write into graph's evaluated Key of obj the values its next evaluation
    gives: at `time` (a frame change) the F-curves' values, and each
    unanimated key's own value. False (and nothing written) when they can't be known."""
    key = obj.data.shape_keys
    if key is None:
        return False
    curves = value_curves(key)
    copy = key.evaluated_get(graph)
    if curves is None or not copy.is_evaluated or len(copy.key_blocks) != len(key.key_blocks):
        stats["declined"] += 1
        return False
    pairs = list(zip(key.key_blocks, copy.key_blocks))
    if any(b.name != c.name for b, c in pairs):
        stats["declined"] += 1
        return False  # keys renamed, added or removed: the copy is rebuilt first
    for b, c in pairs:
        curve = curves.get(b.name)
        if curve is None:
            value = b.value  # a value set from Python reaches the copy with the evaluation
        elif time is None:
            continue  # animated and no frame change: Blender keeps the value it has
        else:
            value = curve.evaluate(time)  # clamped to the slider range on assignment, as Blender does
        if c.value != value:
            c.value = value
        if c.mute != b.mute:
            c.mute = b.mute
    stats["prepared"] += 1
    return True
