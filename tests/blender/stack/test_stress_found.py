"""Regressions for what the stress harness (tests/stress/) found, one test each, with the
shrunk sequence that found it."""
import bpy
import numpy as np

from conftest import evaluated_positions
from stack_testing import bent_ffd


def test_file_append_leaves_no_holder_in_the_scene(open_fixture, tmp_path):
    """stress: append_to_new_file, then link_mesh found "Marionette output Body" in the
    scene: File > Append puts the loose objects it brings into the scene, the holder too."""
    obj, lat = bent_ffd(open_fixture)
    shown, name = evaluated_positions(obj), obj.name
    path = str(tmp_path / "library.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path, copy=True)
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.ops.wm.append(directory=path + "/Object/", filename=name)
    appended = bpy.data.objects[name]
    got = evaluated_positions(appended)
    from marionette.stack import output
    assert [o.name for o in bpy.context.scene.objects if o.name.startswith(output.HOLDER_PREFIX)] == []
    assert np.array_equal(got, shown)
    assert appended.modifiers[output.MODIFIER].show_viewport  # the appended stack still shows
