"""A mesh's binding to a spline cage, stored with the mesh in the .blend.

Per deformer, with prefix P = settings.binding (made from the deformer's name
when it is first bound, so several cages coexist and a rename keeps it):
    P_face    INT point attribute: the ptex face (Catmull-Clark) or patch (Bezier)
    P_uv      FLOAT2 point attribute: (u, v) in that face
    P_offset  FLOAT_VECTOR point attribute: (a, b, c), p = S + a Du + b Dv + c N
    P_weight  FLOAT point attribute: the distance falloff (1 within max distance)
    mesh[P]   custom property: the rest cage (mesh space), its topology hash,
              creases, surface settings and the mesh's vertex count at bind.
A reopened file rebuilds the native binding from these, never by rebinding.

Deforming adds the displacement of each vertex's bound point to the stack's
input:  p_out = p_in + w (S'(f, u, v) + J' o  -  S0(f, u, v) - J0 o)
(S0, J0 the rest cage's surface). Both terms come from the same stored
(f, u, v, o) through the same code, so an unmoved cage is exactly the identity,
and the shape keys and deformers above in the stack are kept.
"""
import time

import numpy as np

from .. import native
from ..stack import cache
from ..stack.evaluation_context import evaluated
from ..util import matrix_rows
from . import topology
from .topology import TopologyError

SUFFIXES = ("_face", "_uv", "_offset", "_weight")
CHUNK = 1 << 16
stats = {"binds": 0, "loads": 0}


def cage_positions(obj, cage):
    """#C by 3 float64 cage vertex positions in obj's space, from the evaluated
    cage (its shape keys, armature, Edit Mode moves); the original mesh's when
    a modifier on the cage changes its vertex count."""
    ev = evaluated(cage)
    if cage.mode == 'EDIT':  # the depsgraph's edit-mode mesh has no vertices to read
        import bmesh
        bm = bmesh.from_edit_mesh(cage.data)
        if len(bm.verts) != len(cage.data.vertices):
            raise TopologyError("cage %s is being edited into another topology (%d vertices, was %d)"
                                % (cage.name, len(bm.verts), len(cage.data.vertices)))
        co = np.array([v.co[:] for v in bm.verts], dtype=np.float64).reshape(-1, 3)
    else:
        mesh = ev.data
        if len(mesh.vertices) != len(cage.data.vertices):
            mesh = cage.data
        co = topology.positions(mesh)
    m = np.linalg.inv(matrix_rows(evaluated(obj).matrix_world)) @ matrix_rows(ev.matrix_world)
    return co @ m[:3, :3].T + m[:3, 3]


def falloff_weights(distance, max_distance, falloff):
    """1 within max_distance, a smoothstep down to 0 over `falloff` beyond it."""
    if max_distance <= 0:
        return np.ones(len(distance), dtype=np.float32)
    if falloff <= 0:
        return (distance <= max_distance).astype(np.float32)
    t = np.clip(1.0 - (distance - max_distance) / falloff, 0.0, 1.0)
    return (t * t * (3 - 2 * t)).astype(np.float32)


class Bound:
    """A computed binding not yet stored (the operator checks everything first)."""

    def __init__(self, obj, cage, surface, boundary, progress=None):
        mesh_rest = topology.positions(obj.data)
        if len(mesh_rest) == 0:
            raise TopologyError("%s has no vertices to bind" % obj.name)
        self.net = topology.Net(cage.data)
        self.family, self.patches = topology.family(self.net, surface, boundary)
        self.surface, self.boundary = surface, boundary
        self.rest_cage = cage_positions(obj, cage)
        controls = topology.controls(self.rest_cage, self.patches)
        start = time.perf_counter()
        locator = self.family.locator(controls)
        parts = []
        for lo in range(0, len(mesh_rest), CHUNK):
            parts.append(locator.bind(mesh_rest[lo:lo + CHUNK]))
            if progress:
                progress(min(lo + CHUNK, len(mesh_rest)))  # vertices bound so far
        self.faces = np.concatenate([p.faces for p in parts]).astype(np.int32)
        # Stored as float32 attributes: round now so the deformer sees exactly what a reload sees.
        self.uv = np.concatenate([p.uv for p in parts]).astype(np.float32)
        self.offsets = np.concatenate([p.offsets for p in parts]).astype(np.float32)
        self.seconds = time.perf_counter() - start
        self.distance = np.concatenate([p.distances for p in parts])  # to the closest surface points
        self.vertex_count = len(mesh_rest)
        stats["binds"] += 1


