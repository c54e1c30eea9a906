# Prints Blender's user add-ons folder (it honours BLENDER_USER_SCRIPTS).
# Run as: blender -b --factory-startup --python-exit-code 1 --python scripts/addon-dir.py
import bpy

print("MARIONETTE_ADDON_DIR=" + bpy.utils.user_resource('SCRIPTS', path="addons"))
