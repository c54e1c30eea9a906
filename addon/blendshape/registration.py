"""Registers the blendshape settings, operators and panel (after the main panel)."""
import bpy
from bpy.props import IntProperty

from . import lipsync, operators, pca, settings, ui

classes = operators.classes + pca.classes + lipsync.classes + ui.classes


def register():
    settings.register()
    bpy.types.Scene.marionette_lipsync_index = IntProperty(name="Active Viseme", default=0)
    for cls in classes:
        bpy.utils.register_class(cls)


def unregister():
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
    del bpy.types.Scene.marionette_lipsync_index
    settings.unregister()