def prefix_for(obj, deformer):
    """A fresh attribute prefix named after the deformer, unused on obj's mesh."""
    base = "cage_" + "".join(c if c.isalnum() else "_" for c in deformer.name)[:40]
    taken = {d.cage.binding for d in obj.marionette.deformers if d != deformer and d.kind == 'CAGE'}
    name, i = base, 1
    while name in taken or (name != deformer.cage.binding and name in obj.data.keys()):
        name = "%s_%d" % (base, i)
        i += 1
    return name


def _attribute(mesh, name, data_type, create):
    attr = mesh.attributes.get(name)
    if attr is not None and (attr.data_type != data_type or attr.domain != 'POINT'):
        mesh.attributes.remove(attr)
        attr = None
    if attr is None and create:
        attr = mesh.attributes.new(name, data_type, 'POINT')
    return attr


def store(obj, deformer, bound):
    """Write a computed binding onto obj's mesh for `deformer`."""
    s = deformer.cage
    if not s.binding:
        s.binding = prefix_for(obj, deformer)
    p = s.binding
    mesh = obj.data
    _attribute(mesh, p + "_face", 'INT', True).data.foreach_set("value", bound.faces)
    _attribute(mesh, p + "_uv", 'FLOAT2', True).data.foreach_set("vector", bound.uv.ravel())
    _attribute(mesh, p + "_offset", 'FLOAT_VECTOR', True).data.foreach_set("vector", bound.offsets.ravel())
    weights = falloff_weights(bound.distance, s.max_distance, s.falloff)
    _attribute(mesh, p + "_weight", 'FLOAT', True).data.foreach_set("value", weights)
    previous = mesh.get(p)
    generation = int(previous.get("generation", 0)) + 1 if previous is not None else 1
    net = bound.net
    mesh[p] = {
        "rest_cage": bound.rest_cage.ravel().tolist(),
        "topology": net.topology,
        "cage_vertices": net.vertex_count,
        "crease_edges": net.crease_edges.ravel().tolist() or [0],
        "crease_count": len(net.crease_values),
        "crease_values": net.crease_values.tolist() or [0.0],
        "surface": bound.surface,
        "boundary": bound.boundary,
        "vertex_count": bound.vertex_count,
        "generation": generation,
    }
    # Assign only changes: every assignment runs the settings' update (an evaluation).
    if s.surface != bound.surface:
        s.surface = bound.surface
    if s.boundary_smooth != bound.boundary:
        s.boundary_smooth = bound.boundary
    state = cache.deformer(obj, deformer)
    state.clear()
    state["distances"] = bound.distance
    mesh.update_tag()


def info(obj, settings):
    """The stored binding's custom property group, or None."""
    return obj.data.get(settings.binding) if settings.binding else None


def remove(obj, settings):
    """Drop a deformer's binding from the mesh (its deformer is gone)."""
    p = settings.binding
    if not p:
        return
    for suffix in SUFFIXES:
        attr = obj.data.attributes.get(p + suffix)
        if attr is not None:
            obj.data.attributes.remove(attr)
    if p in obj.data.keys():
        del obj.data[p]


def stored_creases(record):
    n = int(record["crease_count"])
    edges = np.array(record["crease_edges"], dtype=np.int32)[:2 * n].reshape(-1, 2)
    return edges, np.array(record["crease_values"], dtype=np.float64)[:n]


def problem(obj, deformer, net=None):
    """Why the stored binding can't deform obj (a message), or None."""
    s = deformer.cage
    record = info(obj, s)
    if record is None:
        return "%s: not bound to its cage yet (Rebind)" % deformer.name
    for suffix in SUFFIXES:
        if obj.data.attributes.get(s.binding + suffix) is None:
            return "%s: its binding attribute %s%s was removed (Rebind)" % (deformer.name, s.binding, suffix)
    if int(record["vertex_count"]) != len(obj.data.vertices):
        return "%s: %s has %d vertices but was bound with %d (Rebind)" % (
            deformer.name, obj.name, len(obj.data.vertices), int(record["vertex_count"]))
    net = net or topology.Net(deformer.control.data)
    if net.topology != record["topology"]:
        return "%s: the topology of cage %s changed since binding (%d vertices, %d faces now) (Rebind)" % (
            deformer.name, deformer.control.name, net.vertex_count, len(net.sizes))
    if record["surface"] != s.surface or (s.surface == 'CATMULL_CLARK' and record["boundary"] != s.boundary_smooth):
        return "%s: the surface settings changed since binding (Rebind to apply them)" % deformer.name
    return None


