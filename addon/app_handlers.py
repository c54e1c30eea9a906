"""bpy.app.handlers entries added and removed once each: enabling the add-on
again (or reloading scripts) must not run a handler twice."""


def add(pairs):
    """pairs: ((bpy.app.handlers.<list>, function), ...)"""
    for handler_list, fn in pairs:
        if fn not in handler_list:
            handler_list.append(fn)


def remove(pairs):
    for handler_list, fn in pairs:
        if fn in handler_list:
            handler_list.remove(fn)
