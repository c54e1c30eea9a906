"""How evaluated positions reach Blender: the output path.

Measured here (Blender 3.4.1, 2 cores, a grid, median ms from a write to the
evaluated mesh being ready; bench/bench_output.py repeats it):

    path                                           10k     100k     1M
    vertices.foreach_set('co') f32 + update       0.66     5.6     423
    shape-key data foreach_set + update           1.09    10.9     628
    offset attribute + Geometry Nodes modifier    0.67     6.4     525
    Blender's Lattice modifier (reference)        1.06     9.8     237

Writing vertex coordinates is marginally cheapest, but it overwrites the
rest positions, so Edit Mode (and its undo steps) would edit the deformed
result; a shape key can't carry deformation below the user's own keys and is
twice as slow. We write one float-vector attribute, `marionette_offset`
(deformed minus input, per vertex), and a Geometry Nodes modifier "Marionette"
at the top of the modifier stack adds it to the position. So:
  - the rest mesh (vertex positions, shape keys, weights) is never written;
  - the order is shape keys -> Marionette deformers -> Blender's modifiers;
  - Edit Mode edits the rest shape (the modifier is hidden in Edit Mode);
  - with every deformer off the modifier is muted: the rest mesh, bit for bit;
  - the offsets are saved in the .blend, so a reopened file shows the same
    shape before any re-evaluation, and undo restores them with the mesh.
At 1M vertices every path pays Blender's copy of the whole original mesh on
re-evaluation, which Python cannot avoid; the attribute path stays within
1.3x of the fastest while keeping every guarantee above.
"""
import bpy
import numpy as np

ATTRIBUTE = "marionette_offset"
MODIFIER = "Marionette"
NODE_GROUP = "Marionette Output"


def node_group():
    """The shared node group: Set Position(offset = named attribute)."""
    group = bpy.data.node_groups.get(NODE_GROUP)
    if group is not None and group.bl_idname == 'GeometryNodeTree':
        return group
    group = bpy.data.node_groups.new(NODE_GROUP, 'GeometryNodeTree')
    group.inputs.new('NodeSocketGeometry', "Geometry")
    group.outputs.new('NodeSocketGeometry', "Geometry")
    nodes, links = group.nodes, group.links
    inp, out = nodes.new('NodeGroupInput'), nodes.new('NodeGroupOutput')
    offset = nodes.new('GeometryNodeInputNamedAttribute')
    offset.data_type = 'FLOAT_VECTOR'
    offset.inputs["Name"].default_value = ATTRIBUTE
    move = nodes.new('GeometryNodeSetPosition')
    links.new(inp.outputs[0], move.inputs["Geometry"])
    links.new(offset.outputs["Attribute"], move.inputs["Offset"])
    links.new(move.outputs[0], out.inputs[0])
    inp.location, offset.location, move.location, out.location = (-400, 0), (-400, -150), (-150, 0), (100, 0)
    group.use_fake_user = False
    return group


def modifier(obj, create=True):
    """The object's Marionette modifier, created first in the stack if asked."""
    mod = obj.modifiers.get(MODIFIER)
    if mod is not None and mod.type == 'NODES':
        return mod
    if not create:
        return None
    mod = obj.modifiers.new(MODIFIER, 'NODES')
    mod.node_group = node_group()
    mod.show_in_editmode = False
    mod.show_expanded = False
    # Deformers come before Blender's own modifiers, as deform modifiers do.
    while obj.modifiers.find(mod.name) > 0:
        with bpy.context.temp_override(object=obj):
            bpy.ops.object.modifier_move_up(modifier=mod.name)
    return mod


def offsets_attribute(mesh, create=True):
    attr = mesh.attributes.get(ATTRIBUTE)
    if attr is not None and (attr.data_type != 'FLOAT_VECTOR' or attr.domain != 'POINT'):
        mesh.attributes.remove(attr)
        attr = None
    if attr is None and create:
        attr = mesh.attributes.new(ATTRIBUTE, 'FLOAT_VECTOR', 'POINT')
    return attr


def write(obj, offsets):
    """Show positions = input + offsets (#V by 3 float32) on obj."""
    mod = modifier(obj)
    attr = offsets_attribute(obj.data)
    attr.data.foreach_set("vector", offsets.reshape(-1))
    if not (mod.show_viewport and mod.show_render):
        mod.show_viewport = mod.show_render = True
    obj.data.update_tag()


def mute(obj):
    """Show the input unchanged: the rest mesh bit for bit."""
    mod = modifier(obj, create=False)
    if mod is not None and (mod.show_viewport or mod.show_render):
        mod.show_viewport = mod.show_render = False


def remove(obj):
    """Take the output path off obj entirely (its last deformer is gone)."""
    mod = modifier(obj, create=False)
    if mod is not None:
        obj.modifiers.remove(mod)
    attr = offsets_attribute(obj.data, create=False)
    if attr is not None:
        obj.data.attributes.remove(attr)
    obj.data.update_tag()


def read(obj):
    """The stored offsets (#V by 3 float32), zeros when there are none."""
    n = len(obj.data.vertices)
    out = np.zeros((n, 3), dtype=np.float32)
    attr = offsets_attribute(obj.data, create=False)
    if attr is not None:
        attr.data.foreach_get("vector", out.reshape(-1))
    return out
