"""Spline-cage operators: bind a mesh to a cage, rebind, polygonise a cage."""
import math

import bpy
import numpy as np
from bpy.props import EnumProperty, FloatProperty, IntProperty, StringProperty

from ..stack import stack_ops
from ..util import Progress
from . import binding, topology
from .settings import BOUNDARIES, SURFACES


def _compute(op, context, obj, cage, surface, boundary):
    """A computed binding, or None after an error report (nothing changed)."""
    if cage is None:
        op.report({'ERROR'}, "No cage: pass cage=<mesh object name>, or select the cage with the mesh active")
        return None
    if cage.type != 'MESH':
        op.report({'ERROR'}, "Cage %s is a %s, not a mesh" % (cage.name, cage.type.lower()))
        return None
    if cage == obj:
        op.report({'ERROR'}, "%s can't be its own cage" % obj.name)
        return None
    if cage.mode == 'EDIT' or obj.mode == 'EDIT':
        op.report({'ERROR'}, "Leave Edit Mode before binding")
        return None
    with Progress(context, len(obj.data.vertices), "binding %s to %s" % (obj.name, cage.name), lines=10) as progress:
        try:
            return binding.Bound(obj, cage, surface, boundary, progress.update)
        except ValueError as ex:  # TopologyError and native InvalidInput
            op.report({'ERROR'}, "Can't bind %s to cage %s: %s" % (obj.name, cage.name, ex))
            return None


class MARIONETTE_OT_cage_add(bpy.types.Operator):
    """Bind the active mesh to a cage mesh's smooth surface and deform it with the cage"""
    bl_idname = "marionette.cage_add"
    bl_label = "Add Spline Cage"
    bl_options = {'REGISTER', 'UNDO'}

    cage: StringProperty(name="Cage", description="The cage mesh object (default: the other selected mesh)")
    surface: EnumProperty(name="Surface", items=SURFACES, default='CATMULL_CLARK')
    boundary_smooth: EnumProperty(name="Boundary", items=BOUNDARIES, default='ALL')
    max_distance: FloatProperty(name="Max Distance", default=0.0, min=0.0, unit='LENGTH',
                                description="Vertices farther from the surface are not deformed; 0: no limit")
    falloff: FloatProperty(name="Falloff", default=0.0, min=0.0, unit='LENGTH',
                           description="Distance beyond Max Distance over which the effect fades out")

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == 'MESH'

    def execute(self, context):
        obj = context.active_object
        if self.cage:
            cage = bpy.data.objects.get(self.cage)
            if cage is None:
                self.report({'ERROR'}, "No object named %r" % self.cage)
                return {'CANCELLED'}
        else:
            others = [o for o in context.selected_objects if o != obj and o.type == 'MESH']
            cage = others[0] if len(others) == 1 else None
        bound = _compute(self, context, obj, cage, self.surface, self.boundary_smooth)
        if bound is None:
            return {'CANCELLED'}
        d = stack_ops.add_deformer(obj, 'CAGE', "Cage", cage)
        if self.max_distance != d.cage.max_distance:  # each assignment runs the settings' update
            d.cage.max_distance = self.max_distance
        if self.falloff != d.cage.falloff:
            d.cage.falloff = self.falloff
        binding.store(obj, d, bound)
        # No handlers.request(obj): the view-layer update after the operator evaluates
        # the stack (an explicit request would evaluate a dirty 1M-vertex mesh once more).
        self.report({'INFO'}, "Bound %d vertices of %s to %s (%s, %d faces) in %.2f s" % (
            bound.vertex_count, obj.name, cage.name, self.surface.replace("_", "-").title(),
            bound.family.num_faces, bound.seconds))
        return {'FINISHED'}


def _active_cage_deformer(context):
    obj = context.active_object
    return obj, stack_ops.active_deformer(obj, 'CAGE')


class MARIONETTE_OT_cage_rebind(bpy.types.Operator):
    """Bind the mesh again to its cage's current shape and surface settings"""
    bl_idname = "marionette.cage_rebind"
    bl_label = "Rebind"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return _active_cage_deformer(context)[1] is not None

    def execute(self, context):
        obj, d = _active_cage_deformer(context)
        s = d.cage
        bound = _compute(self, context, obj, d.control, s.surface, s.boundary_smooth)
        if bound is None:
            return {'CANCELLED'}
        binding.store(obj, d, bound)
        d.error = ""
        # No handlers.request(obj): the view-layer update after the operator evaluates
        # the stack (an explicit request would evaluate a dirty 1M-vertex mesh once more).
        self.report({'INFO'}, "Rebound %d vertices of %s to %s in %.2f s" % (
            bound.vertex_count, obj.name, d.control.name, bound.seconds))
        return {'FINISHED'}


