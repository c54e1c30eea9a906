"""What the deformers read: the rest mesh with the user's shape keys mixed in,
and vertex-group weights. Both are cached per mesh and re-read only when the
mesh itself changed, never on a plain control or frame change."""
import numpy as np

from . import evaluation_context  # (a module: evaluation_context imports the cache, which imports this)


class ShapeKeyError(ValueError):
    pass


def rest_positions(mesh):
    """#V by 3 float32 vertex positions (the fast float32 foreach_get path)."""
    co = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    return co.reshape(-1, 3)


def key_positions(block):
    co = np.empty(len(block.data) * 3, dtype=np.float32)
    block.data.foreach_get("co", co)
    return co.reshape(-1, 3)


def weight_table(mesh):
    """Every vertex-group weight of mesh in one pass, as compressed rows:
    (offsets (#V+1,) int32, groups (#I,) int32, weights (#I,) float32);
    vertex v has groups[offsets[v]:offsets[v+1]] with those weights."""
    # Blender 3.4 has no bulk access to vertex-group weights; this runs only
    # when the mesh or its weights changed, never per frame.
    groups, weights = [], []
    counts = np.empty(len(mesh.vertices), dtype=np.int32)
    for v in mesh.vertices:
        elements = v.groups
        counts[v.index] = len(elements)
        for g in elements:
            groups.append(g.group)
            weights.append(g.weight)
    offsets = np.zeros(len(counts) + 1, dtype=np.int32)
    np.cumsum(counts, out=offsets[1:])
    return offsets, np.array(groups, dtype=np.int32), np.array(weights, dtype=np.float32)


def table_rows(table):
    """(#I,) int32: the vertex each entry of a weight_table belongs to."""
    offsets = table[0]
    return np.repeat(np.arange(len(offsets) - 1, dtype=np.int32), np.diff(offsets))


def group_weights(table, index, count):
    """Per-vertex weights (float32, #V) of vertex group `index` from a weight_table."""
    groups, weights = table[1], table[2]
    out = np.zeros(count, dtype=np.float32)
    hit = groups == index
    out[table_rows(table)[hit]] = weights[hit]
    return out


class MeshInputs:
    """Cached rest positions, shape-key data and weights of one mesh object."""

    def __init__(self):
        self.forget()

    def forget(self):
        self.rest = None
        self.keys = None  # {key name: #V by 3 positions}, filled as keys are needed
        self.forget_weights()

    def forget_weights(self):
        self.weights = {}
        self.table = None
        self.table_groups = None

    def rest_of(self, obj):
        if self.rest is None or len(self.rest) != len(obj.data.vertices):
            self.rest = rest_positions(obj.data)
        return self.rest

    def rest_changed(self, obj):
        """True (and the cache refreshed) when the mesh's rest positions changed."""
        current = rest_positions(obj.data)
        if self.rest is not None and current.shape == self.rest.shape and np.array_equal(current, self.rest):
            return False
        self.forget()
        self.rest = current
        return True

    def weights_of(self, obj, name, invert):
        """Weights of a vertex group as a deformer uses them, or None for "all ones"."""
        if not name:
            return None
        table = self.weight_table_of(obj)  # re-read when groups were added, removed or renamed
        if name not in self.weights:
            group = obj.vertex_groups.get(name)
            self.weights[name] = None if group is None else group_weights(table, group.index, len(obj.data.vertices))
        w = self.weights[name]
        if w is None:
            raise KeyError("vertex group %r does not exist on %s" % (name, obj.name))
        return 1.0 - w if invert else w

    def weight_table_of(self, obj):
        """The mesh's weight_table, read once until its weights change."""
        names = tuple(obj.vertex_groups.keys())
        if self.table is None or self.table_groups != names or len(self.table[0]) != len(obj.data.vertices) + 1:
            self.table, self.table_groups = weight_table(obj.data), names
            self.weights = {}
        return self.table

    def key_signature(self, obj):
        key = obj.data.shape_keys
        if key is None:
            return None
        key = evaluation_context.evaluated(key)  # animated values, in renders too
        return (key.use_relative, obj.show_only_shape_key, obj.active_shape_key_index,
                tuple((b.name, b.value, b.mute, b.vertex_group, b.relative_key.name) for b in key.key_blocks))

    def positions(self, obj):
        """The deformers' input: rest positions with the shape keys mixed, as Blender mixes them."""
        key = obj.data.shape_keys
        if key is None or len(key.key_blocks) == 0:
            return self.rest_of(obj)
        if not key.use_relative:
            raise ShapeKeyError("absolute shape keys are not supported; use relative shape keys")
        key = evaluation_context.evaluated(key)  # animated values, in renders too
        blocks = key.key_blocks
        reference = key.reference_key
        if obj.show_only_shape_key:
            active = obj.active_shape_key or reference
            return self.key_of(obj, reference.name if active.mute else active.name)
        mixed = None
        for block in blocks:
            if block == reference or block.mute or block.value == 0.0:
                continue
            delta = self.key_of(obj, block.name) - self.key_of(obj, block.relative_key.name)
            factor = np.float32(block.value)
            w = None
            if block.vertex_group in obj.vertex_groups:  # Blender ignores a missing group
                w = self.weights_of(obj, block.vertex_group, False)
            if w is not None:
                delta = delta * (factor * w)[:, None]
            else:
                delta = delta * factor
            mixed = delta if mixed is None else mixed + delta
        base = self.key_of(obj, reference.name)
        return base if mixed is None else base + mixed

    def key_of(self, obj, name):
        """#V by 3 positions of shape key `name`, read when first needed (a pinned
        or mostly-zero set of keys never reads the others)."""
        if self.keys is None:
            self.keys = {}
        if name not in self.keys:
            self.keys[name] = key_positions(obj.data.shape_keys.key_blocks[name])
        return self.keys[name]
