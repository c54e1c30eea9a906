"""The registry of deformer kinds that plug into the stack.

A kind is one class per capability (FFD, spline cage, skinning, blendshape).
The stack knows nothing about any of them beyond this interface:

    id, label, icon        enum identifier and UI text
    add_operator           bl_idname of the operator that adds one (for the Add menu)
    control_types          Blender object types its control object may have
    settings_attr          name of its settings PointerProperty on a deformer
    Settings               its bpy.types.PropertyGroup (registered before the stack)
    nested_settings        PropertyGroups that Settings holds, registered before it
    check(obj, d)          an error message when it cannot evaluate, else None
    signature(ctx, d)      a hashable that changes whenever its result would
    reads(obj, d)          the objects its result depends on (its armature, lattice, cage):
                           the dispatcher runs whatever writes them (IK) first (addon/dispatch.py)
    deform(ctx, d, P, out) write deformed positions of P (#V by 3 float32) into out
    draw(layout, d)        its settings in the stack panel
    removed(obj, d)        d is leaving the stack (removed or applied): drop what it stored on obj
    prepare(obj, d, graph, time)  before Blender evaluates graph (at `time`, or None for an update
                           at the same frame): make what d reads from graph what that evaluation
                           will give, so the stack evaluates first; False when it can't tell
    apply_problem          why deformer_apply can't apply this kind, or "" when it can

ctx is the evaluation's EvaluationContext (evaluation_context.py): ctx.obj, the
depsgraph to read animated data from, ctx.inputs (rest, shape keys, weights),
ctx.memo(d, compute, what) for what the signature reads and the deform reuses
in the same evaluation, and ctx.state(d), d's dict kept between evaluations.
A kind keeps nothing of its own: whatever it derives (influences, bindings,
deltas) goes in ctx.state(d), which the stack's cache (cache.py) files under
(obj.name_full, d.uid) and forgets on undo, reload, Edit Mode exits, rest
changes and removal of d. A deformer's uid is its identity: hidden, set when
it is added, kept by undo, save, append and object duplicates, renewed when
missing or taken in its stack. Its name is the user's, unique in its stack,
and never a key.
"""
import importlib

# Kind modules in the order they appear in the "Add Deformer" menu.
_KIND_MODULES = ("..ffd.kind", "..skin.kind", "..cage.kind", "..blendshape.kind",)

_kinds = {}


def load():
    """Import every kind module once; returns {id: kind}."""
    if not _kinds:
        for name in _KIND_MODULES:
            kind = importlib.import_module(name, __package__).KIND
            _kinds[kind.id] = kind
    return _kinds


def get(kind_id):
    return load()[kind_id]


def can_prepare(kind):
    """True when the kind implements prepare() (the base class always declines)."""
    return type(kind).prepare is not DeformerKind.prepare


def enum_items():
    return [(k.id, k.label, k.label + " deformer", k.icon, i) for i, k in enumerate(load().values())]


class DeformerKind:
    """Defaults shared by the kinds; subclasses override what they need."""
    id = ""
    label = ""
    icon = 'MODIFIER'
    add_operator = ""
    control_types = ()
    settings_attr = ""
    Settings = None
    nested_settings = ()
    apply_problem = ""

    def settings(self, deformer):
        return getattr(deformer, self.settings_attr)

    def check(self, obj, deformer):
        control = deformer.control
        if control is None:
            return "%s: its control object was deleted or never set" % deformer.name
        if self.control_types and control.type not in self.control_types:
            return "%s: control object %s is a %s, not a %s" % (
                deformer.name, control.name, control.type.lower(), " or ".join(t.lower() for t in self.control_types))
        return None

    def signature(self, ctx, deformer):
        return ()

    def reads(self, obj, deformer):
        """The objects d reads; by default its control object."""
        return () if deformer.control is None else (deformer.control,)

    def deform(self, ctx, deformer, positions, out):
        raise NotImplementedError

    def draw(self, layout, deformer):
        pass

    def removed(self, obj, deformer):
        pass

    def prepare(self, obj, deformer, graph, time):
        return False  # the stack evaluates after Blender, as usual
