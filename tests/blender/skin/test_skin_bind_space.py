"""The skin's bind space when the objects move. ARMATURE (the default) against
Blender's own Armature modifier on the fixture's twins, in the same scene with
the same weights; WORLD (Maya's skinCluster) against closed forms: moving the
armature object by T moves the mesh by T in world space."""
import math

import bpy
import numpy as np
import pytest
from mathutils import Euler, Matrix, Vector

from conftest import evaluated_positions, make_active, rest_positions

FRAMES = (10, 1, 7, 4)  # out of order on purpose
TWINS = {'LBS': "expected_skin_lbs", 'DQS': "expected_skin_dqs"}
TOLERANCE = {'LBS': 1e-5, 'DQS': 1e-4}  # the DQS tolerance of test_skin's Preserve Volume test


def _bind(open_fixture, method, bind_space=None):
    open_fixture("skin")
    obj, rig = bpy.data.objects["test_skin_arm"], bpy.data.objects["skin_rig"]
    make_active(obj)
    kwargs = {} if bind_space is None else {"bind_space": bind_space}
    assert bpy.ops.marionette.skin_add(armature=rig.name, method=method, **kwargs) == {'FINISHED'}
    return obj, rig, bpy.data.objects[TWINS[method]]


def _parent(objects, rig):
    for o in objects:
        o.parent = rig
        o.matrix_parent_inverse = rig.matrix_world.inverted()  # stays where it is


def _move_armature(rig):
    rig.location += Vector((0.8, -0.5, 0.3))


def _turn_armature(rig):
    rig.rotation_euler = Euler((0.4, -0.3, 0.9))


def _scale_armature(rig):
    rig.scale = (1.4, 1.4, 1.4)


def _scale_armature_unevenly(rig):
    rig.scale = (1.3, 0.8, 1.1)  # not a similarity: DQS blends in the armature's space


SCENES = {
    "armature moved": lambda obj, twin, rig: _move_armature(rig),
    "armature turned": lambda obj, twin, rig: _turn_armature(rig),
    "armature scaled": lambda obj, twin, rig: _scale_armature(rig),
    "armature scaled unevenly": lambda obj, twin, rig: _scale_armature_unevenly(rig),
}


def _move_meshes(obj, twin, rig):
    for o in (obj, twin):
        o.location += Vector((-0.6, 0.4, 0.2))
        o.rotation_euler.z += 0.7
        o.scale = (1.2, 0.9, 1.0)


def _parented_then_armature_moved(obj, twin, rig):
    _parent((obj, twin), rig)
    _move_armature(rig)
    _turn_armature(rig)


def _both_animated(obj, twin, rig):
    for f, t in ((1, 0.0), (10, 1.0)):
        rig.location = Vector((0.4, -0.3, 0.2)) + t * Vector((0.9, -0.4, 0.5))
        rig.rotation_euler = Euler((0.2 + 0.5 * t, -0.1, 0.3 - 0.6 * t))
        rig.scale = (1.0 + 0.3 * t, 1.0 - 0.2 * t, 1.0)
        for key in ("location", "rotation_euler", "scale"):
            rig.keyframe_insert(key, frame=f)
        for o in (obj, twin):
            o.location = Vector((0.4, -0.3, 0.2)) + t * Vector((-0.5, 0.6, 0.1))
            o.keyframe_insert("location", frame=f)


SCENES.update({"mesh moved": _move_meshes, "parented, armature moved": _parented_then_armature_moved,
               "both animated": _both_animated})


@pytest.mark.parametrize("scene", list(SCENES))
@pytest.mark.parametrize("method", ['LBS', 'DQS'])
def test_armature_space_is_blenders_armature_modifier(open_fixture, method, scene):
    obj, rig, twin = _bind(open_fixture, method)
    assert obj.marionette.deformers[0].skin.bind_space == 'ARMATURE'  # the default
    SCENES[scene](obj, twin, rig)
    for f in FRAMES:
        bpy.context.scene.frame_set(f)
        assert obj.matrix_world == twin.matrix_world
        want = evaluated_positions(twin)
        assert np.abs(evaluated_positions(obj) - want).max() < TOLERANCE[method], "frame %d" % f
    assert np.abs(want - rest_positions(obj)).max() > 0.05  # the pose really moves it


