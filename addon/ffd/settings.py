"""FFD settings carried by each deformer (deformer.ffd)."""
import bpy
from bpy.props import EnumProperty, FloatProperty

from ..util import tag


class MarionetteFFDSettings(bpy.types.PropertyGroup):
    outside: EnumProperty(
        name="Outside", default='UNAFFECTED', update=tag,
        description="What happens to vertices outside the lattice box",
        items=[('UNAFFECTED', "Unaffected", "Vertices outside the lattice stay where they are"),
               ('CLAMPED', "Clamped", "Vertices outside move with the nearest point of the lattice box"),
               ('EXTRAPOLATED', "Extrapolated", "The Bernstein volume continues beyond the box")])
    falloff: FloatProperty(
        name="Falloff", default=0.0, min=0.0, soft_max=1.0, update=tag,
        description="Distance outside the box (lattice units) over which the effect fades out; "
                    "0 keeps the full effect everywhere")
