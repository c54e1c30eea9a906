"""The one cache of every stack's derived data, owned by the stack.

Everything Marionette keeps between evaluations (the mesh inputs, the last
signature and result, and each deformer's state: skin influences, cage
bindings, shape-key deltas...) lives here, under the object's name_full and
each deformer's uid (properties.MarionetteDeformer.uid), never under a
deformer's name: names are the user's to change, and two deformers of one
name, an object and its duplicate (which copies the uids), or a local and an
appended object never read each other's state.

An entry also holds its object's address: an object renamed away (its entry
is dropped when it is next seen under its new name) and another one renamed
to the freed name never share an entry. forget() drops it all: undo, reload,
Edit Mode exits and stack edits call it, as before; forget_name() drops the
entry of an object the stacks' registry found deleted.
"""
from . import inputs

_objects = {}  # object name_full -> StackCache
_names = {}    # object address -> the name_full its entry is under


class StackCache:
    """What one object's stack keeps between evaluations."""
    __slots__ = ("owner", "inputs", "signature", "result", "buffers", "deformers", "shared")

    def __init__(self, owner):
        self.owner = owner
        self.inputs = inputs.MeshInputs()
        self.signature = None  # the signature of the last evaluation
        self.result = None     # the last evaluated positions (#V by 3 float32)
        self.buffers = {}      # what -> an array reused by every evaluation
        self.deformers = {}    # deformer uid -> {what: value}, each kind's own state
        self.shared = {}       # what -> a value made from obj's own data that deformers and
        #                        operators alike reuse (the shape keys' sparse deltas)

    def of(self, deformer):
        """deformer's own state: a dict its kind fills as it likes."""
        state = self.deformers.get(deformer.uid)
        if state is None:
            state = self.deformers[deformer.uid] = {}
        return state


def of(obj):
    """obj's StackCache, made on first sight (or after its object was renamed)."""
    name = obj.name_full
    entry = _objects.get(name)
    owner = obj.as_pointer()
    if entry is not None and entry.owner == owner:
        return entry
    old = _names.get(owner)
    if old is not None and old != name and _objects.get(old) is not None and _objects[old].owner == owner:
        del _objects[old]  # obj was renamed: its state under the old name is nobody's now
    entry = _objects[name] = StackCache(owner)
    _names[owner] = name
    return entry


def deformer(obj, d):
    """d's own state dict in obj's stack."""
    return of(obj).of(d)


def peek(obj):
    """obj's StackCache if it has one, without making it."""
    entry = _objects.get(obj.name_full)
    return entry if entry is not None and entry.owner == obj.as_pointer() else None


def forget(obj=None, deformer=None):
    """Drop the cache of every object, of obj, or of one deformer of obj."""
    if obj is None:
        _objects.clear()
        _names.clear()
        return
    entry = peek(obj)
    if entry is None:
        return
    if deformer is not None:
        entry.deformers.pop(deformer.uid, None)
        entry.signature = None
        return
    del _objects[obj.name_full]
    _names.pop(entry.owner, None)


def forget_name(name_full):
    """Drop the cache under name_full: its object was deleted, renamed or emptied
    (registry.Registry.dropped), so nothing would reach it until undo or reload."""
    entry = _objects.pop(name_full, None)
    if entry is not None and _names.get(entry.owner) == name_full:
        del _names[entry.owner]