def _atlas(faces, uv, count, margin=0.02):
    """Per-vertex UVs laying the faces out on a square grid of tiles."""
    cols = max(1, math.ceil(math.sqrt(count)))
    tile = np.stack([faces % cols, faces // cols], axis=1).astype(np.float64)
    return (tile + margin + uv * (1 - 2 * margin)) / cols


def polygon_mesh(name, family, controls, level):
    """A new mesh sampling family's surface: `level` subdivisions per face, welded, with UVs."""
    import bmesh
    V, Q, UV, F = family.polygonise(controls, level)
    mesh = bpy.data.meshes.new(name)
    mesh.vertices.add(len(V))
    mesh.vertices.foreach_set("co", V.astype(np.float32).ravel())
    mesh.loops.add(Q.size)
    mesh.loops.foreach_set("vertex_index", Q.astype(np.int32).ravel())
    mesh.polygons.add(len(Q))
    mesh.polygons.foreach_set("loop_start", np.arange(0, Q.size, 4, dtype=np.int32))
    mesh.polygons.foreach_set("loop_total", np.full(len(Q), 4, dtype=np.int32))
    uv_layer = mesh.uv_layers.new(name="UVMap")
    uv_layer.data.foreach_set("uv", _atlas(F, UV, family.num_faces)[Q.ravel()].astype(np.float32).ravel())
    ptex = mesh.attributes.new("ptex_face", 'INT', 'FACE')
    ptex.data.foreach_set("value", F[Q[:, 0]].astype(np.int32))
    mesh.update(calc_edges=True)
    # Faces share their border samples (the surface is continuous there): weld them.
    size = float(np.ptp(V, axis=0).max()) if len(V) else 1.0
    bm = bmesh.new()
    bm.from_mesh(mesh)
    bmesh.ops.remove_doubles(bm, verts=bm.verts, dist=1e-6 * max(size, 1e-6))
    bm.to_mesh(mesh)
    bm.free()
    mesh.update()
    return mesh


class MARIONETTE_OT_cage_to_mesh(bpy.types.Operator):
    """Sample the active cage's smooth surface into a new mesh (level subdivisions per face, with UVs)"""
    bl_idname = "marionette.cage_to_mesh"
    bl_label = "Cage to Mesh"
    bl_options = {'REGISTER', 'UNDO'}

    level: IntProperty(name="Level", default=8, min=1, soft_max=64,
                       description="Subdivisions per face side (a quad becomes level x level quads)")
    surface: EnumProperty(name="Surface", items=SURFACES, default='CATMULL_CLARK')
    boundary_smooth: EnumProperty(name="Boundary", items=BOUNDARIES, default='ALL')

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == 'MESH'

    def execute(self, context):
        cage = context.active_object
        if cage.mode == 'EDIT':
            self.report({'ERROR'}, "Leave Edit Mode first")
            return {'CANCELLED'}
        if self.level > 1024:
            self.report({'ERROR'}, "Level %d is too high (at most 1024)" % self.level)
            return {'CANCELLED'}
        try:
            net = topology.Net(cage.data)
            fam, patches = topology.family(net, self.surface, self.boundary_smooth)
            co = topology.positions(binding.evaluated(cage).data) \
                if len(binding.evaluated(cage).data.vertices) == net.vertex_count else topology.positions(cage.data)
            if fam.num_faces * (self.level + 1) ** 2 > 20_000_000:
                raise ValueError("%d faces at level %d would make over 20M vertices" % (fam.num_faces, self.level))
            mesh = polygon_mesh(cage.name + " surface", fam, topology.controls(co, patches), self.level)
        except ValueError as ex:
            self.report({'ERROR'}, "Can't polygonise %s: %s" % (cage.name, ex))
            return {'CANCELLED'}
        out = bpy.data.objects.new(mesh.name, mesh)
        for collection in cage.users_collection:
            collection.objects.link(out)
        out.matrix_world = cage.matrix_world
        for o in context.selected_objects:
            o.select_set(False)
        out.select_set(True)
        context.view_layer.objects.active = out
        self.report({'INFO'}, "Created %s: %d vertices, %d faces" % (out.name, len(mesh.vertices), len(mesh.polygons)))
        return {'FINISHED'}


classes = (MARIONETTE_OT_cage_add, MARIONETTE_OT_cage_rebind, MARIONETTE_OT_cage_to_mesh)

register, unregister = bpy.utils.register_classes_factory(classes)
