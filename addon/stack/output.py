"""How evaluated positions reach Blender: the output path.

Measured here (Blender 3.4.1, 2 cores, a grid, median ms from a write to the
evaluated mesh being ready; bench/bench_output.py repeats it; one run, the
rows in turn):

    path                                             10k     100k     1M
    vertices.foreach_set('co') f32 + update         0.86     7.9     498
    shape-key data foreach_set + update             1.18    14.3     354
    offset attribute on the mesh + Geometry Nodes   1.01     8.6     557
    Mesh Cache modifier reading a file we write     1.51    10.5     245
    positions held by a vertex-only mesh (chosen)   1.02     8.9     307
    Blender's Lattice modifier (reference)          1.43    12.4     327

Anything written into the deformed object's own mesh makes Blender copy that
whole mesh (edges, faces, UVs...) on the next evaluation, which at 1M costs
more than Blender's entire Lattice evaluation. So the result lives in a
second mesh, the *holder*: vertices only, no object in any collection,
referenced by a Geometry Nodes modifier "Marionette" at the top of the
deformed object's stack. Its node group samples the holder's vertex
positions by index and sets them as the positions. Writing the holder
re-copies only its 12 bytes per vertex, and the deformed object
re-evaluates through the depsgraph relation, the cheap path Blender's own
deform modifiers take. A Mesh Cache file is faster at 1M but slower below,
and lives outside the .blend (a file would not open with its shape without
the add-on).

The holder holds the result itself, not offsets to add: Set Position with an
Offset cost Blender 0.09-0.12 ms more at 10k and 0.5 ms more at 100k than
with a Position (both groups timed in one process; equal at 1M), and a Switch node
choosing between the two cost as much again. Only when the user moves the
modifier below another one, whose result it must keep, does it switch to a
second group that adds offsets. So:
  - the rest mesh (vertex positions, shape keys, weights) is never written;
  - the order is shape keys -> Marionette deformers -> Blender's modifiers;
  - Edit Mode edits the rest shape (the modifier is hidden in Edit Mode);
  - with every deformer off the modifier is muted: the rest mesh, bit for bit;
  - the holder is saved in the .blend, so a reopened file shows the same shape
    before any re-evaluation, and undo restores it with everything else;
  - objects sharing one mesh each get their own holder; a duplicated object
    (whose modifier still points at the original's holder) gets a new one.
"""
import bpy
import numpy as np

MODIFIER = "Marionette"
NODE_GROUP = "Marionette Output"                  # the holder holds the result
OFFSETS_GROUP = "Marionette Output (offsets)"     # it holds result - input
GROUP_KIND = "marionette_output"                  # on our groups: POSITIONS or OFFSETS
POSITIONS, OFFSETS = "positions", "offsets"
HOLDER_PREFIX = "Marionette output "


def node_group(kind=POSITIONS):
    """The shared node group: Set Position(position, or offset, = holder position at this index)."""
    name = NODE_GROUP if kind == POSITIONS else OFFSETS_GROUP
    group = bpy.data.node_groups.get(name)
    if group is not None and group.bl_idname == 'GeometryNodeTree' and group.get(GROUP_KIND) == kind:
        return group
    if group is not None:
        group.name = name + " (old)"  # an older version's group (files from before positions)
    group = bpy.data.node_groups.new(name, 'GeometryNodeTree')
    group[GROUP_KIND] = kind
    group.inputs.new('NodeSocketGeometry', "Geometry")
    group.inputs.new('NodeSocketObject', "Offsets" if kind == OFFSETS else "Positions")
    group.outputs.new('NodeSocketGeometry', "Geometry")
    nodes, links = group.nodes, group.links
    inp, out = nodes.new('NodeGroupInput'), nodes.new('NodeGroupOutput')
    info = nodes.new('GeometryNodeObjectInfo')
    info.transform_space = 'ORIGINAL'
    sample = nodes.new('GeometryNodeSampleIndex')
    sample.data_type, sample.domain = 'FLOAT_VECTOR', 'POINT'
    position, index = nodes.new('GeometryNodeInputPosition'), nodes.new('GeometryNodeInputIndex')
    move = nodes.new('GeometryNodeSetPosition')
    vector_in = next(s for s in sample.inputs if s.type == 'VECTOR')
    vector_out = next(s for s in sample.outputs if s.type == 'VECTOR')
    links.new(inp.outputs[1], info.inputs["Object"])
    links.new(info.outputs["Geometry"], sample.inputs["Geometry"])
    links.new(position.outputs[0], vector_in)
    links.new(index.outputs[0], sample.inputs["Index"])
    links.new(inp.outputs[0], move.inputs["Geometry"])
    links.new(vector_out, move.inputs["Offset" if kind == OFFSETS else "Position"])
    links.new(move.outputs[0], out.inputs[0])
    for node, x, y in ((inp, -600, 0), (info, -400, -150), (position, -400, -350), (index, -400, -450),
                       (sample, -200, -150), (move, 0, 0), (out, 200, 0)):
        node.location = (x, y)
    return group


def kind_for(obj):
    """POSITIONS while the Marionette modifier is first in obj's stack, or not
    made yet (it is made first): its input is then the stack's input, which
    the deformers read. OFFSETS once the user moved it below another one."""
    return POSITIONS if obj.modifiers.find(MODIFIER) <= 0 else OFFSETS


