"""Evaluating one object's deformer stack and handing the result to Blender.

The stack runs top to bottom: each enabled deformer reads the previous
result, and its output is blended back by strength x vertex-group weight.
The result goes out through output.py. Nothing is written to the rest mesh.
"""
import numpy as np

from . import kinds, output
from .inputs import MeshInputs, ShapeKeyError

_inputs = {}      # object name -> MeshInputs
_signatures = {}  # object name -> signature of its last evaluation
_results = {}     # object name -> last evaluated positions (#V by 3 float32)
_buffers = {}     # (object name, what) -> an array reused by every evaluation (see _reused)
stats = {"evaluations": 0}
# Names of the objects whose every live deformer's kind can evaluate before
# Blender (kind.prepare), as of their last evaluation: the pre handlers look
# at these alone. A stale entry costs nothing but a fallback to evaluating
# after Blender (which always checks), so a stack edit is seen at its next evaluation.
preparable = set()
_pass = [0]       # numbers evaluations, so that a kind's signature and deform can share work
_memo = {}        # (object name, deformer name, what) -> (pass, value)
def new_pass():
    """Start a new evaluation: memo() values of the last one are stale."""
    _pass[0] += 1


def memo(obj, deformer, compute, what="state"):
    """compute() once per evaluation of obj's stack: what a kind's signature
    reads (a pose, lattice points) its deform then reuses instead of reading again."""
    key = (obj.name, deformer.name, what)
    hit = _memo.get(key)
    if hit is not None and hit[0] == _pass[0]:
        return hit[1]
    value = compute()
    _memo[key] = (_pass[0], value)
    return value


def check(obj, deformer, kind):
    """kind.check, once per evaluation (the signature and the run both ask)."""
    return memo(obj, deformer, lambda: kind.check(obj, deformer), "check")


def inputs_of(obj):
    cache = _inputs.get(obj.name)
    if cache is None:
        cache = _inputs[obj.name] = MeshInputs()
    return cache


def forget(obj=None):
    """Drop caches (of one object, or all): after undo, reload or an edit."""
    names = [obj.name] if obj is not None else list(_inputs)
    _memo.clear()
    if obj is None:
        preparable.clear()
    else:
        preparable.discard(obj.name)
    for name in names:
        _inputs.pop(name, None)
        _signatures.pop(name, None)
        _results.pop(name, None)
        _buffers.pop((name, "result"), None)
    for kind in kinds.load().values():
        kind.forget(obj)


def has_stack(obj):
    return obj is not None and obj.type == 'MESH' and len(obj.marionette.deformers) > 0


KEY_PART = 2  # where the shape keys' state sits in a signature


def signature(obj):
    """Everything the result depends on, except the rest mesh (checked apart)."""
    stack = obj.marionette
    parts = [len(obj.data.vertices), stack.baked, inputs_of(obj).key_signature(obj),
             tuple(obj.vertex_groups.keys()), output.kind_for(obj)]
    for d in stack.deformers:
        kind = kinds.get(d.kind)
        parts.append((d.kind, d.enabled, d.strength, d.vertex_group, d.invert_vertex_group,
                      d.control.name if d.control else None,
                      kind.signature(obj, d) if live(d) and check(obj, d, kind) is None else None))
    return tuple(parts)


def _set_error(deformer, message):
    if deformer.error != message:
        deformer.error = message


def _reused(obj, what, like):
    """obj's array `what`, shaped like `like`, kept between evaluations: a fresh
    #V by 3 array every evaluation costs its page faults again (~5 ms at 1M)."""
    key = (obj.name, what)
    buffer = _buffers.get(key)
    if buffer is None or buffer.shape != like.shape or buffer.dtype != like.dtype:
        buffer = _buffers[key] = np.empty_like(like)
    return buffer


def live(d):
    return d.enabled and d.strength > 0.0


def run(obj, positions, deformers, fresh=True, reuse=False):
    """Deform `positions` (#V by 3 float32) through `deformers`; returns (result, applied).

    Deformers that can't evaluate are skipped with their error recorded.
    reuse: the last deformer writes into obj's reused result array, which the
    next evaluation overwrites (kinds may keep their inputs, never see it)."""
    if fresh:
        new_pass()
    cache = inputs_of(obj)
    current = positions
    applied = 0
    last = max((i for i, d in enumerate(deformers) if live(d)), default=-1) if reuse else -1
    all_prepare = last >= 0
    for i, d in enumerate(deformers):
        if not live(d):
            continue
        kind = kinds.get(d.kind)
        all_prepare = all_prepare and kinds.can_prepare(kind)
        problem = check(obj, d, kind)
        weights = None
        if problem is None:
            try:
                weights = cache.weights_of(obj, d.vertex_group, d.invert_vertex_group)
            except KeyError as ex:
                problem = "%s: %s" % (d.name, ex.args[0])
        if problem is None:
            out = _reused(obj, "result", current) if i == last else np.empty_like(current)
            try:
                kind.deform(obj, d, current, out)
            except ValueError as ex:
                problem = "%s: %s" % (d.name, ex)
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
        (preparable.add if all_prepare else preparable.discard)(obj.name)
    return current, applied


def evaluate(obj, force=False):
    """Bring obj's shown shape up to date. Returns True when it evaluated."""
    if not has_stack(obj) or obj.mode == 'EDIT':
        return False
    new_pass()
    sig = signature(obj)
    if not force and _signatures.get(obj.name) == sig:
        return False
    _signatures[obj.name] = sig
    stats["evaluations"] += 1
    if obj.marionette.baked:
        output.mute(obj)  # the Mesh Cache modifier plays the bake instead
        return True
    try:
        positions = inputs_of(obj).positions(obj)
    except ShapeKeyError as ex:
        for d in obj.marionette.deformers:
            _set_error(d, str(ex))
        output.mute(obj)
        return True
    result, applied = run(obj, positions, obj.marionette.deformers, fresh=False, reuse=True)
    _results[obj.name] = result
    if applied:
        output.write(obj, result, positions)
    else:
        output.mute(obj)
    return True


def result(obj):
    """The last evaluated positions of obj (#V by 3 float32), evaluating if needed;
    the next evaluation overwrites them (copy to keep)."""
    evaluate(obj)
    res = _results.get(obj.name)
    if res is None or len(res) != len(obj.data.vertices):
        res = inputs_of(obj).positions(obj)
    return res


def mesh_changed(obj):
    """Called when obj's mesh was updated outside a frame change: re-read what changed.

    Blender reports a mesh as updated when only its shape keys' values changed
    (a slider); its rest and weights are untouched then, and re-reading the
    weights costs seconds at a million vertices, so that case is told apart."""
    cache = inputs_of(obj)
    last = _signatures.get(obj.name)
    if last is not None and last[KEY_PART] != cache.key_signature(obj):
        return
    if cache.weights or cache.table is not None:
        cache.forget_weights()
        _signatures.pop(obj.name, None)
    if cache.rest_changed(obj):
        _signatures.pop(obj.name, None)
        for kind in kinds.load().values():
            kind.forget(obj)
