"""File > Export: an armature's evaluated motion as standard Y-up BVH (native writer).

Any rig, not only imported ones: each frame is set (scene.frame_set) and the pose bones'
evaluated matrices are read, so bone rolls, constraints, drivers and Marionette IK are baked
in. Joints are the bones (at their heads, parents first), leaf bones get an End Site at their
tails, and the file is in BVH's Y-up axes: Blender (x, y, z) -> BVH (x, z, -y), the inverse of
what Blender's importer does with its default axes, so that importer reads the file back to
the same world-space joint positions.

Rotations: D_b = (world rotation of bone b) * (its rest rotation)^-1 is the bone's turn from
rest in world axes (the armature object's own transform included); the joint rotation is
R_j = D_parent^-1 D_j, written as Euler angles in the chosen order, continuous from frame to
frame (whole turns and the gimbal branch chosen nearest the previous frame).
Offsets are the rest heads' differences times the object's scale (a non-uniform object scale
is taken as its mean). With positions='ALL' every
joint also gets its per-frame translation D_parent^-1 (head_j - head_parent), which keeps
stretch and bone translation that rest offsets cannot.
"""
import os
import re
import tempfile

import bpy
import numpy as np
from bpy.props import EnumProperty, FloatProperty, IntProperty, StringProperty
from bpy_extras.io_utils import ExportHelper

from .. import native
from ..util import Progress

# Blender's (x, y, z) -> BVH's (x, z, -y): the inverse of the importers' (x, y, z) -> (x, -z, y).
TO_BVH = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
EULER_ORDERS = ('XYZ', 'XZY', 'YXZ', 'YZX', 'ZXY', 'ZYX')
ROTATION_ORDERS = (
    ('NATIVE', "Native", "Each joint's own channel order: what a Marionette import recorded, else ZXY"),
    *((o, o, "CHANNELS %s on every joint (R = %s)" % (' '.join(c + "rotation" for c in o),
                                                      ' * '.join('R' + c.lower() for c in o)))
      for o in EULER_ORDERS),
)
POSITIONS = (
    ('ROOT', "Root", "Position channels on the root bones only (the usual BVH)"),
    ('ALL', "All", "Position channels on every joint (keeps bone translation and stretch)"),
)


def _rotations(m):
    """(..., 3, 3) -> rotations by Gram-Schmidt on the columns: exact for a rotation times a
    scale along its own axes (how Blender composes bone and object scale), so scale never leaks
    into the angles; 30x cheaper than the polar factor by SVD on a long take."""
    x = m[..., :, 0] / np.linalg.norm(m[..., :, 0], axis=-1, keepdims=True)
    y = m[..., :, 1] - np.sum(x * m[..., :, 1], axis=-1, keepdims=True) * x
    y /= np.linalg.norm(y, axis=-1, keepdims=True)
    return np.stack([x, y, np.cross(x, y)], axis=-1)


def euler_angles(R, order):
    """(F, 3) radians, in the letters' order, of R = R_a(u) R_b(v) R_c(w) for order 'abc' on
    column vectors (BVH's CHANNELS a b c), the principal solution (|v| <= pi/2)."""
    i, j, k = ('XYZ'.index(c) for c in order)
    e = 1.0 if (j - i) % 3 == 1 else -1.0  # +1 for the even permutations of XYZ
    v = np.arcsin(np.clip(e * R[:, i, k], -1.0, 1.0))
    u = np.arctan2(-e * R[:, j, k], R[:, k, k])
    w = np.arctan2(-e * R[:, i, j], R[:, i, i])
    return np.stack([u, v, w], axis=1)


def continuous(angles):
    """(F, J, 3) Euler tracks made continuous: on each frame, of the two solutions (u, v, w) and
    (u + pi, pi - v, w + pi), each shifted by whole turns toward the previous frame, the nearer.
    A frame loop vectorised over the joints (F small steps)."""
    out = np.array(angles, dtype=np.float64)
    other = out + np.array([np.pi, 0.0, np.pi])
    other[..., 1] = np.pi - out[..., 1]
    turn = 2 * np.pi
    for f in range(1, out.shape[0]):
        prev = out[f - 1]
        a = out[f] + turn * np.round((prev - out[f]) / turn)
        b = other[f] + turn * np.round((prev - other[f]) / turn)
        nearer = np.abs(b - prev).sum(axis=1) < np.abs(a - prev).sum(axis=1)
        out[f] = np.where(nearer[:, None], b, a)
    return out


def _parents_first(bones):
    """Bone indices depth first from each root (children in the armature's order) and parents."""
    index = {b.name: i for i, b in enumerate(bones)}
    children = [[] for _ in bones]
    roots = []
    for i, b in enumerate(bones):
        (children[index[b.parent.name]] if b.parent else roots).append(i)
    order, stack = [], roots[::-1]
    while stack:
        i = stack.pop()
        order.append(i)
        stack.extend(children[i][::-1])
    new = {old: n for n, old in enumerate(order)}
    parents = [new[index[bones[i].parent.name]] if bones[i].parent else -1 for i in order]
    return order, parents


