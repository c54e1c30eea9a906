"""Registers the blendshape settings, operators and panel (after the main panel)."""
import bpy
from bpy.app.handlers import persistent
from bpy.props import IntProperty

from . import kind, lipsync, operators, pca, settings, ui

classes = operators.classes + pca.classes + lipsync.classes + ui.classes


@persistent
def _release_pins(scene, depsgraph=None):
    kind.release_pins(scene)


def register():
    settings.register()
    if _release_pins not in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.append(_release_pins)
    bpy.types.Scene.marionette_lipsync_index = IntProperty(name="Active Viseme", default=0)
    for cls in classes:
        bpy.utils.register_class(cls)


def unregister():
    if _release_pins in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.remove(_release_pins)
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
    del bpy.types.Scene.marionette_lipsync_index
    settings.unregister()
