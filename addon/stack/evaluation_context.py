"""Which depsgraph the stack reads animated data from while it evaluates."""
import bpy

_current = [None]  # the depsgraph a handler is running for, if any


def depsgraph():
    """The handler's depsgraph (a render has its own), else the context's."""
    return _current[0] or bpy.context.evaluated_depsgraph_get()


def evaluated(id_data):
    """id_data as the current depsgraph sees it: animated transforms and values.

    A render evaluates its own depsgraph and never flushes back to the
    original data, so anything animated must be read from here."""
    return id_data.evaluated_get(depsgraph())


class using:
    """with using(depsgraph): ... -- evaluate against that depsgraph."""

    def __init__(self, depsgraph):
        self.depsgraph = depsgraph

    def __enter__(self):
        self.previous, _current[0] = _current[0], self.depsgraph

    def __exit__(self, *exc):
        _current[0] = self.previous
