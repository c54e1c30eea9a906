"""File > Import: BVH and Acclaim ASF/AMC takes as an armature with one action.

The native reader parses the whole file first; only a take that parsed is built
(take_armature.armature_from_take), so a bad file reports the reader's error, which names
the line, and creates nothing.
"""
import glob
import os

import bpy
from bpy.props import EnumProperty, FloatProperty, IntProperty, StringProperty
from bpy_extras.io_utils import ImportHelper

from .. import native
from . import take_armature


def _import(operator, context, read, name):
    """Read with `read()` (a take dict), then build; report and cancel on any error."""
    try:
        take = read()
    except (ValueError, RuntimeError, OSError) as ex:
        operator.report({'ERROR'}, str(ex))
        return {'CANCELLED'}
    if take['frame_time'] <= 0 and take['motion'].shape[0] > 1:
        operator.report({'WARNING'}, "%s: no Frame Time, keyed at the scene's frame rate" % name)
    try:
        obj = take_armature.armature_from_take(
            context, take, name, scale=operator.scale, frame_start=operator.frame_start,
            rotation_mode=operator.rotation_mode, use_fps=operator.use_fps)
    except Exception as ex:  # the builder has removed what it made
        operator.report({'ERROR'}, "%s: %s" % (name, ex))
        return {'CANCELLED'}
    action = obj.animation_data.action if obj.animation_data else None
    keys = int(action.frame_range[1] - action.frame_range[0]) + 1 if action else 0
    operator.report({'INFO'}, "Imported %s: %d bones, %d frames keyed from %d"
                    % (obj.name, len(obj.data.bones), keys, take['motion'].shape[0]))
    return {'FINISHED'}


class _TakeOptions:
    scale: FloatProperty(name="Scale", default=1.0, min=1e-6, soft_max=100.0,
                         description="Multiply the file's lengths (offsets and positions) by this")
    frame_start: IntProperty(name="Start Frame", default=1, description="The scene frame of the take's first frame")
    rotation_mode: EnumProperty(name="Rotation", items=take_armature.ROTATION_MODES, default='QUATERNION',
                                description="The pose bones' rotation mode and keys")
    use_fps: EnumProperty(name="Frame Rate", items=take_armature.USE_FPS, default='SCENE',
                          description="Resample the take at the scene's frame rate, or set the scene's from the file")

    @classmethod
    def poll(cls, context):
        return context.collection is not None


class MARIONETTE_OT_bvh_import(_TakeOptions, bpy.types.Operator, ImportHelper):
    """Import a BVH motion capture file as an armature with one action (native reader)"""
    bl_idname = "marionette.bvh_import"
    bl_label = "Import BVH"
    bl_options = {'REGISTER', 'UNDO'}

    filename_ext = ".bvh"
    filter_glob: StringProperty(default="*.bvh", options={'HIDDEN'})

    def execute(self, context):
        name = bpy.path.display_name_from_filepath(self.filepath)
        return _import(self, context, lambda: native.bvh_read(self.filepath), name)


def _skeleton_for(amc_path):
    """The ASF beside an AMC: NAME.asf, then SUBJECT.asf for CMU's SUBJECT_TRIAL.amc, then the
    folder's only .asf; None if none of these exists."""
    folder, stem = os.path.split(os.path.splitext(amc_path)[0])
    for candidate in (stem, stem.split('_')[0]):
        path = os.path.join(folder, candidate + ".asf")
        if os.path.isfile(path):
            return path
    found = glob.glob(os.path.join(glob.escape(folder), "*.asf"))
    return found[0] if len(found) == 1 else None


class MARIONETTE_OT_asf_import(_TakeOptions, bpy.types.Operator, ImportHelper):
    """Import an Acclaim skeleton (.asf) and its motion (.amc) as an armature with one action"""
    bl_idname = "marionette.asf_import"
    bl_label = "Import ASF/AMC"
    bl_options = {'REGISTER', 'UNDO'}

    filename_ext = ".asf"
    filter_glob: StringProperty(default="*.asf;*.amc", options={'HIDDEN'})
    amc_filepath: StringProperty(name="Motion (.amc)", subtype='FILE_PATH', default="",
                                 description="The AMC motion; empty: the skeleton alone")
    amc_fps: FloatProperty(name="AMC Frame Rate", default=120.0, min=1e-3, soft_max=1000.0,
                           description="Frames per second of the AMC, which does not say (CMU's: 120)")

    def execute(self, context):
        asf, amc = self.filepath, self.amc_filepath
        if asf.lower().endswith(".amc") and not amc:  # picked the motion in the file browser
            asf, amc = _skeleton_for(asf), asf
            if asf is None:
                self.report({'ERROR'}, "No .asf skeleton found beside %s: choose the .asf and set Motion" % amc)
                return {'CANCELLED'}
        name = bpy.path.display_name_from_filepath(amc or asf)
        return _import(self, context, lambda: native.asf_read(asf, amc or None, 1.0 / self.amc_fps), name)


def _menu_bvh(self, context):
    self.layout.operator(MARIONETTE_OT_bvh_import.bl_idname, text="Motion Capture (.bvh) [Marionette]")


def _menu_asf(self, context):
    self.layout.operator(MARIONETTE_OT_asf_import.bl_idname, text="Acclaim (.asf/.amc) [Marionette]")


classes = (MARIONETTE_OT_bvh_import, MARIONETTE_OT_asf_import)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.TOPBAR_MT_file_import.append(_menu_bvh)
    bpy.types.TOPBAR_MT_file_import.append(_menu_asf)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(_menu_asf)
    bpy.types.TOPBAR_MT_file_import.remove(_menu_bvh)
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
