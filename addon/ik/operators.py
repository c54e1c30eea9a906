"""IK operators: add a chain on the active pose bone, remove one, bake the solved pose to keys."""
import types

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty

from ..util import Progress
from . import handlers, pose, rig, solve
from .properties import SOLVERS


def _armature(context):
    obj = context.active_object
    return obj if obj is not None and obj.type == 'ARMATURE' else None


def _active_pose_bone(context, obj):
    pb = context.active_pose_bone
    if pb is not None and pb.id_data == obj:
        return pb
    active = obj.data.bones.active  # outside Pose Mode context.active_pose_bone is None
    return obj.pose.bones.get(active.name) if active is not None else None


def _goal(name, what):
    """The object called `name` ('' -> None), or raise ChainError."""
    if not name:
        return None
    goal = bpy.data.objects.get(name)
    if goal is None:
        raise rig.ChainError("there is no %s object %r" % (what, name))
    return goal


class MARIONETTE_OT_ik_add(bpy.types.Operator):
    """Solve the active pose bone and its parents with Marionette IK toward a target"""
    bl_idname = "marionette.ik_add"
    bl_label = "Add IK Chain"
    bl_options = {'REGISTER', 'UNDO'}

    bone: StringProperty(name="Tip Bone", description="The chain's last bone; empty: the active pose bone")
    target: StringProperty(name="Target", description="Target object; empty: a new empty at the tip's tail")
    target_bone: StringProperty(name="Target Bone", description="With an armature target: its bone")
    pole: StringProperty(name="Pole", description="Pole object (limb solver); empty: none")
    pole_bone: StringProperty(name="Pole Bone", description="With an armature pole: its bone")
    chain_length: IntProperty(name="Chain Length", default=0, min=0,
                              description="Bones in the chain, counting the tip; 0: up to the root")
    solver: EnumProperty(name="Solver", items=SOLVERS, default='DLS')
    iterations: IntProperty(name="Iterations", default=0, min=0, soft_max=1000,
                            description="Most iterations of one solve; 0: automatic (see properties.iteration_cap)")
    tolerance: FloatProperty(name="Tolerance", default=1e-5, min=0.0, precision=6)
    pole_angle: FloatProperty(name="Pole Angle", default=0.0, subtype='ANGLE')

    @classmethod
    def poll(cls, context):
        return _armature(context) is not None

    def execute(self, context):
        obj = _armature(context)
        tip = obj.pose.bones.get(self.bone) if self.bone else _active_pose_bone(context, obj)
        if tip is None:
            self.report({'ERROR'}, "%s has no bone %r" % (obj.name, self.bone) if self.bone
                        else "No active pose bone: select the chain's last bone")
            return {'CANCELLED'}
        try:
            spec = types.SimpleNamespace(
                tip=tip.name, chain_length=self.chain_length, solver=self.solver,
                target=_goal(self.target, "target"), target_bone=self.target_bone,
                pole=_goal(self.pole, "pole"), pole_bone=self.pole_bone)
            rig.check(obj, spec, need_target=spec.target is not None)
        except rig.ChainError as ex:
            self.report({'ERROR'}, str(ex))
            return {'CANCELLED'}
        if spec.target is None:  # a new empty where the tip is now
            spec.target = bpy.data.objects.new(tip.name + " IK Target", None)
            spec.target.empty_display_type = 'SPHERE'
            spec.target.empty_display_size = 0.1 * tip.bone.length
            spec.target.location = obj.matrix_world @ tip.tail
            for collection in obj.users_collection:
                collection.objects.link(spec.target)
        settings = obj.marionette_ik
        chain = settings.chains.add()
        chain.name = tip.name
        for attr in ("tip", "chain_length", "solver", "target", "target_bone", "pole", "pole_bone"):
            setattr(chain, attr, getattr(spec, attr))
        chain.iterations, chain.tolerance, chain.pole_angle = self.iterations, self.tolerance, self.pole_angle
        settings.active_index = len(settings.chains) - 1
        handlers.request(obj)
        if chain.problem:
            self.report({'WARNING'}, chain.problem)
        else:
            self.report({'INFO'}, "IK chain %s (%d bones, %s): error %.3g after %d iterations"
                        % (chain.name, len(rig.chain_bones(obj, chain.tip, chain.chain_length)), chain.solver,
                           chain.error, chain.iterations_used))
        return {'FINISHED'}


def _chain_index(self, obj):
    settings = obj.marionette_ik
    index = settings.active_index if self.index < 0 else self.index
    if not 0 <= index < len(settings.chains):
        self.report({'ERROR'}, "%s has no IK chain at index %d (it has %d)" % (obj.name, index, len(settings.chains)))
        return None
    return index


class MARIONETTE_OT_ik_remove(bpy.types.Operator):
    """Remove an IK chain (its bones keep the last solved pose unless reset)"""
    bl_idname = "marionette.ik_remove"
    bl_label = "Remove IK Chain"
    bl_options = {'REGISTER', 'UNDO'}

    index: IntProperty(name="Index", default=-1, description="Chain index; -1 is the active chain")
    reset_pose: BoolProperty(name="Reset Pose", default=False,
                             description="Put the chain's bones back to their rest rotation")

    @classmethod
    def poll(cls, context):
        obj = _armature(context)
        return obj is not None and len(obj.marionette_ik.chains) > 0

    def execute(self, context):
        obj = _armature(context)
        index = _chain_index(self, obj)
        if index is None:
            return {'CANCELLED'}
        settings = obj.marionette_ik
        chain = settings.chains[index]
        if self.reset_pose:
            try:
                bones = rig.chain_bones(obj, chain.tip, chain.chain_length)
                bones = [obj.pose.bones.find(b.name) for b in bones]
            except rig.ChainError:
                bones = []
            if bones:
                pose.write(obj, bones, [(0.0, 0.0, 0.0)] * len(bones), [(1.0, 0.0, 0.0, 0.0)] * len(bones))
        settings.chains.remove(index)
        settings.active_index = min(settings.active_index, max(len(settings.chains) - 1, 0))
        solve.forget(obj)  # indices moved
        handlers.request(obj)
        return {'FINISHED'}