class State:
    """What deforming needs, rebuilt from the mesh once per load or rebind."""

    def __init__(self, obj, deformer, net):
        s = deformer.cage
        record = info(obj, s)
        mesh = obj.data
        n = len(mesh.vertices)
        faces = np.empty(n, dtype=np.int32)
        mesh.attributes[s.binding + "_face"].data.foreach_get("value", faces)
        uv = np.empty(n * 2, dtype=np.float32)
        mesh.attributes[s.binding + "_uv"].data.foreach_get("vector", uv)
        offsets = np.empty(n * 3, dtype=np.float32)
        mesh.attributes[s.binding + "_offset"].data.foreach_get("vector", offsets)
        weights = np.empty(n, dtype=np.float32)
        mesh.attributes[s.binding + "_weight"].data.foreach_get("value", weights)
        self.weights = None if np.all(weights == 1.0) else weights
        edges, values = stored_creases(record)
        rest_family, self.patches = topology.family(net, record["surface"], record["boundary"], edges, values)
        self.family, _ = topology.family(net, record["surface"], record["boundary"])
        self.crease_key = net.crease_key()
        self.rest_cage = np.array(record["rest_cage"], dtype=np.float64).reshape(-1, 3)
        self.rest_controls = topology.controls(self.rest_cage, self.patches)
        self.faces, self.uv, self.offsets = faces, uv.reshape(-1, 2), offsets.reshape(-1, 3)
        rest_binding = rest_family.binding(self.faces, self.uv, self.offsets)
        self.binding = rest_binding if self.family is rest_family else \
            self.family.binding(self.faces, self.uv, self.offsets)
        self.rest_result = rest_binding.deform(self.rest_controls)
        self.rest_family = rest_family
        self.generation = int(record["generation"])
        stats["loads"] += 1

    def deform(self, controls, positions, out):
        self.binding.displace(controls, positions, self.rest_result, self.weights, out=out)


# In each cage deformer's state (the stack's cache): "state", its State, and
# "distances", the vertices' distances to the rest surface, for weight changes.

def state(obj, deformer, net=None):
    """The deforming state of a checked deformer (binding.problem() is None):
    cached until a rebind or a crease change of the cage."""
    kept = cache.deformer(obj, deformer)
    st = kept.get("state")
    record = info(obj, deformer.cage)
    if st is not None and st.generation == int(record["generation"]) and \
            st.crease_key == topology.crease_key(*topology.creases(deformer.control.data)):
        return st
    st = kept["state"] = State(obj, deformer, net or topology.Net(deformer.control.data))
    return st


def refresh_weights(obj, settings):
    """Recompute the stored falloff weights after max distance / falloff changed."""
    record = info(obj, settings) if obj is not None and obj.type == 'MESH' else None
    if record is None or obj.data.attributes.get(settings.binding + "_weight") is None:
        return
    deformer = next((d for d in obj.marionette.deformers if d.kind == 'CAGE' and d.cage == settings), None)
    if deformer is None:
        return
    kept = cache.deformer(obj, deformer)
    distance = kept.get("distances")
    if distance is None or len(distance) != len(obj.data.vertices):
        if deformer.control is None or problem(obj, deformer):
            return
        st = state(obj, deformer)
        positions, _, _ = st.rest_family.evaluate(st.rest_controls, st.faces, st.uv.astype(np.float64))
        distance = kept["distances"] = np.linalg.norm(st.rest_result - positions, axis=1)
    weights = falloff_weights(distance, settings.max_distance, settings.falloff)
    obj.data.attributes[settings.binding + "_weight"].data.foreach_set("value", weights)
    st = kept.get("state")
    if st is not None:
        st.weights = None if np.all(weights == 1.0) else weights

