"""Motion capture: BVH and ASF/AMC import and export, retargeting and keyframe reduction."""
import importlib

# Submodules in registration order, each with register()/unregister(). ui comes first:
# the other parts hang their sub-panels under its Mocap panel.
_submodule_names = ("ui", "bvh_import", "bvh_export", "contacts", "bone_map", "retarget", "keyframe_reduce")
_registered = []


def register():
    for name in _submodule_names:
        module = importlib.import_module("." + name, __name__)
        module.register()
        _registered.append(module)


def unregister():
    while _registered:
        _registered.pop().unregister()