class MARIONETTE_OT_ik_bake(bpy.types.Operator):
    """Key the solved rotations of the armature's IK chains over a frame range"""
    bl_idname = "marionette.ik_bake"
    bl_label = "Bake IK"
    bl_options = {'REGISTER', 'UNDO'}

    frame_start: IntProperty(name="Start Frame", default=1)
    frame_end: IntProperty(name="End Frame", default=250)
    step: IntProperty(name="Frame Step", default=1, min=1)
    method: EnumProperty(name="Method", default='LIVE', items=[
        ('LIVE', "Live", "Key exactly what the live solve shows on each frame"),
        ('TRAJECTORY', "Trajectory", "Follow the targets frame to frame in small steps, each frame from the last "
                                     "(smooth, no flips; may differ from the live pose)")])
    disable_chains: BoolProperty(name="Disable Chains", default=True,
                                 description="Turn the baked chains off afterwards, so that the keys play")

    @classmethod
    def poll(cls, context):
        obj = _armature(context)
        return obj is not None and len(obj.marionette_ik.chains) > 0

    def invoke(self, context, event):
        self.frame_start, self.frame_end = context.scene.frame_start, context.scene.frame_end
        return self.execute(context)

    def execute(self, context):
        obj, scene = _armature(context), context.scene
        chains = [i for i, c in enumerate(obj.marionette_ik.chains) if c.enabled]
        if not chains:
            self.report({'ERROR'}, "%s has no enabled IK chain to bake" % obj.name)
            return {'CANCELLED'}
        if self.frame_end < self.frame_start:
            self.report({'ERROR'}, "End frame %d is before start frame %d" % (self.frame_end, self.frame_start))
            return {'CANCELLED'}
        try:
            for i in chains:
                rig.check(obj, obj.marionette_ik.chains[i])
        except rig.ChainError as ex:
            self.report({'ERROR'}, str(ex))
            return {'CANCELLED'}
        frames = list(range(self.frame_start, self.frame_end + 1, self.step))
        frame0 = scene.frame_current
        progress = Progress(context, len(frames) * (2 if self.method == 'TRAJECTORY' else 1),
                            "ik_bake %s" % obj.name, lines=10)
        try:
            states = self._solve_frames(obj, scene, chains, frames, progress)
            if self.method == 'TRAJECTORY':
                keyed, worst = self._bake_trajectories(obj, scene, chains, frames, states, progress)
            else:  # keyed while solving
                keyed = sum(n for row in states for n, _ in row)
                worst = max(error for row in states for _, error in row)
        except rig.ChainError as ex:
            self.report({'ERROR'}, "Bake stopped: %s" % ex)
            return {'CANCELLED'}
        finally:
            progress.end()
            scene.frame_set(frame0)
        if self.disable_chains:
            for i in chains:
                obj.marionette_ik.chains[i].enabled = False
        message = "Baked %d IK chain%s over frames %d-%d (%d keys, %s): worst end-effector error %.3g" % (
            len(chains), "" if len(chains) == 1 else "s", frames[0], frames[-1], keyed, self.method.lower(), worst)
        print("Marionette:", message)
        self.report({'INFO'}, message)
        return {'FINISHED'}

    def _solve_frames(self, obj, scene, chains, frames, progress):
        """Each frame's live solve, keyed at once for LIVE: per frame, per chain, (bones keyed,
        error) for LIVE, (root frame, target, pole) for TRAJECTORY."""
        out = []
        for done, frame in enumerate(frames):
            scene.frame_set(frame)  # frame_change_post solves; update() makes sure of it
            solve.update(obj)
            row = []
            for i in chains:
                state = solve.state(obj, i)
                if state is None:
                    raise rig.ChainError("frame %d: %s" % (frame, obj.marionette_ik.chains[i].problem))
                if self.method == 'LIVE':
                    _key(obj, state.bones, frame)
                    row.append((len(state.bones), state.result.error))
                else:
                    row.append((state.root, *state.signature[2:]))
            out.append(row)
            progress.update(done + 1)
        return out

    def _bake_trajectories(self, obj, scene, chains, frames, samples, progress):
        solved = [solve.trajectory(obj, i, [row[k] for row in samples]) for k, i in enumerate(chains)]
        keyed = 0
        for done, frame in enumerate(frames):
            scene.frame_set(frame)
            for (angles, _), i in zip(solved, chains):
                solve.write_angles(obj, i, angles[done])
                bones = solve.state(obj, i).bones
                _key(obj, bones, frame)
                keyed += len(bones)
            progress.update(len(frames) + done + 1)
        return keyed, max(float(errors.max()) for _, errors in solved)


def _key(obj, bone_names, frame):
    for name in bone_names:
        pb = obj.pose.bones[name]
        pb.keyframe_insert(pose.rotation_property(pb), frame=frame, group=name)


classes = (MARIONETTE_OT_ik_add, MARIONETTE_OT_ik_remove, MARIONETTE_OT_ik_bake)

register, unregister = bpy.utils.register_classes_factory(classes)
