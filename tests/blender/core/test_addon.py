"""The add-on enables cleanly, exposes its native module, and refuses to
half-register when the module is missing or built for another Python."""
import os
import shutil
import subprocess
import sys

import addon_utils
import bpy


def test_enabled_with_native_version(native):
    import marionette
    assert addon_utils.check("marionette")[1]
    assert marionette.native is native
    assert isinstance(native.__version__, str) and native.__version__.count(".") == 2
    assert tuple(native.__python_version__) == tuple(sys.version_info[:2])
    assert issubclass(native.InvalidInput, ValueError)


def test_panel_registered():
    assert hasattr(bpy.types, "MARIONETTE_PT_main")


def _enable_in_subprocess(tmp_path, mutate):
    """Copy the installed add-on into a scratch user-scripts dir, break it, enable it."""
    import marionette
    src = os.path.dirname(marionette.__file__)
    dst = tmp_path / "addons" / "marionette"
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns("__pycache__"))
    mutate(dst)
    probe = ("import addon_utils, bpy, sys\n"
             "addon_utils.enable('marionette', default_set=True)\n"
             "enabled = addon_utils.check('marionette')[1]\n"
             "print('PROBE enabled=%s panel=%s' % (enabled, hasattr(bpy.types, 'MARIONETTE_PT_main')))\n")
    env = dict(os.environ, BLENDER_USER_SCRIPTS=str(tmp_path))
    out = subprocess.run([bpy.app.binary_path, "-b", "--factory-startup", "--python-expr", probe],
                         env=env, capture_output=True, text=True, timeout=120)
    return out.stdout + out.stderr


def _remove_native(dst):
    for name in os.listdir(dst):
        if name.startswith("native") and name.endswith(".so"):
            os.remove(dst / name)


def _rename_native_to_other_python(dst):
    for name in os.listdir(dst):
        if name.startswith("native") and name.endswith(".so"):
            os.rename(dst / name, dst / "native.cpython-39-x86_64-linux-gnu.so")


def test_missing_native_reports_what_to_run(tmp_path):
    log = _enable_in_subprocess(tmp_path, _remove_native)
    assert "PROBE enabled=False panel=False" in log
    assert "compiled module marionette.native is missing" in log and "make install" in log


def test_native_for_other_python_reports_it(tmp_path):
    log = _enable_in_subprocess(tmp_path, _rename_native_to_other_python)
    assert "PROBE enabled=False panel=False" in log
    assert "not built for this Blender's Python" in log and "make install" in log
