"""What an armature carries: obj.marionette_ik.chains, its IK chains.

Status fields (error, iterations, problem) are written by the solver through
ID-property item access, which stores the value without Blender's update
tagging, so reporting a result never triggers another evaluation.
"""
import bpy
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty,
                       IntProperty, PointerProperty, StringProperty)

SOLVERS = [
    ('CCD', "CCD", "Cyclic coordinate descent: cheap sweeps, tip to root"),
    ('DLS', "Damped Least Squares", "Jacobian IK, damped least squares with adaptive damping"),
    ('PINV', "Pseudo-inverse", "Jacobian IK, the (right) pseudo-inverse"),
    ('SDLS', "Selectively Damped", "Jacobian IK, Buss and Kim's selectively damped least squares"),
    ('LIMB', "Limb (2 bones)", "Analytic two-bone IK (law of cosines), exact in one step; the pole sets the plane"),
]


# Automatic iteration caps (iterations = 0): (base, per bone), a function of the solver
# and the chain's length only, never of time, so renders and bakes give the same frames
# on every machine. A solve that reaches stops at the tolerance, so only targets it
# cannot reach (limits) pay for the cap. Measured to a 1e-5 tolerance on straight chains
# 4 long, 100 random reachable targets: CCD took at most 637 sweeps on 10 bones and 878
# on 40 (its sweeps are cheap: 2000 on 40 bones take ~25 ms), DLS, PINV and SDLS at most
# 15 iterations on 40 bones. tests/blender/ik/test_ik_defaults.py tests the defaults.
AUTO_ITERATIONS = {'CCD': (1000, 50), 'DLS': (100, 5), 'PINV': (100, 5), 'SDLS': (100, 5), 'LIMB': (1, 0)}


def iteration_cap(chain, bones):
    """The most iterations of one solve of `chain` with `bones` bones: its Iterations,
    or when that is 0 (automatic, the default) max(base, per_bone * bones) of
    AUTO_ITERATIONS for its solver."""
    if chain.iterations > 0:
        return chain.iterations
    base, per_bone = AUTO_ITERATIONS[chain.solver]
    return max(base, per_bone * bones)


def _changed(self, context):
    # Every setting is part of the chain's signature (solve.py); tagging the armature
    # brings the depsgraph update that re-solves (setting a property alone does not).
    self.id_data.update_tag(refresh={'DATA'})


class MarionetteIKChain(bpy.types.PropertyGroup):
    name: StringProperty(name="Name", default="IK")
    tip: StringProperty(update=_changed, name="Tip Bone",
                        description="The last bone of the chain; its tail reaches for the target")
    chain_length: IntProperty(update=_changed, name="Chain Length", default=0, min=0,
                              description="Bones in the chain, counting the tip and its parents; 0: up to the root")
    target: PointerProperty(update=_changed, name="Target", type=bpy.types.Object,
                            description="Object (or armature, with a target bone) the tip reaches for")
    target_bone: StringProperty(update=_changed, name="Target Bone",
                                description="With an armature target: the bone whose head is the target")
    pole: PointerProperty(update=_changed, name="Pole", type=bpy.types.Object,
                          description="Limb solver: the middle joint bends toward this object")
    pole_bone: StringProperty(update=_changed, name="Pole Bone",
                              description="With an armature pole: the bone whose head is the pole")
    pole_angle: FloatProperty(update=_changed, name="Pole Angle", default=0.0, subtype='ANGLE',
                              description="Limb solver: turn of the bend plane about the root-target line")
    bend_axis: EnumProperty(update=_changed, name="Bend Axis", default='X',
                            items=[('X', "X", "The middle joint bends about its X axis (Blender's knees)"),
                                   ('Z', "Z", "The middle joint bends about its Z axis")],
                            description="Limb solver: the lower bone's hinge axis")
    solver: EnumProperty(update=_changed, name="Solver", items=SOLVERS, default='DLS')
    iterations: IntProperty(update=_changed, name="Iterations", default=0, min=0, soft_max=1000,
                            description="Most iterations of one solve (CCD: sweeps); 0: automatic, "
                                        "enough for the chain's length and solver")
    tolerance: FloatProperty(update=_changed, name="Tolerance", default=1e-5, min=0.0, soft_max=0.01, precision=6,
                             description="Stop once the tip is this close to the target")
    rest_pull: FloatProperty(update=_changed, name="Rest Pull", default=0.0, min=0.0, max=1.0,
                             description="Jacobian solvers: null-space pull toward the rest pose, "
                                         "without moving the tip")
    enabled: BoolProperty(update=_changed, name="Enabled", default=True,
                          description="Solve this chain live (viewport, frame changes and renders)")
    # Status, set by the solver.
    error: FloatProperty(name="Error", default=0.0, precision=6,
                         description="Distance from the tip to the target after the last solve")
    iterations_used: IntProperty(name="Iterations Used", default=0,
                                 description="Iterations the last solve took")
    problem: StringProperty(name="Problem", description="Why the last solve was skipped")


class MarionetteIKSettings(bpy.types.PropertyGroup):
    chains: CollectionProperty(type=MarionetteIKChain)
    active_index: IntProperty(name="Active Chain", default=0)


classes = (MarionetteIKChain, MarionetteIKSettings)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Object.marionette_ik = PointerProperty(type=MarionetteIKSettings)


def unregister():
    del bpy.types.Object.marionette_ik
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