def _world(obj):
    """obj's evaluated vertices in world space, #V by 3 float64."""
    m = np.array(obj.matrix_world)
    return evaluated_positions(obj) @ m[:3, :3].T + m[:3, 3]


def _weighted(obj):
    """Which vertices have an influence (the fixture leaves every 37th in no group: those stay at rest)."""
    return np.array([len(v.groups) > 0 for v in obj.data.vertices])


@pytest.mark.parametrize("method", ['LBS', 'DQS'])
def test_world_space_carries_the_mesh_with_the_armature_object(open_fixture, method):
    obj, rig, twin = _bind(open_fixture, method, 'WORLD')
    T = Matrix.LocRotScale(Vector((0.7, -1.1, 0.4)), Euler((0.5, -0.2, 1.3)).to_quaternion(), Vector((1.25,) * 3))
    t = np.array(T)
    on = _weighted(obj)
    assert 0 < (~on).sum() < on.sum()
    for f in FRAMES:
        bpy.context.scene.frame_set(f)
        before = _world(obj)
        # Where Blender's Armature modifier leaves it at the bind placement: the two conventions agree there.
        assert np.abs(evaluated_positions(obj) - evaluated_positions(twin)).max() < TOLERANCE[method]
        placement = rig.matrix_world.copy()
        rig.matrix_world = T @ placement
        bpy.context.view_layer.update()
        want = before @ t[:3, :3].T + t[:3, 3]
        assert np.abs(_world(obj)[on] - want[on]).max() < 1e-5, "frame %d" % f
        assert np.abs(_world(obj)[~on] - before[~on]).max() < 1e-6  # no influence: at rest in the mesh
        rig.matrix_world = placement
        bpy.context.view_layer.update()


@pytest.mark.parametrize("method", ['LBS', 'DQS'])
def test_world_space_with_the_mesh_parented_is_blenders_too(open_fixture, method):
    obj, rig, twin = _bind(open_fixture, method, 'WORLD')
    _parented_then_armature_moved(obj, twin, rig)
    for f in FRAMES:
        bpy.context.scene.frame_set(f)
        assert np.abs(evaluated_positions(obj) - evaluated_positions(twin)).max() < TOLERANCE[method], f


