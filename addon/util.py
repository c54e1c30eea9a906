"""Small helpers every part of the add-on shares: the settings' update callback,
progress for long operators, shape-key F-curve paths, matrices as numpy arrays."""
from itertools import chain

import bpy
import numpy as np


def tag(self, context):
    """update= callback of every deformer setting: re-evaluate the object carrying it."""
    from .stack import handlers  # handlers imports the kinds, which import their settings
    handlers.request(self.id_data)


class Progress:
    """The window manager's progress bar (when there is a window) and console
    lines, at most `lines` of them (None: one per step, 0: none):
        with Progress(context, total, "what") as progress:
            progress.update(done)"""

    def __init__(self, context, total, what, lines=None):
        self.wm = context.window_manager if context.window is not None else None
        self.total, self.what = max(int(total), 1), what
        self.lines = self.total if lines is None else lines
        self._line = -1
        if self.wm is not None:
            self.wm.progress_begin(0, self.total)

    def update(self, done, detail=""):
        if self.wm is not None:
            self.wm.progress_update(done)
        line = done * self.lines // self.total
        if self.lines and line != self._line:
            self._line = line
            print("marionette: %s %d/%d%s" % (self.what, done, self.total, " " + detail if detail else ""), flush=True)

    def end(self):
        if self.wm is not None:
            self.wm.progress_end()
            self.wm = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.end()


def value_path(block):
    """The F-curve data path of a shape key's value, on its Key."""
    return 'key_blocks["%s"].value' % bpy.utils.escape_identifier(block.name)


def matrix_rows(matrix):
    """A mathutils Matrix as a float64 array of its rows. For a 4x4 (Blender 3.4,
    timeit's best of 9 on an idle machine) reading its floats in one pass takes
    1.9 us, np.array of its rows' slices 2.1 us (a tie within this machine's
    noise) and np.array(matrix), which walks it as a sequence of Vectors, 12 us."""
    rows = len(matrix)
    return np.fromiter(chain.from_iterable(matrix), dtype=np.float64, count=rows * len(matrix[0])).reshape(rows, -1)


def submodules_registrar(package, names):
    """register() and unregister() for a package whose submodules (names, in order) each
    register themselves: imported and registered in order, unregistered in reverse, and a
    failure part-way unregisters what did register (nothing is left half-registered)."""
    import importlib
    registered = []

    def unregister():
        while registered:
            registered.pop().unregister()

    def register():
        try:
            for name in names:
                module = importlib.import_module("." + name, package)
                module.register()
                registered.append(module)
        except Exception:
            unregister()
            raise
    return register, unregister

