"""bpy.ops.marionette.skin_add / skin_rebind / skin_corrective_add / _remove."""
import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty

from ..stack import evaluate, handlers, stack_ops
from . import binding
from .settings import BIND_SPACES, CHANNELS, METHODS


def _active_skin(context):
    obj = context.active_object
    return obj, stack_ops.active_deformer(obj, 'SKIN')


class MARIONETTE_OT_skin_add(bpy.types.Operator):
    """Bind the active mesh to an armature: influences from vertex groups named after deform bones"""
    bl_idname = "marionette.skin_add"
    bl_label = "Add Skin"
    bl_options = {'REGISTER', 'UNDO'}

    armature: StringProperty(name="Armature", description="Name of the armature object to bind to")
    method: EnumProperty(name="Method", items=METHODS, default='LBS')
    bind_space: EnumProperty(name="Bind Space", items=BIND_SPACES, default='ARMATURE',
                             description="Where the bones act: as Blender's Armature modifier, or in world space "
                                         "from this bind (Maya skinCluster)")
    blend_vertex_group: StringProperty(name="Blend Group",
                                       description="BLEND: vertex group mixing LBS (0) and DQS (1)")
    ignore_unmatched_groups: BoolProperty(
        name="Ignore Other Groups", default=False,
        description="Accept vertex groups that name no bone (masks, blend groups) instead of reporting them")

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == 'MESH' and obj.mode == 'OBJECT'

    def invoke(self, context, event):
        if not self.armature:
            arm = next((o for o in context.selected_objects if o.type == 'ARMATURE'), None)
            arm = arm or next((o for o in context.scene.objects if o.type == 'ARMATURE'), None)
            self.armature = arm.name if arm else ""
        return context.window_manager.invoke_props_dialog(self)

    def draw(self, context):
        layout = self.layout
        layout.prop_search(self, "armature", context.scene, "objects")
        layout.prop(self, "method")
        layout.prop(self, "bind_space")
        if self.method == 'BLEND':
            layout.prop_search(self, "blend_vertex_group", context.active_object, "vertex_groups")
        layout.prop(self, "ignore_unmatched_groups")

    def problem(self, obj):
        arm = bpy.data.objects.get(self.armature)
        if arm is None:
            return None, "No object named %r to bind to" % self.armature
        if arm.type != 'ARMATURE':
            return None, "%s is a %s, not an armature" % (arm.name, arm.type.lower())
        if len(obj.data.vertices) == 0:
            return None, "%s has no vertices to skin" % obj.name
        bones = binding.deform_bones(arm)
        if not bones:
            return None, "%s has no deform bones" % arm.name
        names = {b.name for b in bones}
        if not any(g.name in names for g in obj.vertex_groups):
            return None, ("%s has no vertex group named after a deform bone of %s (weight paint it, or "
                          "Parent > With Automatic Weights)" % (obj.name, arm.name))
        if self.method == 'BLEND' and self.blend_vertex_group not in obj.vertex_groups:
            return None, "BLEND needs a blend vertex group of %s; %r is not one" % (obj.name, self.blend_vertex_group)
        exempt = {self.blend_vertex_group} | {d.vertex_group for d in obj.marionette.deformers}
        stray = binding.unmatched_groups(obj, arm, exempt)
        if stray and not self.ignore_unmatched_groups:
            return None, ("Vertex group%s %s of %s refer%s to no bone of %s; rename to a bone, or bind with "
                          "ignore_unmatched_groups=True" % ("s" if len(stray) > 1 else "", ", ".join(map(repr, stray)),
                                                            obj.name, "" if len(stray) > 1 else "s", arm.name))
        return arm, None

    def execute(self, context):
        obj = context.active_object
        arm, problem = self.problem(obj)
        if problem:
            self.report({'ERROR'}, problem)
            return {'CANCELLED'}
        deformer = stack_ops.add_deformer(obj, 'SKIN', "Skin", arm)
        deformer.skin.method = self.method
        deformer.skin.bind_space = self.bind_space
        deformer.skin.blend_vertex_group = self.blend_vertex_group
        binding.bind(obj, deformer.skin, arm)
        handlers.request(obj)
        self.report({'INFO'}, "Bound %s to %d bones of %s (%s)" % (obj.name, len(deformer.skin.bones), arm.name,
                                                                   self.method))
        return {'FINISHED'}


