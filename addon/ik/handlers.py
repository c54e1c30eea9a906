"""Keeping IK chains live: the rigs' part of the dispatcher's pass.

After Blender evaluates (an update, a frame, load or undo, and in renders with
the render's own depsgraph) the dispatcher (addon/dispatch.py) solves the rigs
first: they produce poses that stacks read. solve.py's signatures make an update
that changed nothing cost no solve and no write: our own pose writes tag the
armature and come back once, as a no-op. Blender evaluates again after the
handlers when one tagged anything, so the written pose is what that frame (and a
render) shows; a stack reading the armature runs after Blender evaluated it.
Before a frame, prepare.py solves the chains whose goals it can predict, so that
the frame's evaluation poses them once and the pass after has nothing to write.
"""
import bpy

from .. import dispatch, registry
from . import prepare, solve

# armatures with chains; a deleted one's solves are dropped when the registry finds it gone
rigs = registry.Registry(lambda o: o.type == 'ARMATURE' and len(o.marionette_ik.chains) > 0, solve.forget_name)


class Rigs(dispatch.Part):
    """Armatures with IK chains: each reads its chains' targets and poles and writes its pose."""
    phase = dispatch.PRODUCERS
    members = rigs

    def reads(self, obj):
        out = []
        for chain in obj.marionette_ik.chains:
            if chain.enabled:
                out.extend(o for o in (chain.target, chain.pole) if o is not None)
        return out

    def run(self, obj, p):
        # Armatures not in the depsgraph's updates skip re-reading their bones.
        return solve.update(obj, p.forces(self), pose_unchanged=p.names is not None and obj.name_full not in p.names)

    def prepare(self, scene, graph, time):
        # (a render's frames come here too, but evaluate a depsgraph of their own: the
        # pass after it solves from that one)
        return [obj for obj in self.members.members(scene) if not prepare.solve_rig(obj, time)]

    def load(self):
        solve.forget()


PART = Rigs()


def request(obj, force=False):
    """Solve obj's chains now (an operator changed them), and the stacks that read them."""
    if dispatch.busy():
        return
    rigs.note(obj)
    bpy.context.view_layer.update()  # targets and parents as they are now
    dispatch.update(bpy.context.scene, None, force=PART if force else False)


def register():
    rigs.forget()
    dispatch.add(PART)


def unregister():
    dispatch.remove(PART)
    solve.forget()
