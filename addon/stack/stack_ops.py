"""Stack edits shared by every kind's add operator and the stack operators."""
from . import evaluate, handlers, kinds, output


def unique_name(obj, base, exclude=None):
    """base, or base.001, .002... when another deformer of obj's stack (not `exclude`) has it."""
    names = {d.name for d in obj.marionette.deformers if exclude is None or d != exclude}
    if base not in names:
        return base
    i = 1
    while "%s.%03d" % (base, i) in names:
        i += 1
    return "%s.%03d" % (base, i)


def active_deformer(obj, kind):
    """obj's active deformer when it is of `kind` (its kind's operators act on it), else None."""
    if obj is None or obj.type != 'MESH':
        return None
    stack = obj.marionette
    if 0 <= stack.active_index < len(stack.deformers) and stack.deformers[stack.active_index].kind == kind:
        return stack.deformers[stack.active_index]
    return None


def add_deformer(obj, kind, name, control=None):
    """Append a deformer of `kind` to obj's stack and make it active."""
    stack = obj.marionette
    if len(stack.deformers) == 0:
        evaluate.forget(obj)  # whatever an object of this name kept before is not this stack's
    uid = evaluate.new_uid(stack)
    d = stack.deformers.add()
    d.uid = uid  # (first: the name's update below may evaluate the stack)
    d.kind = kind
    d.name = unique_name(obj, name, exclude=d)
    d.control = control
    stack.active_index = len(stack.deformers) - 1
    output.modifier(obj)  # the output path exists from the first deformer on
    handlers.stacks.note(obj)
    return d


def remove_deformer(obj, index):
    stack = obj.marionette
    d = stack.deformers[index]
    kinds.get(d.kind).removed(obj, d)
    evaluate.forget(obj, d)
    stack.deformers.remove(index)
    stack.active_index = min(stack.active_index, max(len(stack.deformers) - 1, 0))
    if len(stack.deformers) == 0:
        output.remove(obj)
        evaluate.forget(obj)
