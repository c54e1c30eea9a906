"""Finds and checks marionette.native, the compiled module, at enable time.

A module built for another Python, or none at all, is reported with the
command to run instead of a bare ImportError deep inside a later operator.
"""
import glob
import importlib
import os
import sys

BUILD_HINT = "run `make install` in the Marionette source folder (it builds for Blender's Python)"


class NativeModuleError(RuntimeError):
    pass


def _expected_suffix():
    import importlib.machinery
    return importlib.machinery.EXTENSION_SUFFIXES[0]


def load():
    """Import and return marionette.native, or raise NativeModuleError saying what to do."""
    package = __name__.rpartition(".")[0]
    here = os.path.dirname(os.path.abspath(__file__))
    python = "%d.%d" % sys.version_info[:2]
    try:
        native = importlib.import_module(package + ".native")
    except ImportError as ex:
        found = sorted(os.path.basename(p) for p in glob.glob(os.path.join(here, "native*.so")))
        if found:
            raise NativeModuleError(
                "Marionette: the compiled module in %s (%s) was not built for this Blender's "
                "Python %s (it needs native%s): %s. Detail: %s"
                % (here, ", ".join(found), python, _expected_suffix(), BUILD_HINT, ex)) from None
        raise NativeModuleError(
            "Marionette: the compiled module marionette.native is missing from %s: %s."
            % (here, BUILD_HINT)) from None
    built_for = tuple(getattr(native, "__python_version__", ()))
    if built_for != tuple(sys.version_info[:2]):
        raise NativeModuleError(
            "Marionette: marionette.native was built for Python %s but Blender runs Python %s: %s."
            % (".".join(map(str, built_for)) or "?", python, BUILD_HINT))
    return native
