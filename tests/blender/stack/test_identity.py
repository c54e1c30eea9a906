"""Deformer identity: each deformer's cached state is its own, whatever the
names. Two deformers of one name, an object and its duplicate, an appended
object: each evaluates by its own controls (checked against an independent
Bernstein sum, ffd_reference)."""
import bpy
import numpy as np
import pytest
from mathutils import Vector

import ffd_reference
from conftest import evaluated_positions, make_active, rest_positions

TOL = 1e-5


def bend(lattice_obj, dx=0.0, dz=0.0):
    for p in lattice_obj.data.points:
        p.co_deform = Vector(p.co) + Vector((dx * p.co.z ** 2, 0.0, dz * p.co.x ** 2))
    lattice_obj.data.update_tag()


def chained(obj, lattices, positions=None):
    """The stack's expected result: each lattice's FFD applied in turn."""
    dg = bpy.context.evaluated_depsgraph_get()
    p = rest_positions(obj) if positions is None else positions
    for lat in lattices:
        p = ffd_reference.ffd(p, obj, lat, dg)
    return p


@pytest.fixture
def two_ffds():
    """A sphere with two FFDs on two lattices bent differently (the second
    lattice larger, so the first's result stays inside it)."""
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.ops.mesh.primitive_uv_sphere_add(segments=16, ring_count=8)
    obj = bpy.context.active_object
    obj.name = "Sphere"
    for _ in range(2):
        make_active(obj)
        assert bpy.ops.marionette.ffd_add(resolution=(3, 3, 3)) == {'FINISHED'}
    first, second = (d.control for d in obj.marionette.deformers)
    second.scale = second.scale * 1.5
    bend(first, dx=0.3)
    bend(second, dz=-0.4)
    got = evaluated_positions(obj)
    want = chained(obj, (first, second))
    assert np.abs(got - want).max() < TOL
    assert np.abs(chained(obj, (first, first)) - want).max() > 1e-2  # the bug would be seen
    return obj, first, second


def test_renaming_to_a_taken_name_keeps_it_unique(two_ffds):
    obj, first, second = two_ffds
    stack = obj.marionette.deformers
    stack[1].name = stack[0].name
    assert stack[1].name != stack[0].name and stack[1].name.startswith(stack[0].name)
    stack[0].name = "Bend"
    stack[1].name = "Bend"
    assert [d.name for d in stack] == ["Bend", "Bend.001"]
    assert np.abs(evaluated_positions(obj) - chained(obj, (first, second))).max() < TOL


def test_two_deformers_of_one_name_each_deform_by_their_own_lattice(two_ffds):
    obj, first, second = two_ffds
    stack = obj.marionette.deformers
    # One name for both, as a script or a file from before unique names can
    # leave them (the name's update is bypassed by a Python-defined default).
    for d in list(stack):
        control = d.control
        new = stack.add()
        new.kind, new.control = 'FFD', control
    for _ in range(2):
        stack.remove(0)
    assert stack[0].name == stack[1].name
    assert [d.control for d in stack] == [first, second]
    bend(second, dz=0.5)  # a change the signature must see for the second deformer
    assert np.abs(evaluated_positions(obj) - chained(obj, (first, second))).max() < TOL
    bend(first, dx=-0.2)
    assert np.abs(evaluated_positions(obj) - chained(obj, (first, second))).max() < TOL
    uids = [d.uid for d in stack]  # added without one: given one on first sight
    assert all(uids) and len(set(uids)) == 2


def test_uids_are_set_on_add_unique_and_survive_undo(two_ffds):
    obj, first, second = two_ffds
    from marionette.stack import cache
    uids = [d.uid for d in obj.marionette.deformers]
    assert all(uids) and len(set(uids)) == 2
    kept = cache.peek(obj)
    assert kept is not None
    bpy.ops.ed.undo_push(message="before")
    bend(second, dz=0.6)
    bpy.ops.ed.undo_push(message="bent")
    bpy.ops.ed.undo()
    obj = bpy.data.objects["Sphere"]
    assert [d.uid for d in obj.marionette.deformers] == uids
    assert cache.peek(obj) is not kept  # undo forgets the stack's cache, as a reload does
    first, second = (d.control for d in obj.marionette.deformers)
    assert np.abs(evaluated_positions(obj) - chained(obj, (first, second))).max() < TOL


def test_a_uid_collision_in_one_stack_is_repaired_on_sight(two_ffds):
    obj, first, second = two_ffds
    stack = obj.marionette.deformers
    stack[1].uid = stack[0].uid  # e.g. a script copying a deformer's properties
    bend(second, dz=0.3)
    assert np.abs(evaluated_positions(obj) - chained(obj, (first, second))).max() < TOL
    assert stack[0].uid and stack[1].uid and stack[0].uid != stack[1].uid


