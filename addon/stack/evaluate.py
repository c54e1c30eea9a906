"""Evaluating one object's deformer stack and handing the result to Blender.

The stack runs top to bottom: each enabled deformer reads the previous
result, and its output is blended back by strength x vertex-group weight.
The result goes out through output.py. Nothing is written to the rest mesh.
"""
import random

import numpy as np

from .. import registry
from . import cache, evaluation_context, kinds, output
from .evaluation_context import EvaluationContext
from .properties import LEGACY_FLAG, legacy_off, upgrade
from .inputs import ShapeKeyError

stats = {"evaluations": 0}
# {name_full: registry.key(obj)} of the objects whose every live deformer's kind
# can evaluate before Blender (kind.prepare), as of their last evaluation: the
# pre handlers look at these alone. A stale entry costs nothing but a fallback to
# evaluating after Blender (which always checks), so a stack edit is seen at its
# next evaluation.
preparable = {}


def context(obj):
    """A new evaluation of obj's stack (see EvaluationContext)."""
    return EvaluationContext(obj)


def check(ctx, deformer, kind):
    """kind.check, once per evaluation (the signature and the run both ask)."""
    return ctx.memo(deformer, lambda: kind.check(ctx.obj, deformer), "check")


def inputs_of(obj):
    return cache.of(obj).inputs


def forget(obj=None, deformer=None):
    """Drop cached state (of one deformer, one object, or all): after undo,
    reload or an edit (cache.forget)."""
    if obj is None:
        preparable.clear()
    elif deformer is None:
        preparable.pop(obj.name_full, None)
    cache.forget(obj, deformer)


def forget_name(name_full):
    """Drop what is kept for the object once called name_full (deleted, renamed or emptied)."""
    preparable.pop(name_full, None)
    cache.forget_name(name_full)


def new_uid(stack, taken=None):
    """A deformer uid unused in stack: random, so that deformers of objects made
    apart (a deleted object and a new one of its name) hardly ever share one."""
    taken = {d.uid for d in stack.deformers} if taken is None else taken
    while True:
        uid = random.randrange(1, 1 << 31)
        if uid not in taken:
            return uid


def _repair_uids(obj, deformers):
    """Give every deformer without a uid (added by a script, or from a file
    made before uids), or sharing one with a deformer above it, a new one."""
    taken = set()
    for d in deformers:
        if d.uid == 0 or d.uid in taken:
            uid = new_uid(obj.marionette, taken | {e.uid for e in deformers})
            try:
                d.uid = uid
            except AttributeError:  # linked data: read-only (its states may then be shared)
                pass
        taken.add(d.uid)


def rendering():
    """True when the stack evaluates for a render: the handler's depsgraph is a render's
    (`blender -b -a` and F12 hand frame_change_post their own, mode 'RENDER'). Deformers
    then use show_render, else show_viewport, as Blender's modifiers do."""
    graph = evaluation_context._current[0]  # (not ctx.depsgraph: finding the context's costs)
    return graph is not None and graph.mode == 'RENDER'


def shown(d, render):
    """d's show_render or show_viewport flag (an older file's one flag off: neither)."""
    return (d.show_render if render else d.show_viewport) and not legacy_off(d)


def mode_dependent(obj):
    """Whether obj's stack gives another result in a render than in the viewport."""
    return any(shown(d, True) != shown(d, False) for d in obj.marionette.deformers)


def has_stack(obj):
    return obj is not None and obj.type == 'MESH' and len(obj.marionette.deformers) > 0


KEY_PART = 2  # where the shape keys' state sits in a signature


def signature(ctx):
    """Everything the result depends on, except the rest mesh (checked apart)."""
    obj = ctx.obj
    stack = obj.marionette
    deformers = stack.deformers
    uids = [d.uid for d in deformers]
    if 0 in uids or len(set(uids)) != len(uids):
        _repair_uids(obj, deformers)
    render = rendering()
    parts = [len(obj.data.vertices), stack.baked, ctx.inputs.key_signature(obj),
             tuple(obj.vertex_groups.keys()), output.kind_for(obj)]
    for d in deformers:
        kind = kinds.get(d.kind)
        if LEGACY_FLAG in d:  # a file from before show_viewport/show_render
            upgrade(d)
        on = live(d, render)
        parts.append((d.kind, on, d.strength, d.vertex_group, d.invert_vertex_group,
                      d.control.name if d.control else None,
                      kind.signature(ctx, d) if on and check(ctx, d, kind) is None else None))
    return tuple(parts)


def _set_error(deformer, message):
    if deformer.error != message:
        deformer.error = message


