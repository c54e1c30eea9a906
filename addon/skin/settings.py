"""Skin settings carried by each deformer (deformer.skin): method, bind space,
the bind taken by skin_add, and joint-angle driven corrective shapes."""
import bpy
from bpy.props import CollectionProperty, EnumProperty, FloatProperty, FloatVectorProperty, StringProperty

from ..util import tag


METHODS = [('LBS', "Linear Blend", "Linear blend skinning: sum of w_i M_i v (Blender's Armature modifier)"),
           ('DQS', "Dual Quaternion", "Dual quaternion skinning: no candy-wrapper collapse under twist "
                                      "(Preserve Volume); scale blended linearly"),
           ('BLEND', "Blend", "Per-vertex mix of LBS (0) and DQS (1) by a vertex group")]

BIND_SPACES = [
    ('ARMATURE', "Armature (Blender)",
     "The bones act in the armature object's space, as Blender's Armature modifier does: moving the armature "
     "object leaves a mesh that is not parented to it where it is"),
    ('WORLD', "World (Maya skinCluster)",
     "The bones act in world space from the objects' placement at bind, as a Maya skinCluster: moving the "
     "armature object carries the mesh with it")]

CHANNELS = [('ROT_X', "X Rotation", "Euler X angle of the bone's pose rotation, in its rest frame"),
            ('ROT_Y', "Y Rotation", "Euler Y angle (twist about the bone) of the bone's pose rotation"),
            ('ROT_Z', "Z Rotation", "Euler Z angle of the bone's pose rotation, in its rest frame")]


class MarionetteSkinBone(bpy.types.PropertyGroup):
    """One bone of the bind: its name then and B^-1 (row-major, mesh object space)."""
    name: StringProperty(name="Bone")
    bind_inverse: FloatVectorProperty(name="Bind Inverse", size=16)


class MarionetteSkinCorrective(bpy.types.PropertyGroup):
    """A shape key driven by a bone rotation: beta = (theta - theta0) / (theta_max - theta0)."""
    shape_key: StringProperty(name="Shape Key", update=tag)
    bone: StringProperty(name="Bone", update=tag)
    channel: EnumProperty(name="Channel", items=CHANNELS, default='ROT_X', update=tag)
    angle_rest: FloatProperty(name="Rest Angle", subtype='ANGLE', default=0.0, update=tag,
                              description="theta0: at this angle the corrective is off")
    angle_full: FloatProperty(name="Full Angle", subtype='ANGLE', default=1.5707963, update=tag,
                              description="theta_max: at this angle the corrective is fully on")


class MarionetteSkinSettings(bpy.types.PropertyGroup):
    method: EnumProperty(name="Method", items=METHODS, default='LBS', update=tag)
    # A file saved before bind_space existed reads the default: Blender's convention (README, Skinning).
    bind_space: EnumProperty(name="Bind Space", items=BIND_SPACES, default='ARMATURE', update=tag,
                             description="Where the bones act: Blender's Armature modifier convention, "
                                         "or world space from the bind (Maya)")
    blend_vertex_group: StringProperty(name="Blend Group", update=tag,
                                       description="BLEND: this group's weight mixes LBS (0) and DQS (1)")
    bones: CollectionProperty(type=MarionetteSkinBone)
    correctives: CollectionProperty(type=MarionetteSkinCorrective)
