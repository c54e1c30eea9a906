"""A cage mesh as a control net: its topology, edge creases and control points,
and the OpenSubdiv / Bezier surface families built on it (cached by topology).

Catmull-Clark: the mesh's faces are the control net, Blender's edge and vertex
creases (0..1) become OpenSubdiv sharpness 10 c^2 (native.CatmullClarkCage), as
Blender's Subdivision Surface modifier maps them. Creases travel as vertex pairs
with values; a vertex crease is the pair (v, v). Bezier: the mesh must be quad grids of
(3m + 1) x (3n + 1) vertices, each split into m x n bicubic patches of 4 x 4
points sharing their border rows (Blender's Grid primitive with 3m, 3n cuts).
"""
import hashlib

import numpy as np

from .. import native
from ..stack.inputs import rest_positions

BOUNDARY_KEEP_CORNERS = {'ALL': False, 'PRESERVE_CORNERS': True}


class TopologyError(ValueError):
    pass


class Net:
    """The control net of a cage mesh: sizes, vertex lists, creases."""

    def __init__(self, mesh):
        self.vertex_count = len(mesh.vertices)
        self.sizes = np.empty(len(mesh.polygons), dtype=np.int32)
        mesh.polygons.foreach_get("loop_total", self.sizes)
        self.loops = np.empty(len(mesh.loops), dtype=np.int32)
        mesh.loops.foreach_get("vertex_index", self.loops)
        self.crease_edges, self.crease_values = creases(mesh)
        digest = hashlib.sha1()
        for a in (np.int64(self.vertex_count), self.sizes, self.loops):
            digest.update(np.ascontiguousarray(a).tobytes())
        self.topology = digest.hexdigest()  # what a binding's face indices depend on

    def crease_key(self):
        return crease_key(self.crease_edges, self.crease_values)


def creases(mesh):
    """(#E by 2 vertex pairs, #E values in 0..1) of the mesh's creased edges,
    then its creased vertices as pairs (v, v)."""
    edges = np.empty(len(mesh.edges) * 2, dtype=np.int32)
    mesh.edges.foreach_get("vertices", edges)
    crease = np.zeros(len(mesh.edges), dtype=np.float32)
    if len(mesh.edges):
        mesh.edges.foreach_get("crease", crease)
    keep = crease > 0
    pairs, values = [edges.reshape(-1, 2)[keep]], [crease[keep]]
    if len(mesh.vertex_creases) and len(mesh.vertices):
        vertex = np.zeros(len(mesh.vertices), dtype=np.float32)
        mesh.vertex_creases[0].data.foreach_get("value", vertex)
        corners = np.flatnonzero(vertex > 0).astype(np.int32)
        pairs.append(np.repeat(corners[:, None], 2, axis=1))
        values.append(vertex[corners])
    return np.concatenate(pairs), np.clip(np.concatenate(values), 0.0, 1.0).astype(np.float64)


def crease_key(edges, values):
    return hashlib.sha1(edges.tobytes() + values.tobytes()).hexdigest()


def _problem_text(ex):
    return str(ex).replace("catmull-clark cage: ", "")


_families = {}  # key -> (native surface family, patch index array or None)


def family(net, surface, boundary_smooth='ALL', crease_edges=None, crease_values=None):
    """(native family, Bezier patch indices (#P by 16) or None) for net; cached.

    crease_edges/values override the net's own (a binding keeps the creases it
    was made with). Raises TopologyError with a message for the user."""
    if crease_edges is None:
        crease_edges, crease_values = net.crease_edges, net.crease_values
    crease_edges = np.asarray(crease_edges, dtype=np.int32).reshape(-1, 2)
    crease_values = np.asarray(crease_values, dtype=np.float64).reshape(-1)
    key = (surface, net.topology, boundary_smooth if surface == 'CATMULL_CLARK' else None,
           crease_edges.tobytes() if surface == 'CATMULL_CLARK' else None,
           crease_values.tobytes() if surface == 'CATMULL_CLARK' else None)
    cached = _families.get(key)
    if cached is not None:
        return cached
    if len(net.sizes) == 0:
        raise TopologyError("the cage has no faces")
    if surface == 'BEZIER':
        patches = bezier_patches(net)
        result = (native.BezierCage(len(patches)), patches)
    else:
        try:
            corner = crease_edges[:, 0] == crease_edges[:, 1]
            fam = native.CatmullClarkCage(net.vertex_count, net.sizes, net.loops,
                                          crease_edges[~corner], crease_values[~corner],
                                          crease_edges[corner, 0], crease_values[corner],
                                          keep_corners=BOUNDARY_KEEP_CORNERS[boundary_smooth])
        except ValueError as ex:
            raise TopologyError(_problem_text(ex)) from None
        result = (fam, None)
    if len(_families) > 32:
        _families.clear()
    _families[key] = result
    return result


