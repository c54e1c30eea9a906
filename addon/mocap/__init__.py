"""Motion capture: BVH and ASF/AMC import and export, retargeting and keyframe reduction."""
from ..util import submodules_registrar

# Submodules in registration order, each with register()/unregister(). ui comes first:
# the other parts hang their sub-panels under its Mocap panel.
_submodule_names = ("ui", "bvh_import", "bvh_export", "contacts", "bone_map", "retarget", "keyframe_reduce")
register, unregister = submodules_registrar(__name__, _submodule_names)
