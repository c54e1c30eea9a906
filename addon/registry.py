"""Which objects carry Marionette data, known without scanning the scene on
every update.

Testing every object of a scene from Python costs ~0.35 us an object (1.7 ms
an update at 5000 objects, measured), paid on every edit of anything. A
Registry scans bpy.data.objects once (after load, undo, redo or enabling the
add-on) and then learns new members from the depsgraph's updates: an object
gains Marionette data only through property edits, which tag it, so it is in
the updates of the evaluation that follows (created, duplicated, appended or
renamed alike); operators also note the objects they edit. Members are
re-tested whenever they are asked for, so removed, renamed or emptied ones
drop out.
"""
import bpy


class Registry:
    def __init__(self, test):
        self.test = test   # obj -> bool: whether obj carries the data
        self.names = None  # None: scan on the next use

    def forget(self):
        """Everything may have changed (a file was loaded, undo): scan again."""
        self.names = None

    def note(self, obj):
        if self.names is not None and obj is not None and self.test(obj):
            self.names.add(obj.name)

    def learn(self, objects):
        """Take in objects (the originals a depsgraph updated: see updated_objects)."""
        if self.names is None:
            return
        for obj in objects:
            self.note(obj)

    def members(self, scene):
        """The scene's objects that carry the data."""
        if self.names is None:
            self.names = {o.name for o in bpy.data.objects if self.test(o)}
        objects, found = scene.objects, []
        for name in tuple(self.names):
            obj = bpy.data.objects.get(name)
            if obj is None or not self.test(obj):
                self.names.discard(name)
            elif name in objects:
                found.append(obj)
        return found


def updated(depsgraph):
    """(original objects, original meshes whose geometry changed) of depsgraph's
    updates, in one pass: each walk of depsgraph.updates visits every ID
    the depsgraph holds (~0.1 ms at 5000 objects)."""
    objects, meshes = [], []
    for u in depsgraph.updates:
        id = u.id
        if isinstance(id, bpy.types.Object):
            objects.append(id.original)
        elif isinstance(id, bpy.types.Mesh) and u.is_updated_geometry:
            meshes.append(id.original)
    return objects, meshes
