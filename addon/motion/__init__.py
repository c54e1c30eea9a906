"""Motion editing (issue 14): time warping, blending and layering of actions, each into a new action."""
import importlib

# Submodules in registration order, each with register()/unregister().
_submodule_names = ("ui", "time_warp", "blend", "layer", "transition")
_registered = []


def register():
    for name in _submodule_names:
        module = importlib.import_module("." + name, __name__)
        module.register()
        _registered.append(module)


def unregister():
    while _registered:
        _registered.pop().unregister()
