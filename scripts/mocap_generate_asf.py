#!/usr/bin/python3
"""Random Acclaim ASF/AMC pairs, and the BVH of the same skeleton and angles, for tests.

Pure Python + numpy, independent of the native library: the oracle of the native ASF/AMC
reader (mn.asf_read). It computes everything from the Acclaim definition itself, not through
a take: a bone's rotation is C M C^-1 in the skeleton's rest axes, with C its `axis` (angles
about X, Y, Z applied in the axis order, "XYZ" = X first) and M its dof rotations in dof
order (the first listed applied first); the root's rotations apply in its `order` about fixed
axes; a bone starts at its parent's tip (children of root at the root) and its tip is
direction * length further, turned by its world rotation.

As a module (tests: sys.path.insert(0, SOURCE/scripts); import mocap_generate_asf):
  random_skeleton(rng, bones=12, scale=1.0) -> skeleton dict
  random_motion(rng, skeleton, frames=40) -> {name: (F, #dof) AMC values in dof order, degrees}
  write_asf_amc(asf_path, amc_path, skeleton, motion, bvh_path=None, radians=False, ...)
  bvh_take(skeleton, motion, rotation_orders=None, frame_time=1/120) -> take dict (identity axes)
  world_positions(skeleton, motion) -> (names, (F, J, 3) joints, (F, J, 3) bone tips)
As a command:
  python3 scripts/mocap_generate_asf.py --bones 30 --frames 2000 --asf walk.asf --amc walk.amc [--bvh walk.bvh]
"""
import argparse
import itertools
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mocap_generate import _dfs_order, write_bvh  # noqa: E402  (a plain Python BVH writer)

ORDERS = [''.join(p) for p in itertools.permutations('XYZ')]


def _rotation(axis, degrees):
    """(..., 3, 3) rotations about axis 0, 1 or 2 by `degrees`, on column vectors."""
    a = np.radians(np.asarray(degrees, dtype=np.float64))
    c, s = np.cos(a), np.sin(a)
    R = np.zeros(a.shape + (3, 3))
    j, k = (axis + 1) % 3, (axis + 2) % 3
    R[..., axis, axis] = 1.0
    R[..., j, j] = c
    R[..., k, k] = c
    R[..., k, j] = s
    R[..., j, k] = -s
    return R


def axis_matrix(angles, order):
    """An ASF `axis ax ay az ORDER`: the rotations about X, Y, Z applied in ORDER (first first)."""
    C = np.eye(3)
    for letter in order.upper():
        k = 'XYZ'.index(letter)
        C = _rotation(k, angles[k]) @ C
    return C


def dof_matrices(dof, values):
    """(F, 3, 3) M of a dof list ['rx', 'rz', ...] and its (F, #dof) values: first applied first."""
    F = values.shape[0]
    M = np.broadcast_to(np.eye(3), (F, 3, 3)).copy()
    for k, token in enumerate(dof):
        if token[0].lower() == 'r':
            M = _rotation('xyz'.index(token[1].lower()), values[:, k]) @ M
    return M


def euler_from_matrices(R, order):
    """(F, 3) angles in degrees, in the letters' order, of R = R_a(u) R_b(v) R_c(w) for order 'abc'
    (BVH's CHANNELS a b c), unwrapped frame to frame."""
    i, j, k = ('XYZ'.index(c) for c in order)
    e = 1.0 if (j - i) % 3 == 1 else -1.0  # an even permutation of XYZ
    v = np.arcsin(np.clip(e * R[:, i, k], -1.0, 1.0))
    u = np.arctan2(-e * R[:, j, k], R[:, k, k])
    w = np.arctan2(-e * R[:, i, j], R[:, i, i])
    return np.degrees(np.unwrap(np.stack([u, v, w], axis=1), axis=0))