def modifier(obj, create=True):
    """The object's Marionette modifier, created first in the stack if asked."""
    return _modifier(obj, create)[0]


def _modifier(obj, create):
    """(obj's Marionette modifier or None, the kind of its node group)."""
    mod = obj.modifiers.get(MODIFIER)
    if mod is not None and mod.type == 'NODES':
        return mod, _fit(obj, mod)
    if not create:
        return None, None
    mod = obj.modifiers.new(MODIFIER, 'NODES')
    mod.node_group = node_group()
    # Muted until the first write: without a holder it would set every position to 0 (a
    # stack whose first evaluation gives nothing, all its deformers failing, never writes).
    mod.show_viewport = mod.show_render = False
    mod.show_in_editmode = False
    mod.show_expanded = False
    # Deformers come before Blender's own modifiers, as deform modifiers do.
    while obj.modifiers.find(mod.name) > 0:
        with bpy.context.temp_override(object=obj):
            bpy.ops.object.modifier_move_up(modifier=mod.name)
    return mod, POSITIONS


def _fit(obj, mod):
    """Give mod the node group its place in the stack needs (and upgrade older
    files: offsets in a mesh attribute, or a group of an older version);
    returns the group's kind. The holder stays; the next write refills it."""
    kind = kind_for(obj)
    group = mod.node_group
    if group is not None and group.get(GROUP_KIND) == kind:
        return kind
    held = mod.get(_socket(mod)) if group is not None and len(group.inputs) == 2 else None
    mod.node_group = node_group(kind)
    if held is not None:
        mod[_socket(mod)] = held
        mod.node_group = mod.node_group  # rebuild the depsgraph relations (see holder)
    old = obj.data.attributes.get("marionette_offset")
    if old is not None:
        obj.data.attributes.remove(old)
    return kind


def _socket(mod):
    return mod.node_group.inputs[1].identifier


def _out_of_collections(held):
    """File > Append puts the loose objects it brings into the scene, the holder among
    them (a stray vertex cloud, and a second user that would make holder() replace it);
    a holder is in no collection. (users > 1 first: users_collection walks them all.)"""
    if held is not None and held.users > 1 and held.library is None:
        for collection in held.users_collection:
            collection.objects.unlink(held)


def holder(obj, create=True, mod=None):
    """The vertex-only mesh object holding obj's result, made to fit obj
    (mod: obj's Marionette modifier, when the caller has it)."""
    mod = mod or modifier(obj, create=create)
    if mod is None:
        return None
    key = _socket(mod)
    held = mod.get(key)
    n = len(obj.data.vertices)
    _out_of_collections(held)
    if held is not None and held.users > 1:
        held = None  # a copied modifier still points at another object's holder
    if not create:
        return held
    if held is None or held.type != 'MESH':
        held = bpy.data.objects.new(HOLDER_PREFIX + obj.name, bpy.data.meshes.new(HOLDER_PREFIX + obj.name))
        mod[key] = held
        # An ID property write doesn't rebuild depsgraph relations; setting the
        # group through RNA does (the values of its inputs are kept).
        mod.node_group = mod.node_group
    if len(held.data.vertices) != n:
        old = held.data
        held.data = bpy.data.meshes.new(old.name)
        bpy.data.meshes.remove(old)
        held.data.vertices.add(n)
    return held


def write(obj, result, input):
    """Show result (#V by 3 float32) on obj; input: what the stack started from,
    the positions the Marionette modifier receives while it is first."""
    mod, kind = _modifier(obj, True)
    mesh = holder(obj, mod=mod).data
    if kind == OFFSETS:
        result = np.subtract(result, input)
    if mesh.library is None:
        if mesh.use_auto_texspace:
            # Blender would fit the holder's texture space (a serial min/max over every
            # vertex) on each write: ~1.1 ms CPU a frame at 100k (bench_playback), and
            # nothing ever renders the holder itself (the deformed mesh has its own).
            mesh.use_auto_texspace = False
        mesh.vertices.foreach_set("co", result.reshape(-1))
    else:
        _write_linked(mesh, result)
    if not (mod.show_viewport and mod.show_render):
        mod.show_viewport = mod.show_render = True
    mesh.update_tag()


def _write_linked(mesh, result):
    """Write a linked object's holder (from its library). foreach_set does nothing on
    linked data, while item by item it takes (~1 us a vertex, 10 ms at 10k): slower,
    but the linked object shows its own live result, not the one its library saved.
    (Linked data is never saved into the user's file, and the holder is derived.)"""
    for v, co in zip(mesh.vertices, result.tolist()):
        v.co = co


def mute(obj):
    """Show the input unchanged: the rest mesh bit for bit."""
    mod = modifier(obj, create=False)
    if mod is not None and mod.node_group is not None and len(mod.node_group.inputs) == 2:
        _out_of_collections(mod.get(_socket(mod)))  # (a baked object's appended holder)
    if mod is not None and (mod.show_viewport or mod.show_render):
        mod.show_viewport = mod.show_render = False


def remove(obj):
    """Take the output path off obj entirely (its last deformer is gone)."""
    held = holder(obj, create=False)
    mod = modifier(obj, create=False)
    if mod is not None:
        obj.modifiers.remove(mod)
    if held is not None and held.users == 0:
        mesh = held.data
        bpy.data.objects.remove(held)
        if mesh.users == 0:
            bpy.data.meshes.remove(mesh)
