"""bpy.app.handlers entries added and removed once each: enabling the add-on
again (or reloading scripts) must not run a handler twice."""
import bpy


def live(on_depsgraph_update, on_frame_change, on_load):
    """The pairs that keep evaluated results live: depsgraph updates, frame
    changes, and load / undo / redo (after which anything may have changed)."""
    handlers = bpy.app.handlers
    return ((handlers.depsgraph_update_post, on_depsgraph_update),
            (handlers.frame_change_post, on_frame_change),
            (handlers.load_post, on_load),
            (handlers.undo_post, on_load),
            (handlers.redo_post, on_load))


def add(pairs):
    """pairs: ((bpy.app.handlers.<list>, function), ...)"""
    for handler_list, fn in pairs:
        if fn not in handler_list:
            handler_list.append(fn)


def remove(pairs):
    for handler_list, fn in pairs:
        if fn in handler_list:
            handler_list.remove(fn)
