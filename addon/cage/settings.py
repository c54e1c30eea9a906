"""Spline-cage settings carried by each deformer (deformer.cage)."""
import bpy
from bpy.props import EnumProperty, FloatProperty, StringProperty

from ..util import tag

SURFACES = [('CATMULL_CLARK', "Catmull-Clark", "The cage's Catmull-Clark limit surface (OpenSubdiv), "
             "as Blender's Subdivision Surface modifier at infinite level"),
            ('BEZIER', "Bezier", "Bicubic Bezier patches: the cage is quad grids of 3m x 3n quads, "
             "each 3 x 3 block of quads the 4 x 4 control points of one patch")]
BOUNDARIES = [('ALL', "All", "Smooth boundaries and corners (Blender's Subdivision Surface default)"),
              ('PRESERVE_CORNERS', "Keep Corners", "Smooth boundaries, sharp corners")]


def _weights_changed(self, context):
    from . import binding
    binding.refresh_weights(self.id_data, self)
    tag(self, context)


class MarionetteCageSettings(bpy.types.PropertyGroup):
    surface: EnumProperty(name="Surface", items=SURFACES, default='CATMULL_CLARK', update=tag,
                          description="The smooth surface the cage's points control (changing it needs a rebind)")
    boundary_smooth: EnumProperty(name="Boundary", items=BOUNDARIES, default='ALL', update=tag,
                                  description="How open boundaries of a Catmull-Clark cage are smoothed "
                                              "(changing it needs a rebind)")
    max_distance: FloatProperty(name="Max Distance", default=0.0, min=0.0, soft_max=10.0, unit='LENGTH',
                                update=_weights_changed,
                                description="Vertices farther than this from the cage surface are not "
                                            "deformed (past the falloff); 0 deforms every vertex")
    falloff: FloatProperty(name="Falloff", default=0.0, min=0.0, soft_max=10.0, unit='LENGTH',
                           update=_weights_changed,
                           description="Distance beyond Max Distance over which the effect fades out smoothly")
    # Where the binding lives on the mesh: attributes <binding>_face/_uv/_offset/_weight
    # and the custom property <binding> (rest cage, topology); set by binding.
    binding: StringProperty(name="Binding", options={'HIDDEN'})
