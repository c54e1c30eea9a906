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


def offset_attribute(n):
    from marionette.stack import output
    obj, co = _setup(n)
    offsets = np.zeros((len(co) // 3, 3), np.float32)
    output.write(obj, offsets)
    step = [0]

    def once():
        step[0] += 1
        offsets[:] = 1e-3 * (step[0] % 5 + 1)
        output.write(obj, offsets)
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


def run(ctx):
    sizes = (10_000, 100_000) if ctx.quick else (10_000, 100_000, 1_000_000)
    for n in sizes:
        baseline = lattice_modifier(n)
        for name, fn in (("vertex coordinates", vertex_coordinates), ("shape key", shape_key),
                         ("offset attribute + geometry nodes (chosen)", offset_attribute)):
            ctx.record("output path: " + name, n, fn(n), "blender lattice modifier 4x4x4", baseline)