def _joint_names(names):
    """BVH names are single words: whitespace becomes '_', clashes get a number."""
    out, seen = [], set()
    for n in names:
        base = re.sub(r"\s+", "_", n.strip()) or "bone"
        name, k = base, 1
        while name in seen:
            k += 1
            name = "%s_%d" % (base, k)
        seen.add(name)
        out.append(name)
    return out


def native_order(bone):
    """The rotation order a Marionette import recorded on the bone ('mocap_channels'), else ZXY."""
    channels = bone.get("mocap_channels")
    if isinstance(channels, str):
        channels = channels.split()
    letters = ''.join(str(c)[0] for c in (channels or ()) if str(c).endswith("rotation"))
    return letters if letters in EULER_ORDERS else 'ZXY'


def sample(context, obj, frames, progress=None):
    """(F, B, 4, 4) world matrices of obj's pose bones (armature order) and (F, 4, 4) obj's own
    matrix_world on each frame."""
    scene = context.scene
    B = len(obj.pose.bones)
    pose = np.empty((len(frames), B * 16), dtype=np.float32)
    objects = np.empty((len(frames), 4, 4))
    for n, f in enumerate(frames):
        scene.frame_set(int(f))
        obj.pose.bones.foreach_get("matrix", pose[n])
        objects[n] = obj.matrix_world
        if progress:
            progress.update(n + 1)
    # foreach_get gives each 4x4 column by column
    pose = pose.reshape(len(frames), B, 4, 4).transpose(0, 1, 3, 2).astype(np.float64)
    return objects[:, None] @ pose, objects


def armature_take(obj, world, rest_world, orders, positions='ROOT', scale=1.0, frame_time=1 / 24):
    """The take dict (take.h) of sampled world matrices `world` (F, B, 4, 4, armature bone order).

    rest_world  4x4 object matrix the rest offsets are measured in (its scale and place)
    orders      one Euler order per bone (armature order)
    """
    bones = obj.data.bones
    order, parents = _parents_first(bones)
    J, F = len(order), world.shape[0]
    world = world[:, order]
    rest = np.array([np.array(bones[i].matrix_local, dtype=np.float64) for i in order])
    heads = np.array([bones[i].head_local for i in order], dtype=np.float64)
    tails = np.array([bones[i].tail_local for i in order], dtype=np.float64)
    s = abs(np.linalg.det(rest_world[:3, :3])) ** (1.0 / 3.0)
    if not np.isfinite(world).all():
        f, b = np.argwhere(~np.isfinite(world).reshape(F, J, 16).all(axis=2))[0]
        raise ValueError("bone '%s' has a non-finite pose on sample %d" % (bones[order[b]].name, f))

    # D = pose rotation * rest rotation^-1 in world axes, then in BVH's axes.
    D = _rotations(world[..., :3, :3]) @ np.swapaxes(_rotations(rest[:, :3, :3]), -1, -2)[None]
    D = TO_BVH @ D @ TO_BVH.T
    P = world[..., :3, 3] @ TO_BVH.T * scale  # (F, J, 3) joint positions, BVH axes
    offsets = np.zeros((J, 3))
    ends = np.full((J, 3), np.nan)
    has_child = np.zeros(J, bool)
    for j, p in enumerate(parents):
        if p < 0:
            offsets[j] = TO_BVH @ (rest_world[:3, :3] @ heads[j] + rest_world[:3, 3]) * scale
        else:
            has_child[p] = True
            offsets[j] = TO_BVH @ (s * (heads[j] - heads[p])) * scale
    for j in np.flatnonzero(~has_child):
        ends[j] = TO_BVH @ (s * (tails[j] - heads[j])) * scale

    euler = np.empty((F, J, 3))
    for j, p in enumerate(parents):
        R = D[:, j] if p < 0 else np.swapaxes(D[:, p], -1, -2) @ D[:, j]
        euler[:, j] = euler_angles(R, orders[order[j]])
    euler = np.degrees(continuous(euler))
    channels, starts, columns, c = [], [], [], 0
    for j, p in enumerate(parents):
        ch = []
        if p < 0 or positions == 'ALL':
            ch = ['Xposition', 'Yposition', 'Zposition']
            columns.append(P[:, j] if p < 0 else
                           np.einsum('fba,fb->fa', D[:, p], P[:, j] - P[:, p]))
        ch += [a + 'rotation' for a in orders[order[j]]]
        columns.append(euler[:, j])
        channels.append(ch)
        starts.append(c)
        c += len(ch)
    return {
        'names': _joint_names([bones[i].name for i in order]),
        'parents': np.array(parents, np.int32),
        'offsets': offsets,
        'end_sites': ends,
        'channels': channels,
        'channel_start': np.array(starts, np.int32),
        'axes': np.tile([1.0, 0.0, 0.0, 0.0], (J, 1)),
        'frame_time': float(frame_time),
        'motion': np.ascontiguousarray(np.concatenate(columns, axis=1)),
    }


