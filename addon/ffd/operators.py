"""bpy.ops.marionette.ffd_add: fit a lattice around a mesh and deform it."""
import bpy
import numpy as np
from bpy.props import FloatProperty, IntVectorProperty
from mathutils import Matrix, Vector

from ..stack import handlers, stack_ops
from .kind import MAX_POINTS, MIN_POINTS


def _selected_or_all_positions(obj):
    """Object-space positions to fit: the selection in Edit Mode, else every vertex."""
    if obj.mode == 'EDIT':
        import bmesh
        bm = bmesh.from_edit_mesh(obj.data)
        co = [v.co[:] for v in bm.verts if v.select]
        return np.array(co, dtype=np.float64).reshape(-1, 3), True
    co = np.empty(len(obj.data.vertices) * 3, dtype=np.float32)
    obj.data.vertices.foreach_get("co", co)
    return co.reshape(-1, 3).astype(np.float64), False


class MARIONETTE_OT_ffd_add(bpy.types.Operator):
    """Fit a lattice around the active mesh (or its selected vertices) and deform it with FFD"""
    bl_idname = "marionette.ffd_add"
    bl_label = "Add FFD Lattice"
    bl_options = {'REGISTER', 'UNDO'}

    # No hard min/max: Blender would clamp silently, and a script asking for
    # 100 points should hear that it can't have them.
    resolution: IntVectorProperty(name="Resolution", size=3, default=(4, 4, 4), soft_min=MIN_POINTS,
                                  soft_max=MAX_POINTS, description="Lattice points per axis (degree + 1)")
    margin: FloatProperty(name="Margin", default=0.05, min=0.0, soft_max=1.0,
                          description="Extra room around the mesh, as a fraction of its size")

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == 'MESH'

    def execute(self, context):
        obj = context.active_object
        res = tuple(self.resolution)
        if min(res) < MIN_POINTS or max(res) > MAX_POINTS:
            self.report({'ERROR'}, "Resolution %s is out of range: each axis takes %d to %d points"
                        % (res, MIN_POINTS, MAX_POINTS))
            return {'CANCELLED'}
        co, selection = _selected_or_all_positions(obj)
        if len(co) == 0:
            self.report({'ERROR'}, "%s has no %s to fit a lattice around"
                        % (obj.name, "selected vertices" if selection else "vertices"))
            return {'CANCELLED'}
        lo, hi = co.min(axis=0), co.max(axis=0)
        size = hi - lo
        # A flat mesh still gets a box with some depth.
        size = np.maximum(size, max(size.max(), 1e-3) * 0.05) * (1.0 + 2.0 * self.margin)
        center = (lo + hi) / 2

        lattice = bpy.data.lattices.new(obj.name + " FFD")
        lattice.points_u, lattice.points_v, lattice.points_w = res
        for axis in "uvw":
            setattr(lattice, "interpolation_type_" + axis, 'KEY_BSPLINE')
        lat_obj = bpy.data.objects.new(obj.name + " FFD", lattice)
        for collection in obj.users_collection:
            collection.objects.link(lat_obj)
        # Blender spaces rest points one unit apart; scale that grid onto the box.
        rest = np.array([p.co[:] for p in lattice.points])
        extent = rest.max(axis=0) - rest.min(axis=0)
        lat_obj.matrix_world = obj.matrix_world @ Matrix.Translation(Vector(center)) @ Matrix.Diagonal(
            Vector(tuple(size / extent) + (1.0,)))

        deformer = stack_ops.add_deformer(obj, 'FFD', "FFD", lat_obj)
        if selection:
            # Fit to the selection, but deform only inside the box: the rest is unaffected.
            deformer.ffd.outside = 'UNAFFECTED'
        handlers.request(obj)
        self.report({'INFO'}, "Added %s lattice %s (%dx%dx%d)" % ("FFD", lat_obj.name, *res))
        return {'FINISHED'}


classes = (MARIONETTE_OT_ffd_add,)

register, unregister = bpy.utils.register_classes_factory(classes)
