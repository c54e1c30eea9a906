"""Which objects carry Marionette data, known without scanning the scene on
every update.

Testing every object of a scene from Python costs ~0.35 us an object (1.7 ms
an update at 5000 objects, measured), paid on every edit of anything. A
Registry scans bpy.data.objects once (after load, undo, redo or enabling the
add-on) and then learns new members from the depsgraph's updates: an object
gains Marionette data only through property edits, which tag it, so it is in
the updates of the evaluation that follows (created, duplicated, appended or
renamed alike); operators also note the objects they edit. Members are
known by name_full and found by (name, library), so a linked object sharing a
local one's name is a member of its own. They are re-tested whenever they are
asked for, so removed, renamed or emptied ones drop out, and their parts drop
their caches then (Registry.dropped), not only at the next undo or reload.
"""
import bpy


def key(obj):
    """obj's key in bpy.data.objects: (name, library filepath or None). A name alone
    is ambiguous (a linked object may share a local object's name); an object
    reference can dangle after undo or reload."""
    lib = obj.library
    return obj.name, lib.filepath if lib is not None else None


def in_scene(obj, scene):
    """Whether obj is in scene. (`obj.name in scene.objects` finds an object by name,
    any of those sharing it, and walks the scene's objects through RNA: ~1 ms at
    5000 objects; obj's collections are a C-side search, ~0.3 ms there.)"""
    master = scene.collection
    for c in obj.users_collection:
        if c == master or c in master.children_recursive:
            return True
    return False


class Registry:
    def __init__(self, test, dropped=None):
        self.test = test        # obj -> bool: whether obj carries the data
        self.dropped = dropped  # name_full -> None: a member was found gone (deleted,
        #                         renamed or emptied); its caches can go
        self.keys = None        # {name_full: key(obj)} of the members; None: scan on the next use

    def forget(self):
        """Everything may have changed (a file was loaded, undo): scan again."""
        self.keys = None

    def note(self, obj):
        if self.keys is not None and obj is not None and self.test(obj):
            self.keys[obj.name_full] = key(obj)

    def learn(self, objects):
        """Take in objects (the originals a depsgraph updated: see updated_objects)."""
        if self.keys is None:
            return
        for obj in objects:
            self.note(obj)

    def members(self, scene):
        """The scene's objects that carry the data."""
        if self.keys is None:
            self.keys = {o.name_full: key(o) for o in bpy.data.objects if self.test(o)}
        found, gone = [], None
        for name_full, k in self.keys.items():
            obj = bpy.data.objects.get(k)
            if obj is None or not self.test(obj):
                gone = gone or []
                gone.append(name_full)
            elif in_scene(obj, scene):
                found.append(obj)
        for name_full in gone or ():
            del self.keys[name_full]
            if self.dropped is not None:
                self.dropped(name_full)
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
