"""The output path: what it costs Blender to show positions written from Python.

Times one write of new positions until the evaluated mesh is ready, for each
path addon/stack/output.py weighed, beside Blender's Lattice modifier (the cost
of a deformer Blender evaluates itself) as the baseline.
"""
import bpy
import numpy as np

import scenes
from timing import median_ms


def _setup(n):
    scenes.fresh()
    obj = scenes.grid(n)
    co = np.empty(len(obj.data.vertices) * 3, np.float32)
    obj.data.vertices.foreach_get("co", co)
    return obj, co


def vertex_coordinates(n):
    obj, co = _setup(n)
    step = [0]

    def once():
        step[0] += 1
        obj.data.vertices.foreach_set("co", co + np.float32(1e-3 * (step[0] % 5 + 1)))
        obj.data.update()
        scenes.evaluated_count(obj)
    return median_ms(once, repeat=9, warmup=2)


def shape_key(n):
    obj, co = _setup(n)
    obj.shape_key_add(name="Basis")
    key = obj.shape_key_add(name="Out")
    key.value = 1.0
    step = [0]

    def once():
        step[0] += 1
        key.data.foreach_set("co", co + np.float32(1e-3 * (step[0] % 5 + 1)))
        obj.data.shape_keys.update_tag()
        scenes.evaluated_count(obj)
    return median_ms(once, repeat=9, warmup=2)


def _attribute_group():
    """Set Position(offset = named attribute): the attribute path's node group."""
    group = bpy.data.node_groups.new("bench attribute offset", 'GeometryNodeTree')
    group.inputs.new('NodeSocketGeometry', "Geometry")
    group.outputs.new('NodeSocketGeometry', "Geometry")
    inp, out = group.nodes.new('NodeGroupInput'), group.nodes.new('NodeGroupOutput')
    named = group.nodes.new('GeometryNodeInputNamedAttribute')
    named.data_type = 'FLOAT_VECTOR'
    named.inputs["Name"].default_value = "offset"
    move = group.nodes.new('GeometryNodeSetPosition')
    group.links.new(inp.outputs[0], move.inputs["Geometry"])
    group.links.new(named.outputs["Attribute"], move.inputs["Offset"])
    group.links.new(move.outputs[0], out.inputs[0])
    return group


def offset_attribute(n):
    """Offsets in an attribute of the deformed mesh itself (session 1's choice)."""
    obj, co = _setup(n)
    attr = obj.data.attributes.new("offset", 'FLOAT_VECTOR', 'POINT')
    obj.modifiers.new("offset", 'NODES').node_group = _attribute_group()
    offsets = np.zeros(len(co), np.float32)
    step = [0]

    def once():
        step[0] += 1
        offsets[:] = 1e-3 * (step[0] % 5 + 1)
        attr.data.foreach_set("vector", offsets)
        obj.data.update_tag()
        scenes.evaluated_count(obj)
    return median_ms(once, repeat=9, warmup=2)


def mesh_cache_file(n):
    """Blender's Mesh Cache modifier reading a one-frame PC2 file written each
    time; a dummy object relation re-evaluates the mesh (tagging the object
    itself costs a full copy)."""
    import os
    import struct
    import tempfile
    obj, co = _setup(n)
    path = os.path.join(tempfile.mkdtemp(), "live.pc2")

    def write(values):
        with open(path, "wb") as f:
            f.write(struct.pack("<12siiffi", b"POINTCACHE2\0", 1, len(values) // 3, 0.0, 1.0, 1))
            values.tofile(f)
    write(co)
    mod = obj.modifiers.new("cache", 'MESH_CACHE')
    mod.cache_format, mod.filepath, mod.play_mode = 'PC2', path, 'CUSTOM'
    trigger = bpy.data.objects.new("trigger", None)
    group = bpy.data.node_groups.new("bench trigger", 'GeometryNodeTree')
    group.inputs.new('NodeSocketGeometry', "Geometry")
    group.outputs.new('NodeSocketGeometry', "Geometry")
    inp, out = group.nodes.new('NodeGroupInput'), group.nodes.new('NodeGroupOutput')
    group.nodes.new('GeometryNodeObjectInfo').inputs[0].default_value = trigger
    group.links.new(inp.outputs[0], out.inputs[0])
    obj.modifiers.new("trigger", 'NODES').node_group = group
    step = [0]

    def once():
        step[0] += 1
        write(co + np.float32(1e-3 * (step[0] % 5 + 1)))
        trigger.location.x = step[0] * 1e-6
        scenes.evaluated_count(obj)
    return median_ms(once, repeat=9, warmup=2)


def holder_mesh(n):
    from marionette.stack import output
    obj, co = _setup(n)
    rest = co.reshape(-1, 3)
    result = rest.copy()
    output.write(obj, result, rest)
    step = [0]

    def once():
        step[0] += 1
        np.add(rest, np.float32(1e-3 * (step[0] % 5 + 1)), out=result)
        output.write(obj, result, rest)
        scenes.evaluated_count(obj)
    return median_ms(once, repeat=9, warmup=2)


def lattice_modifier(n):
    scenes.fresh()
    obj = scenes.grid(n)
    lat = scenes.lattice_around(obj, (4, 4, 4))
    obj.modifiers.new("Lattice", 'LATTICE').object = lat
    step = [0]

    def once():
        step[0] += 1
        lat.data.points[5].co_deform.z = 0.01 * (step[0] % 5 + 1)
        lat.data.update_tag()
        scenes.evaluated_count(obj)
    return median_ms(once, repeat=9, warmup=2)


def armature_modifier(n):
    """Blender's Armature modifier (4 bones, 4 influences a vertex), a pose change to
    the evaluated mesh: the skinning issue's baseline, next to the output path alone."""
    import bench_skin
    scenes.fresh()
    obj, arm = bench_skin.scene(n, 4)
    obj.modifiers.new("Armature", 'ARMATURE').object = arm
    step = [0]
    return median_ms(lambda: (bench_skin._poke(arm, step), scenes.evaluated_count(obj)), repeat=9, warmup=2)


def run(ctx):
    sizes = (10_000, 100_000) if ctx.quick else (10_000, 100_000, 1_000_000)
    for n in sizes:
        baseline = lattice_modifier(n)
        for name, fn in (("vertex coordinates", vertex_coordinates), ("shape key", shape_key),
                         ("offset attribute + geometry nodes", offset_attribute),
                         ("mesh cache file", mesh_cache_file),
                         ("positions in a vertex-only holder mesh (chosen)", holder_mesh)):
            ms = fn(n)
            ctx.record("output path: " + name, n, ms, "blender lattice modifier 4x4x4", baseline)
            if fn is holder_mesh:
                chosen = ms
        # The chosen path alone (no deformer computed) against Blender's whole Armature
        # evaluation: the floor under Marionette's skinning end to end.
        ctx.record("output path (holder) alone", n, chosen, "blender armature modifier 4 bones, whole evaluation",
                   armature_modifier(n))
