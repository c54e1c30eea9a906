"""What one evaluation of a stack shares with its deformers' kinds: which
depsgraph it reads animated data from, the mesh inputs, the stack's cache and
a memo of this evaluation (EvaluationContext)."""
import bpy
import numpy as np

from . import cache

_current = [None]  # the depsgraph a handler is running for, if any


def depsgraph():
    """The handler's depsgraph (a render has its own), else the context's."""
    return _current[0] or bpy.context.evaluated_depsgraph_get()


def evaluated(id_data):
    """id_data as the current depsgraph sees it: animated transforms and values.

    A render evaluates its own depsgraph and never flushes back to the
    original data, so anything animated must be read from here."""
    return id_data.evaluated_get(depsgraph())


def scene_time(scene):
    """The time Blender evaluates scene's current frame at (BKE_scene_ctime_get), in float32 as it does."""
    f32 = np.float32
    r = scene.render
    return float((f32(scene.frame_current) + f32(scene.frame_subframe)) * (f32(r.frame_map_new) / f32(r.frame_map_old)))


def scene_graph(scene):
    """The depsgraph scene is about to evaluate (the context's view layer); the
    pre handlers aren't given it."""
    context = bpy.context
    if context.scene != scene or context.view_layer is None:
        return None
    return context.view_layer.depsgraph


class using:
    """with using(depsgraph): ... -- evaluate against that depsgraph."""

    def __init__(self, depsgraph):
        self.depsgraph = depsgraph

    def __enter__(self):
        self.previous, _current[0] = _current[0], self.depsgraph

    def __exit__(self, *exc):
        _current[0] = self.previous


_MISSING = object()


class EvaluationContext:
    """One evaluation (one pass) of obj's stack, handed to each kind's
    signature and deform. The signature and the deform of one evaluation get
    the same context, so memo() lets the deform reuse what the signature read
    (a pose, lattice points) instead of reading it again; a new evaluation is
    a new context, whose memo starts empty.

        obj          the object whose stack evaluates
        depsgraph    the depsgraph animated data is read from (the handler's,
                     a render's own, else the context's; looked up when first asked)
        inputs       obj's stack.inputs.MeshInputs (rest, shape keys, weights)
        state(d)     d's own dict, kept between evaluations (the stack's cache,
                     under (obj.name_full, d.uid)); forgotten on undo, reload and edits
        memo(d, compute, what)   compute() once in this evaluation, per deformer and `what`
    """
    __slots__ = ("obj", "cache", "inputs", "_depsgraph", "_memo")

    def __init__(self, obj):
        self.obj = obj
        self.cache = cache.of(obj)
        self.inputs = self.cache.inputs
        self._depsgraph = _current[0]
        self._memo = {}

    @property
    def depsgraph(self):
        if self._depsgraph is None:  # (finding the context's costs: only when read)
            self._depsgraph = depsgraph()
        return self._depsgraph

    def evaluated(self, id_data):
        return id_data.evaluated_get(self.depsgraph)

    def state(self, deformer):
        return self.cache.of(deformer)

    def memo(self, deformer, compute, what="state"):
        key = (deformer.uid, what)
        value = self._memo.get(key, _MISSING)
        if value is _MISSING:
            value = self._memo[key] = compute()
        return value
