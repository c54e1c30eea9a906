"""addon/util.py, the helpers the add-on's parts share, against Blender's own answers."""
import types

import bpy
import numpy as np
from mathutils import Euler, Matrix, Vector


def test_matrix_rows_is_the_matrix_row_by_row():
    from marionette.util import matrix_rows
    m = Matrix.LocRotScale(Vector((0.4, -0.3, 2.0)), Euler((0.2, -1.1, 0.3)).to_quaternion(), Vector((1.5, 0.5, 2)))
    for matrix in (m, m.to_3x3(), Matrix(((1, 2, 3), (4, 5, 6)))):
        got = matrix_rows(matrix)
        assert got.dtype == np.float64 and got.shape == (len(matrix), len(matrix[0]))
        assert all(got[i, j] == matrix[i][j] for i in range(len(matrix)) for j in range(len(matrix[0])))


def test_value_path_is_the_path_blender_keys():
    from marionette.util import value_path
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.mesh.primitive_cube_add()
    obj = bpy.context.active_object
    obj.shape_key_add(name="Basis")
    for name in ("smile", 'say "ah"', "back\\slash"):
        block = obj.shape_key_add(name=name)
        block.keyframe_insert("value", frame=1)
        action = obj.data.shape_keys.animation_data.action
        assert action.fcurves.find(value_path(block)) is not None, name
        assert obj.data.shape_keys.path_resolve(value_path(block)) == block.value


def test_progress_lines_and_end(capsys):
    from marionette.util import Progress
    headless = types.SimpleNamespace(window=None, window_manager=None)
    with Progress(headless, 100, "binding", lines=10) as p:
        for done in range(0, 101, 7):
            p.update(done)
    lines = capsys.readouterr().out.splitlines()
    # One line per tenth first reached: at 0, 14, 21, 35, 42, 56, 63, 70, 84 and 91.
    assert lines == ["marionette: binding %d/100" % d for d in (0, 14, 21, 35, 42, 56, 63, 70, 84, 91)]
    with Progress(headless, 3, "solve frame") as p:
        for done in (1, 2, 3):
            p.update(done, "read")
    assert capsys.readouterr().out.splitlines() == ["marionette: solve frame %d/3 read" % d for d in (1, 2, 3)]
    with Progress(headless, 5, "quiet", lines=0) as p:
        p.update(5)
    assert capsys.readouterr().out == ""