def test_bind_space_can_be_switched_and_an_old_file_reads_armature(open_fixture, tmp_path):
    """A deformer saved before bind_space existed has no value for it: it reads the
    default, Blender's convention (what the README always promised, and the same
    result unless the armature object has moved against the mesh since the bind)."""
    obj, rig, twin = _bind(open_fixture, 'LBS', 'WORLD')
    on = _weighted(obj)
    bpy.context.scene.frame_set(7)
    at_bind = _world(obj)[on]
    _move_armature(rig)
    bpy.context.view_layer.update()
    assert np.abs(_world(obj)[on] - (at_bind + [0.8, -0.5, 0.3])).max() < 1e-5
    skin = obj.marionette.deformers[0].skin
    skin.bind_space = 'ARMATURE'
    assert np.abs(evaluated_positions(obj) - evaluated_positions(twin)).max() < 1e-5
    skin.bind_space = 'WORLD'
    assert np.abs(_world(obj)[on] - (at_bind + [0.8, -0.5, 0.3])).max() < 1e-5
    skin.property_unset("bind_space")  # as in a file saved before the property
    path = str(tmp_path / "old.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path, load_ui=False)
    obj, twin = bpy.data.objects["test_skin_arm"], bpy.data.objects["expected_skin_lbs"]
    skin = obj.marionette.deformers[0].skin
    assert not skin.is_property_set("bind_space") and skin.bind_space == 'ARMATURE'
    bpy.context.scene.frame_set(4)
    assert np.abs(evaluated_positions(obj) - evaluated_positions(twin)).max() < 1e-5


def test_correctives_follow_the_armature_space(open_fixture):
    obj, rig, twin = _bind(open_fixture, 'LBS')
    rig.animation_data.action = None
    _move_armature(rig)
    _scale_armature_unevenly(rig)
    bone = rig.pose.bones[3]
    bone.rotation_mode = 'XYZ'
    assert bpy.ops.marionette.skin_corrective_add(shape_key="Bulge", bone=bone.name, channel='ROT_X',
                                                   angle_rest=0.0, angle_full=math.radians(60)) == {'FINISHED'}
    for degrees, beta in ((30, 0.5), (90, 1.0)):
        bone.rotation_euler = (math.radians(degrees), 0, 0)
        twin.data.shape_keys.key_blocks["Bulge"].value = beta  # Blender's oracle: the key, then the modifier
        assert np.abs(evaluated_positions(obj) - evaluated_positions(twin)).max() < 1e-5, degrees


def _one_bone(open_fixture, method, bind_space):
    """test_skin_arm wholly on skin_rig's first bone, bound; the pose unanimated."""
    open_fixture("skin")
    obj, rig = bpy.data.objects["test_skin_arm"], bpy.data.objects["skin_rig"]
    rig.animation_data.action = None
    for g in list(obj.vertex_groups):
        obj.vertex_groups.remove(g)
    obj.vertex_groups.new(name=rig.data.bones[0].name).add(list(range(len(obj.data.vertices))), 1.0, 'REPLACE')
    make_active(obj)
    assert bpy.ops.marionette.skin_add(armature=rig.name, method=method, bind_space=bind_space) == {'FINISHED'}
    return obj, rig


@pytest.mark.parametrize("bind_space", ['ARMATURE', 'WORLD'])
@pytest.mark.parametrize("method", ['LBS', 'DQS'])
def test_positions_and_normals_follow_the_bind_space(open_fixture, method, bind_space):
    """One bone: each vertex moves by one affine map m, built here by mathutils,
    and its normal by m's inverse transpose, renormalised. (In WORLD space the
    armature's uneven scale would reach the bone's matrix, whose DQS normals
    turn by its rotation alone: README, Skinning. So it is scaled evenly there.)"""
    obj, rig = _one_bone(open_fixture, method, bind_space)
    mo_bind, ao_bind = obj.matrix_world.copy(), rig.matrix_world.copy()
    root = rig.pose.bones[0]
    root.rotation_mode = 'XYZ'
    root.rotation_euler, root.location = (0.4, -0.7, 1.1), (0.3, -0.2, 0.5)
    _move_armature(rig)
    _turn_armature(rig)
    (_scale_armature_unevenly if bind_space == 'ARMATURE' else _scale_armature)(rig)
    obj.location += Vector((0.2, 0.1, -0.3))
    bpy.context.view_layer.update()
    mo, ao, rest_bone = obj.matrix_world, rig.matrix_world, rig.data.bones[0].matrix_local
    if bind_space == 'ARMATURE':
        m = mo.inverted() @ ao @ root.matrix @ rest_bone.inverted() @ ao.inverted() @ mo
    else:
        m = mo.inverted() @ ao @ root.matrix @ (ao_bind @ rest_bone).inverted() @ mo_bind
    want = np.array([m @ Vector(p) for p in rest_positions(obj)])
    assert np.abs(evaluated_positions(obj) - want).max() < 1e-5
    from marionette.skin.kind import normals
    rest_n = np.array([v.normal[:] for v in obj.data.vertices])
    n = rest_n @ np.array(m.to_3x3().inverted())  # rows: (m^-T n)^T
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    assert np.abs(normals(obj) - n).max() < 1e-5