def export_bvh(context, obj, filepath, frame_start, frame_end, rotation_order='ZXY', positions='ROOT',
               scale=1.0):
    """Write obj's evaluated motion on frames frame_start..frame_end to filepath (via a temporary
    file in the same folder, renamed at the end, so a failure leaves no file). The scene's
    current frame is restored. Returns the take written; raises ValueError or OSError."""
    if obj is None or obj.type != 'ARMATURE':
        raise ValueError("select an armature to export")
    if not obj.data.bones:
        raise ValueError("armature '%s' has no bones" % obj.name)
    if frame_end < frame_start:
        raise ValueError("empty frame range %d..%d" % (frame_start, frame_end))
    if not (scale > 0 and np.isfinite(scale)):
        raise ValueError("scale must be positive")
    folder = os.path.dirname(os.path.abspath(filepath))
    if os.path.isdir(filepath) or not os.path.isdir(folder):
        raise OSError("cannot write '%s'" % filepath)
    scene = context.scene
    frames = list(range(frame_start, frame_end + 1))
    orders = [native_order(b) if rotation_order == 'NATIVE' else rotation_order for b in obj.data.bones]
    current, subframe = scene.frame_current, scene.frame_subframe
    try:
        with Progress(context, len(frames), "BVH export", lines=0) as progress:
            world, objects = sample(context, obj, frames, progress)
    finally:
        scene.frame_set(current, subframe=subframe)
    # Offsets are measured with the object's scale and place on the first frame.
    take = armature_take(obj, world, objects[0], orders, positions, scale,
                         frame_time=scene.render.fps_base / scene.render.fps)
    fd, tmp = tempfile.mkstemp(suffix=".bvh.tmp", dir=folder)
    os.close(fd)
    try:
        native.bvh_write(tmp, take)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # an ordinary file's mode, not mkstemp's private 0600
        os.replace(tmp, filepath)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    return take


class MARIONETTE_OT_bvh_export(bpy.types.Operator, ExportHelper):
    """Export the active armature's evaluated motion as Y-up BVH (constraints, drivers and IK baked)"""
    bl_idname = "marionette.bvh_export"
    bl_label = "Export BVH"
    bl_options = {'REGISTER', 'UNDO'}

    filename_ext = ".bvh"
    filter_glob: StringProperty(default="*.bvh", options={'HIDDEN'})
    frame_start: IntProperty(name="Start Frame", default=1, description="First frame to export")
    frame_end: IntProperty(name="End Frame", default=250, description="Last frame to export")
    rotation_order: EnumProperty(name="Rotation Order", items=ROTATION_ORDERS, default='ZXY')
    positions: EnumProperty(name="Positions", items=POSITIONS, default='ROOT')
    scale: FloatProperty(name="Scale", default=1.0, min=1e-6, soft_max=100.0,
                         description="Multiply every length (offsets and positions) by this")

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        if obj is None or obj.type != 'ARMATURE':
            cls.poll_message_set("Select an armature to export")
            return False
        if context.mode == 'EDIT_ARMATURE':  # its bones are not written back until Edit Mode ends
            cls.poll_message_set("Leave Edit Mode to export")
            return False
        return True

    def _scene_range(self, context):
        """Frames not given (from a script or the menu) default to the scene's range."""
        if not self.properties.is_property_set("frame_start"):
            self.frame_start = context.scene.frame_start
        if not self.properties.is_property_set("frame_end"):
            self.frame_end = context.scene.frame_end

    def invoke(self, context, event):
        self._scene_range(context)
        return ExportHelper.invoke(self, context, event)

    def execute(self, context):
        self._scene_range(context)
        obj = context.active_object
        try:
            take = export_bvh(context, obj, self.filepath, self.frame_start, self.frame_end,
                              self.rotation_order, self.positions, self.scale)
        except (ValueError, RuntimeError, OSError) as ex:
            self.report({'ERROR'}, "BVH export: %s" % ex)
            return {'CANCELLED'}
        self.report({'INFO'}, "Exported %d joints, %d frames to %s"
                    % (len(take['names']), take['motion'].shape[0], self.filepath))
        return {'FINISHED'}


def _menu(self, context):
    self.layout.operator(MARIONETTE_OT_bvh_export.bl_idname, text="Motion Capture (.bvh) [Marionette]")


def register():
    bpy.utils.register_class(MARIONETTE_OT_bvh_export)
    bpy.types.TOPBAR_MT_file_export.append(_menu)


def unregister():
    bpy.types.TOPBAR_MT_file_export.remove(_menu)
    bpy.utils.unregister_class(MARIONETTE_OT_bvh_export)
