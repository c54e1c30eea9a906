"""Scene builders shared by the benchmarks."""
import bpy
import numpy as np


def fresh():
    # read_factory_settings would also reset preferences and disable the add-on.
    bpy.ops.wm.read_homefile(use_empty=True)


def grid(n, name="grid"):
    """A flat grid mesh with about n vertices, active and selected."""
    side = max(2, int(round(n ** 0.5)))
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=side - 1, y_subdivisions=side - 1, size=2)
    obj = bpy.context.active_object
    obj.name = name
    # Give it some relief so a lattice bends it in 3D.
    co = np.empty(len(obj.data.vertices) * 3, np.float32)
    obj.data.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    co[:, 2] = 0.2 * np.sin(3 * co[:, 0]) * np.cos(2 * co[:, 1])
    obj.data.vertices.foreach_set("co", co.ravel())
    obj.data.update()
    return obj


def lattice_around(obj, points, interpolation='KEY_BSPLINE'):
    lat = bpy.data.lattices.new("bench_lattice")
    lat.points_u, lat.points_v, lat.points_w = points
    for axis in "uvw":
        setattr(lat, "interpolation_type_" + axis, interpolation)
    lat_obj = bpy.data.objects.new("bench_lattice", lat)
    bpy.context.scene.collection.objects.link(lat_obj)
    rest = np.array([p.co[:] for p in lat.points])
    extent = rest.max(axis=0) - rest.min(axis=0)
    lat_obj.scale = tuple(np.array((2.2, 2.2, 1.0)) / extent)
    return lat_obj


def evaluated_count(obj):
    """Evaluate the depsgraph and touch the evaluated mesh (it is ready)."""
    dg = bpy.context.evaluated_depsgraph_get()
    return len(obj.evaluated_get(dg).data.vertices)