@pytest.mark.parametrize("how", ["operator", "copy"])
def test_a_duplicated_object_evaluates_its_own_stack(two_ffds, how):
    obj, first, second = two_ffds
    if how == "operator":
        make_active(obj)
        assert bpy.ops.object.duplicate() == {'FINISHED'}
        twin = bpy.context.active_object
    else:
        twin = obj.copy()
        twin.data = obj.data.copy()
        bpy.context.scene.collection.objects.link(twin)
    assert twin != obj
    # The copy keeps the uids (as it keeps every property): the cache tells
    # the two apart by the object.
    assert [d.uid for d in twin.marionette.deformers] == [d.uid for d in obj.marionette.deformers]
    third = second.copy()  # the twin's second FFD gets a lattice of its own, bent otherwise
    third.data = second.data.copy()
    bpy.context.scene.collection.objects.link(third)
    bend(third, dx=0.25, dz=0.2)
    twin.marionette.deformers[1].control = third
    twin.marionette.deformers[1].strength = 0.5

    def want_twin():
        dg = bpy.context.evaluated_depsgraph_get()
        once = ffd_reference.ffd(rest_positions(twin), twin, first, dg)
        return once + 0.5 * (ffd_reference.ffd(once, twin, third, dg) - once)
    assert np.abs(evaluated_positions(twin) - want_twin()).max() < TOL
    assert np.abs(evaluated_positions(obj) - chained(obj, (first, second))).max() < TOL
    assert np.abs(want_twin() - chained(obj, (first, second))).max() > 1e-2
    # Renamed into each other's names: neither reads the other's cache.
    original = obj.name
    obj.name, twin.name = "Away", "Tmp"
    twin.name = original
    bend(first, dx=0.1)
    assert np.abs(evaluated_positions(twin) - want_twin()).max() < TOL
    assert np.abs(evaluated_positions(obj) - chained(obj, (first, second))).max() < TOL
    from marionette.stack import cache
    assert set(cache._objects) == {"Away", original}  # the old names' entries were dropped, not kept


def _local_sphere(resolution, reshape=False):
    """A new file holding a local "Sphere" with an FFD of its own (a bent lattice)."""
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.ops.mesh.primitive_uv_sphere_add(segments=16, ring_count=8)
    local = bpy.context.active_object
    local.name = "Sphere"
    if reshape:
        for v in local.data.vertices:  # the same vertex count, another rest shape
            v.co = v.co * 0.8 + Vector((0.0, 0.0, 0.1))
    assert bpy.ops.marionette.ffd_add(resolution=resolution) == {'FINISHED'}
    lattice = local.marionette.deformers[0].control
    bend(lattice, dx=-0.5)
    return local, lattice


def _bring_in(path, link):
    """The library's "Sphere" appended or linked into the scene, with its lattices."""
    with bpy.data.libraries.load(path, link=link) as (source, target):
        target.objects = ["Sphere"]
    obj = target.objects[0]
    bpy.context.scene.collection.objects.link(obj)
    for d in obj.marionette.deformers:
        bpy.context.scene.collection.objects.link(d.control)
    return obj


def test_an_appended_object_keeps_its_stack(two_ffds, tmp_path):
    obj, first, second = two_ffds
    uids = [d.uid for d in obj.marionette.deformers]
    shown = evaluated_positions(obj)
    path = str(tmp_path / "library.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    # Into a file that already has a "Sphere" with a stack of its own (another lattice).
    local, local_lat = _local_sphere((2, 2, 2))
    local_uid = local.marionette.deformers[0].uid
    appended = _bring_in(path, link=False)
    assert appended != local and appended.name != "Sphere"
    assert [d.uid for d in appended.marionette.deformers] == uids
    bpy.context.view_layer.update()
    assert np.abs(evaluated_positions(appended) - shown).max() < TOL
    lats = [d.control for d in appended.marionette.deformers]
    assert np.abs(evaluated_positions(appended) - chained(appended, lats)).max() < TOL
    assert local.marionette.deformers[0].uid == local_uid
    assert np.abs(evaluated_positions(local) - chained(local, (local_lat,))).max() < TOL


def test_a_deleted_object_leaves_no_cache_entry(two_ffds):
    """Its entries go when the registry next finds it gone (any update), not at the next
    undo or reload: a new object could otherwise meet them under the same name."""
    obj, first, second = two_ffds
    from marionette.stack import cache, evaluate, handlers
    name = obj.name_full
    assert cache.peek(obj) is not None and name in handlers._modes
    bpy.data.objects.remove(obj)
    first.location.x += 0.1  # any update
    bpy.context.view_layer.update()
    assert name not in cache._objects and name not in handlers._modes and name not in evaluate.preparable
    assert first.name_full not in cache._objects  # (lattices never had one)


def test_a_linked_object_of_a_local_name_keeps_its_own_state(two_ffds, tmp_path):
    """A linked object and a local one of the same name each evaluate live: the
    linked one's lattice is animated in its library, so only a live evaluation
    of the linked stack (never the result saved in the library) follows it."""
    obj, first, second = two_ffds
    first.location = (0.0, 0.0, 0.0)
    first.keyframe_insert("location", frame=1)
    first.location = (0.3, -0.2, 0.25)
    first.keyframe_insert("location", frame=10)
    bpy.context.scene.frame_set(1)
    path = str(tmp_path / "library.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    local, local_lat = _local_sphere((3, 3, 3), reshape=True)
    linked = _bring_in(path, link=True)
    assert linked.name == local.name and linked.name_full != local.name_full
    lats = [d.control for d in linked.marionette.deformers]
    assert lats[0].animation_data is not None and lats[0].library is not None
    saved = None
    for frame, step in ((1, 0.2), (10, -0.3), (4, 0.1)):  # out of order; both stacks change each time
        bend(local_lat, dx=step)
        bpy.context.scene.frame_set(frame)
        assert np.abs(evaluated_positions(local) - chained(local, (local_lat,))).max() < TOL
        shown = evaluated_positions(linked)
        assert np.abs(shown - chained(linked, lats)).max() < TOL
        if saved is None:
            saved = shown
        else:  # the lattice moved: the saved result would not do
            assert np.abs(shown - saved).max() > 1e-2