def controls(positions, patches):
    """The family's control points from cage vertex positions (#V by 3)."""
    return positions if patches is None else positions[patches.reshape(-1)]


def ptex_base_faces(net):
    """#ptex faces: the cage face each ptex face belongs to (a quad is one, an n-gon n)."""
    counts = np.where(net.sizes == 4, 1, net.sizes)
    return np.repeat(np.arange(len(net.sizes)), counts)


def bezier_patches(net):
    """#P by 16 vertex indices (row 4 i + j: point i along u, j along v) of the
    bicubic patches of a cage made of (3m + 1) x (3n + 1) quad grids."""
    if np.any(net.sizes != 4):
        raise TopologyError("a Bezier cage must be made of quads only (grids of 3m x 3n quads)")
    faces = net.loops.reshape(-1, 4)
    neighbours = [set() for _ in range(net.vertex_count)]
    face_sets = [[] for _ in range(net.vertex_count)]
    for fi, f in enumerate(faces):
        for k in range(4):
            a, b = int(f[k]), int(f[(k + 1) % 4])
            neighbours[a].add(b)
            neighbours[b].add(a)
            face_sets[a].append(fi)

    def share_face(a, b):
        return bool(set(face_sets[a]) & set(face_sets[b]))

    used = np.zeros(net.vertex_count, dtype=bool)
    patches = []
    corners = [v for v in range(net.vertex_count) if len(face_sets[v]) == 1]
    for start in corners:
        if used[start]:
            continue
        grid = _walk_grid(start, neighbours, share_face)
        rows, cols = grid.shape
        if used[grid].any() or len(set(grid.ravel().tolist())) != grid.size:
            raise TopologyError("a Bezier cage must be separate quad grids")
        used[grid] = True
        if (rows - 1) % 3 or (cols - 1) % 3 or rows < 4 or cols < 4:
            raise TopologyError("a Bezier cage grid needs 3m + 1 by 3n + 1 vertices; one has %d x %d"
                                % (rows, cols))
        if not _winding_matches(grid, faces):
            grid = grid.T.copy()
        for i in range(0, grid.shape[0] - 1, 3):
            for j in range(0, grid.shape[1] - 1, 3):
                patches.append(grid[i:i + 4, j:j + 4].reshape(-1))
    referenced = np.zeros(net.vertex_count, dtype=bool)
    referenced[net.loops] = True
    if not patches or np.any(referenced & ~used):
        raise TopologyError("a Bezier cage must be open quad grids of 3m x 3n quads (no closed or branching parts)")
    return np.array(patches, dtype=np.int64)


def _walk_grid(start, neighbours, share_face):
    """The vertex grid of a quad-grid component from one of its corners."""
    def row_from(prev, cur):
        row = [prev, cur]
        while True:
            nxt = [q for q in neighbours[cur] if q != prev and not share_face(prev, q)]
            if len(nxt) != 1:
                return row
            prev, cur = cur, nxt[0]
            row.append(cur)

    first = sorted(neighbours[start])
    if len(first) != 2:
        raise TopologyError("a Bezier cage grid corner must have two edges")
    row = row_from(start, first[0])
    rows = [row]
    previous = set()
    while True:
        current = set(rows[-1])
        below = []
        for v in rows[-1]:
            cand = [q for q in neighbours[v] if q not in current and q not in previous]
            if len(cand) != 1:
                below = None
                break
            below.append(cand[0])
        if below is None:
            break
        previous = current
        rows.append(below)
    lengths = {len(r) for r in rows}
    if len(lengths) != 1 or len(rows) < 2:
        raise TopologyError("a Bezier cage must be made of rectangular quad grids")
    return np.array(rows, dtype=np.int64)


def _winding_matches(grid, faces):
    """True when the face at grid[0:2, 0:2] winds (0,0) -> (1,0) -> (1,1) -> (0,1)."""
    a, b, c, d = grid[0, 0], grid[1, 0], grid[1, 1], grid[0, 1]
    for f in faces:
        if a in f and b in f and c in f and d in f:
            k = list(f).index(a)
            return f[(k + 1) % 4] == b
    return True


def positions(mesh):
    """#V by 3 float64 vertex positions of a mesh."""
    return rest_positions(mesh).astype(np.float64)