def _smooth(rng, frames, count, amplitude, base):
    t = np.arange(frames, dtype=np.float64)[:, None]
    out = np.zeros((frames, count)) + base
    for _ in range(3):
        period = rng.uniform(20.0, 300.0, size=count)
        out += amplitude / 3 * np.sin(2 * np.pi * t / period + rng.uniform(0, 2 * np.pi, size=count))
    return out


def random_skeleton(rng, bones=12, scale=1.0):
    """A random ASF skeleton: `bones` bones under root, with random unit directions, lengths,
    axis angles and orders, and dof lists of 0 to 3 rotations in random order; the root's order
    is TX TY TZ and RX RY RZ shuffled together; joints are depth first (as BVH lists them), and
    the ASF lists the bones in a shuffled file order.
    {'names': [root, bones...], 'parents': [-1, ...] (indices into names, parents first),
     'directions': (J, 3), 'lengths': (J,), 'axis': (J, 3) degrees, 'axis_orders': [str],
     'dofs': [[str]] (root: its order tokens), 'root_position': (3,), 'file_order': [bone index]}"""
    J = bones + 1
    parents = [-1] + [int(rng.integers(max(0, i - 4) if rng.random() < 0.7 else 0, i)) for i in range(1, J)]
    # Relabel depth first (a BVH file's order, which write_bvh's motion columns follow).
    dfs = _dfs_order(parents)
    new = {old: n for n, old in enumerate(dfs)}
    parents = [new[parents[o]] if parents[o] >= 0 else -1 for o in dfs]
    directions = rng.normal(size=(J, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    directions[0] = 0.0
    lengths = rng.uniform(0.3, 2.0, size=J) * scale
    lengths[0] = 0.0
    axis = rng.uniform(-180.0, 180.0, size=(J, 3))
    axis[0] = 0.0
    axis_orders = [ORDERS[int(rng.integers(6))] for _ in range(J)]
    dofs = [list(rng.permutation(['TX', 'TY', 'TZ', 'RX', 'RY', 'RZ']))]
    for _ in range(bones):
        n = int(rng.choice([0, 1, 2, 3, 3]))
        dofs.append(list(rng.permutation(['rx', 'ry', 'rz'])[:n]))
    return {'names': ['root'] + [f'bone{j}' for j in range(1, J)], 'parents': parents,
            'directions': directions, 'lengths': lengths, 'axis': axis, 'axis_orders': axis_orders,
            'dofs': dofs, 'root_position': rng.uniform(-1.0, 1.0, 3) * scale,
            'file_order': list(rng.permutation(np.arange(1, J)))}


def random_motion(rng, skeleton, frames=40):
    """Smooth AMC values: {name: (F, #dof)} in each dof list's order, degrees (root: its order,
    translations wandering a few bone lengths)."""
    motion = {}
    scale = float(np.mean(skeleton['lengths'][1:])) if len(skeleton['lengths']) > 1 else 1.0
    for name, dof in zip(skeleton['names'], skeleton['dofs']):
        if not dof:
            continue
        cols = [_smooth(rng, frames, 1, 2.0 * scale, rng.uniform(-1, 1) * scale) if d[0] in 'tT'
                else _smooth(rng, frames, 1, rng.uniform(10.0, 40.0), rng.uniform(-30.0, 30.0)) for d in dof]
        motion[name] = np.concatenate(cols, axis=1)
    return motion


def _frames(motion):
    return next(iter(motion.values())).shape[0] if motion else 0


def local_rotations(skeleton, motion):
    """(F, J, 3, 3): root M in its order about fixed axes; bones C M C^-1."""
    F = _frames(motion)
    J = len(skeleton['names'])
    L = np.broadcast_to(np.eye(3), (F, J, 3, 3)).copy()
    for j, name in enumerate(skeleton['names']):
        if name not in motion:
            continue
        M = dof_matrices(skeleton['dofs'][j], motion[name])
        C = axis_matrix(skeleton['axis'][j], skeleton['axis_orders'][j]) if j else np.eye(3)
        L[:, j] = C @ M @ C.T
    return L


def root_translation(skeleton, motion):
    """(F, 3): the AMC's root translations offset by the ASF's root position."""
    F = _frames(motion)
    t = np.broadcast_to(np.asarray(skeleton['root_position'], dtype=np.float64), (F, 3)).copy()
    for k, token in enumerate(skeleton['dofs'][0]):
        if token[0] in 'tT':
            t[:, 'XYZ'.index(token[1].upper())] += motion['root'][:, k]
    return t


def bone_vectors(skeleton):
    return skeleton['directions'] * skeleton['lengths'][:, None]


def world_positions(skeleton, motion):
    """Acclaim forward kinematics: (names, (F, J, 3) joint positions, (F, J, 3) bone tips)."""
    L = local_rotations(skeleton, motion)
    F, J = L.shape[0], L.shape[1]
    W = np.zeros_like(L)
    P = np.zeros((F, J, 3))
    tips = np.zeros((F, J, 3))
    vec = bone_vectors(skeleton)
    for j, p in enumerate(skeleton['parents']):
        if p < 0:
            W[:, j], P[:, j] = L[:, j], root_translation(skeleton, motion)
        else:
            W[:, j] = W[:, p] @ L[:, j]
            P[:, j] = tips[:, p]  # the parent's tip (the root's tip is the root)
        tips[:, j] = P[:, j] + W[:, j] @ vec[j]
    return list(skeleton['names']), P, tips


def bvh_take(skeleton, motion, rotation_orders=None, frame_time=1 / 120):
    """The same skeleton and motion as a BVH take (identity axes): each joint's offset is its
    parent bone's direction * length, each joint with dof gets C M C^-1 as Euler angles in its
    rotation order (rotation_orders: None = a random-looking cycle through all six, a string
    for all, or a list per joint), the root gets position channels. Joints in skeleton order."""
    names, parents = skeleton['names'], skeleton['parents']
    J = len(names)
    if rotation_orders is None:
        orders = [ORDERS[(5 * j + 2) % 6] for j in range(J)]
    elif isinstance(rotation_orders, str):
        orders = [rotation_orders] * J
    else:
        orders = list(rotation_orders)
    vec = bone_vectors(skeleton)
    offsets = np.zeros((J, 3))
    offsets[0] = skeleton['root_position']
    ends = np.full((J, 3), np.nan)
    has_child = np.zeros(J, bool)
    for j, p in enumerate(parents):
        if p >= 0:
            has_child[p] = True
            offsets[j] = vec[p]
    for j in range(1, J):
        if not has_child[j]:
            ends[j] = vec[j]
    L = local_rotations(skeleton, motion)
    F = L.shape[0]
    channels, starts, columns, c = [], [], [], 0
    for j, name in enumerate(names):
        ch = []
        if j == 0:
            ch = ['Xposition', 'Yposition', 'Zposition']
            columns.append(root_translation(skeleton, motion))
        if name in motion and any(d[0] in 'rR' for d in skeleton['dofs'][j]):
            ch += [a + 'rotation' for a in orders[j]]
            columns.append(euler_from_matrices(L[:, j], orders[j]))
        channels.append(ch)
        starts.append(c)
        c += len(ch)
    return {'names': list(names), 'parents': np.array(parents, np.int32), 'offsets': offsets,
            'end_sites': ends, 'channels': channels, 'channel_start': np.array(starts, np.int32),
            'axes': np.tile([1.0, 0.0, 0.0, 0.0], (J, 1)), 'frame_time': float(frame_time),
            'motion': np.ascontiguousarray(np.concatenate(columns, axis=1) if columns else np.zeros((F, 0)))}


def _num(x):
    return repr(float(x))


def write_asf_amc(asf_path, amc_path, skeleton, motion, bvh_path=None, radians=False, amc_header=None,
                  crlf=False, rotation_orders=None, frame_time=1 / 120, length_unit=0.45):
    """Write the skeleton as ASF (bones in skeleton['file_order'], angles in deg or rad as
    `radians` says), the motion as AMC (amc_header: None = the ASF's unit, else ':DEGREES' or
    ':RADIANS' with values to match), and with bvh_path the BVH of the same (bvh_take)."""
    nl = '\r\n' if crlf else '\n'
    to_unit = np.radians if radians else (lambda a: np.asarray(a, dtype=np.float64))
    names, parents = skeleton['names'], skeleton['parents']
    root_dof = skeleton['dofs'][0]
    lines = ['# generated by scripts/mocap_generate_asf.py', ':version 1.10', ':name generated', ':units',
             '  mass 1.0', f'  length {length_unit!r}', f"  angle {'rad' if radians else 'deg'}",
             ':documentation', '  A random skeleton: random axes, dof lists and file order.', ':root',
             '   order ' + ' '.join(root_dof), '   axis XYZ',
             '   position ' + ' '.join(map(_num, skeleton['root_position'])), '   orientation 0 0 0', ':bonedata']
    for b in skeleton['file_order']:
        b = int(b)
        lines += ['  begin', f'     id {b}', f'     name {names[b]}',
                  '     direction ' + ' '.join(map(_num, skeleton['directions'][b])),
                  f"     length {_num(skeleton['lengths'][b])}",
                  '     axis ' + ' '.join(map(_num, to_unit(skeleton['axis'][b]))) + ' ' + skeleton['axis_orders'][b]]
        dof = skeleton['dofs'][b]
        if dof:
            lines.append('    dof ' + ' '.join(dof))
            limits = [f"({_num(to_unit(-180.0))} {_num(to_unit(180.0))})" for _ in dof]
            lines.append('    limits ' + limits[0])
            lines += ['           ' + lim for lim in limits[1:]]
        lines.append('  end')
    lines += [':hierarchy', '  begin']
    children = {}
    for j, p in enumerate(parents):
        if p >= 0:
            children.setdefault(p, []).append(j)
    for p in sorted(children, key=lambda p: -p):  # any line order will do
        lines.append('    ' + ' '.join(names[k] for k in [p] + children[p]))
    lines += ['  end']
    with open(asf_path, 'w', newline='') as f:
        f.write(nl.join(lines) + nl)

    amc_radians = radians if amc_header is None else amc_header.upper() == ':RADIANS'
    F = _frames(motion)
    out = [f'#!OML:ASF {os.path.basename(asf_path)}', ':FULLY-SPECIFIED']
    if amc_header is not None:
        out.append(amc_header)
    with open(amc_path, 'w', newline='') as f:
        f.write(nl.join(out) + nl)
        order = [names[0]] + [names[int(b)] for b in skeleton['file_order']]
        for i in range(F):
            rows = [str(i + 1)]
            for name in order:
                if name not in motion:
                    continue
                j = names.index(name)
                vals = [v if d[0] in 'tT' or not amc_radians else np.radians(v)
                        for d, v in zip(skeleton['dofs'][j], motion[name][i])]
                rows.append(name + ' ' + ' '.join(map(_num, vals)))
            f.write(nl.join(rows) + nl)
    if bvh_path:
        write_bvh(bvh_path, bvh_take(skeleton, motion, rotation_orders, frame_time), crlf=crlf)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--bones', type=int, default=30)
    ap.add_argument('--frames', type=int, default=2000)
    ap.add_argument('--scale', type=float, default=1.0)
    ap.add_argument('--radians', action='store_true')
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--asf', required=True)
    ap.add_argument('--amc', required=True)
    ap.add_argument('--bvh')
    a = ap.parse_args(argv)
    rng = np.random.default_rng(a.seed)
    skeleton = random_skeleton(rng, a.bones, a.scale)
    write_asf_amc(a.asf, a.amc, skeleton, random_motion(rng, skeleton, a.frames), bvh_path=a.bvh, radians=a.radians)


if __name__ == '__main__':
    main()