class MARIONETTE_OT_skin_rebind(bpy.types.Operator):
    """Take the bind again: the armature's deform bones, and for World bind space their rest and the
    objects' placement now"""
    bl_idname = "marionette.skin_rebind"
    bl_label = "Rebind Skin"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return _active_skin(context)[1] is not None

    def execute(self, context):
        obj, deformer = _active_skin(context)
        arm = deformer.control
        if arm is None or arm.type != 'ARMATURE':
            self.report({'ERROR'}, "%s: its armature was deleted; remove it and Add Skin again" % deformer.name)
            return {'CANCELLED'}
        if not binding.deform_bones(arm):
            self.report({'ERROR'}, "%s has no deform bones" % arm.name)
            return {'CANCELLED'}
        binding.bind(obj, deformer.skin, arm)
        evaluate.forget(obj, deformer)
        handlers.request(obj)
        self.report({'INFO'}, "Rebound %s to %d bones of %s" % (obj.name, len(deformer.skin.bones), arm.name))
        return {'FINISHED'}


class MARIONETTE_OT_skin_corrective_add(bpy.types.Operator):
    """Drive a shape key by a bone rotation: beta = (theta - theta0) / (theta_max - theta0), clamped"""
    bl_idname = "marionette.skin_corrective_add"
    bl_label = "Add Corrective Shape"
    bl_options = {'REGISTER', 'UNDO'}

    shape_key: StringProperty(name="Shape Key")
    bone: StringProperty(name="Bone")
    channel: EnumProperty(name="Channel", items=CHANNELS, default='ROT_X')
    angle_rest: FloatProperty(name="Rest Angle", subtype='ANGLE', default=0.0)
    angle_full: FloatProperty(name="Full Angle", subtype='ANGLE', default=1.5707963)

    @classmethod
    def poll(cls, context):
        return _active_skin(context)[1] is not None

    def execute(self, context):
        obj, deformer = _active_skin(context)
        keys = obj.data.shape_keys
        if keys is None or self.shape_key not in keys.key_blocks or keys.key_blocks[self.shape_key] == keys.reference_key:
            self.report({'ERROR'}, "%r is not a shape key of %s (other than its basis)" % (self.shape_key, obj.name))
            return {'CANCELLED'}
        if deformer.control is None or self.bone not in deformer.control.pose.bones:
            self.report({'ERROR'}, "%r is not a bone of %s's armature" % (self.bone, deformer.name))
            return {'CANCELLED'}
        if abs(self.angle_full - self.angle_rest) < 1e-6:
            self.report({'ERROR'}, "The rest and full angles must differ")
            return {'CANCELLED'}
        c = deformer.skin.correctives.add()
        c.shape_key, c.bone, c.channel = self.shape_key, self.bone, self.channel
        c.angle_rest, c.angle_full = self.angle_rest, self.angle_full
        keys.key_blocks[self.shape_key].value = 0.0  # Marionette drives it now
        handlers.request(obj)
        return {'FINISHED'}


class MARIONETTE_OT_skin_corrective_remove(bpy.types.Operator):
    """Remove a corrective shape link (the shape key itself stays)"""
    bl_idname = "marionette.skin_corrective_remove"
    bl_label = "Remove Corrective Shape"
    bl_options = {'REGISTER', 'UNDO'}

    index: IntProperty(name="Index", default=0)

    @classmethod
    def poll(cls, context):
        return _active_skin(context)[1] is not None

    def execute(self, context):
        obj, deformer = _active_skin(context)
        if not 0 <= self.index < len(deformer.skin.correctives):
            self.report({'ERROR'}, "No corrective %d" % self.index)
            return {'CANCELLED'}
        deformer.skin.correctives.remove(self.index)
        handlers.request(obj)
        return {'FINISHED'}


classes = (MARIONETTE_OT_skin_add, MARIONETTE_OT_skin_rebind, MARIONETTE_OT_skin_corrective_add,
           MARIONETTE_OT_skin_corrective_remove)

register, unregister = bpy.utils.register_classes_factory(classes)