def _reused(ctx, what, like):
    """The stack's array `what`, shaped like `like`, kept between evaluations: a
    fresh #V by 3 array every evaluation costs its page faults again (~5 ms at 1M)."""
    buffers = ctx.cache.buffers
    buffer = buffers.get(what)
    if buffer is None or buffer.shape != like.shape or buffer.dtype != like.dtype:
        buffer = buffers[what] = np.empty_like(like)
    return buffer


def live(d, render=None):
    """Whether d evaluates: shown in this mode (render: rendering() when None), strength > 0."""
    return shown(d, rendering() if render is None else render) and d.strength > 0.0


def run(obj, positions, deformers, ctx=None, reuse=False):
    """Deform `positions` (#V by 3 float32) through `deformers`; returns (result, applied).

    Deformers that can't evaluate are skipped with their error recorded.
    ctx: the evaluation this run belongs to (its signature's), else a new one.
    reuse: the last deformer writes into obj's reused result array, which the
    next evaluation overwrites (kinds may keep their inputs, never see it)."""
    ctx = ctx or EvaluationContext(obj)
    cache = ctx.inputs
    current = positions
    applied = 0
    render = rendering()
    on = [live(d, render) for d in deformers]
    last = max((i for i, d in enumerate(deformers) if on[i]), default=-1) if reuse else -1
    all_prepare = last >= 0
    for i, d in enumerate(deformers):
        if not on[i]:
            continue
        kind = kinds.get(d.kind)
        all_prepare = all_prepare and kinds.can_prepare(kind)
        problem = check(ctx, d, kind)
        weights = None
        if problem is None:
            try:
                weights = cache.weights_of(obj, d.vertex_group, d.invert_vertex_group)
            except KeyError as ex:
                problem = "%s: %s" % (d.name, ex.args[0])
        if problem is None:
            out = _reused(ctx, "result", current) if i == last else np.empty_like(current)
            try:
                kind.deform(ctx, d, current, out)
            except ValueError as ex:
                problem = "%s: %s" % (d.name, ex)
            else:
                # One sum (~0.3 ms a million coordinates) tells a NaN, an inf or an overflow:
                # a control at a huge or NaN place gives no result, and says so.
                if not np.isfinite(np.add.reduce(out, axis=None)):
                    problem = ("%s: its result is not finite (NaN, infinite or out of range): is a control "
                               "at a NaN, infinite or huge position?" % d.name)
        _set_error(d, problem or "")
        if problem:
            continue
        factor = np.float32(d.strength)
        if weights is not None or factor != 1.0:  # out = current + (out - current) w, in place
            out -= current
            out *= factor if weights is None else factor * weights[:, None]
            out += current
        current = out
        applied += 1
    if reuse:  # the object's own stack (evaluate), not a part of it
        if all_prepare:
            preparable[obj.name_full] = registry.key(obj)
        else:
            preparable.pop(obj.name_full, None)
    return current, applied


def evaluate(obj, force=False):
    """Bring obj's shown shape up to date. Returns True when it evaluated."""
    if not has_stack(obj) or obj.mode == 'EDIT':
        return False
    ctx = EvaluationContext(obj)
    sig = signature(ctx)
    stack = ctx.cache
    if not force and stack.signature == sig:
        return False
    stack.signature = sig
    stats["evaluations"] += 1
    if obj.marionette.baked:
        output.mute(obj)  # the Mesh Cache modifier plays the bake instead
        return True
    try:
        positions = ctx.inputs.positions(obj)
    except ShapeKeyError as ex:
        for d in obj.marionette.deformers:
            _set_error(d, str(ex))
        output.mute(obj)
        return True
    result, applied = run(obj, positions, obj.marionette.deformers, ctx, reuse=True)
    stack.result = result
    if applied:
        output.write(obj, result, positions)
    else:
        output.mute(obj)
    return True


def result(obj):
    """The last evaluated positions of obj (#V by 3 float32), evaluating if needed;
    the next evaluation overwrites them (copy to keep)."""
    evaluate(obj)
    res = cache.of(obj).result
    if res is None or len(res) != len(obj.data.vertices):
        res = inputs_of(obj).positions(obj)
    return res


def mesh_changed(obj):
    """Called when obj's mesh was updated outside a frame change: re-read what changed.

    Blender reports a mesh as updated when only its shape keys' values changed
    (a slider); its rest and weights are untouched then, and re-reading the
    weights costs seconds at a million vertices, so that case is told apart."""
    stack = cache.of(obj)
    inputs = stack.inputs
    last = stack.signature
    if last is not None and last[KEY_PART] != inputs.key_signature(obj):
        return
    if inputs.weights or inputs.table is not None:
        inputs.forget_weights()
        stack.signature = None
    if inputs.rest_changed(obj):
        stack.signature = None
        stack.deformers.clear()  # every deformer's state was made from the old rest
