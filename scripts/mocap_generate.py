#!/usr/bin/python3
"""Random motion-capture takes, written as BVH, for tests, fuzz corpora and benchmarks.

Pure Python + numpy, independent of the native library: it is the oracle the native
BVH reader (mn.bvh_read) and forward kinematics (mn.take_world_positions) are tested
against. A take is the dict of native/include/marionette/mocap/take.h:

  {'names': [str], 'parents': int32 (J,), 'offsets': float64 (J,3), 'end_sites': float64 (J,3),
   'channels': [[str]], 'channel_start': int32 (J,), 'axes': float64 (J,4),
   'frame_time': float, 'motion': float64 (F,C)}

As a module (tests: sys.path.insert(0, SOURCE/scripts); import mocap_generate):
  random_take(rng, joints=10, frames=50, ...) -> take
  write_bvh(path, take, crlf=False, indent='\\t')
  world_positions(take) -> (F, J, 3)
As a command:
  python3 scripts/mocap_generate.py --joints 31 --frames 20000 --out walk.bvh [--seed N]
"""
import argparse
import itertools

import numpy as np

ROTATION_ORDERS = [''.join(p) for p in itertools.permutations('XYZ')]  # XYZ XZY YXZ YZX ZXY ZYX
_NAME_STEMS = ['Hips', 'Spine', 'Neck', 'Head', 'LeftArm', 'RightArm', 'LeftUpLeg', 'RightLeg',
               'lhumerus', 'rfemur', 'upper_arm.L', 'mixamorig:Hand', 'Toe_R', 'Finger']


def _dfs_order(parents):
    """Depth-first preorder (children in index order): the order a BVH file lists joints."""
    children = [[] for _ in parents]
    for j, p in enumerate(parents):
        if p >= 0:
            children[p].append(j)
    order = []
    stack = [j for j, p in enumerate(parents) if p < 0][::-1]
    while stack:
        j = stack.pop()
        order.append(j)
        stack.extend(children[j][::-1])
    return order


def _smooth(rng, frames, count, amplitude, base):
    """count smooth signals over frames: base + a few sinusoids of total amplitude `amplitude`."""
    t = np.arange(frames, dtype=np.float64)[:, None]
    out = np.broadcast_to(np.asarray(base, dtype=np.float64), (count,)).copy()[None, :].repeat(frames, 0)
    weights = rng.dirichlet(np.ones(3), size=count)  # (count, 3), rows sum to 1
    for k in range(3):
        period = rng.uniform(20.0, 400.0, size=count)
        phase = rng.uniform(0.0, 2 * np.pi, size=count)
        out += amplitude * weights[:, k] * np.sin(2 * np.pi * t / period + phase)
    return out


def random_take(rng, joints=10, frames=50, roots=1, rotation_orders=None, positions='ROOT',
                end_sites=True, scale=1.0):
    """A random take: `joints` joints under `roots` roots, `frames` frames of smooth motion.

    rotation_orders: None cycles every Euler order across the joints (shuffled), a string
      ('ZXY') sets all, a list gives one per joint (in the returned, file order).
    positions: 'ROOT' position channels on roots only, 'ALL' on every joint, 'MIXED' on the
      roots and a random half of the others (mixed 3- and 6-channel joints).
    end_sites: every leaf gets an End Site (else no joint has one).
    Angles are in degrees, at most ~70 from zero, so Euler conversions stay well conditioned.
    """
    if not 1 <= roots <= joints:
        raise ValueError('need 1 <= roots <= joints')
    if positions not in ('ROOT', 'ALL', 'MIXED'):
        raise ValueError("positions must be 'ROOT', 'ALL' or 'MIXED'")
    # A random forest, parents before children; chains favoured (parent among the last few).
    parents = [-1] * roots
    for i in range(roots, joints):
        lo = 0 if rng.random() < 0.3 else max(0, i - 3)
        parents.append(int(rng.integers(lo, i)))
    order = _dfs_order(parents)
    new_index = {old: new for new, old in enumerate(order)}
    parents = np.array([new_index[parents[o]] if parents[o] >= 0 else -1 for o in order], np.int32)
    J = joints
    names = [f'{_NAME_STEMS[int(rng.integers(len(_NAME_STEMS)))]}_{j}' for j in range(J)]

    offsets = rng.uniform(-1.0, 1.0, size=(J, 3)) * scale
    offsets[parents < 0] = rng.uniform(-3.0, 3.0, size=(int((parents < 0).sum()), 3)) * scale
    is_leaf = np.ones(J, bool)
    is_leaf[parents[parents >= 0]] = False
    ends = np.full((J, 3), np.nan)
    if end_sites:
        ends[is_leaf] = rng.uniform(-1.0, 1.0, size=(int(is_leaf.sum()), 3)) * scale

    if rotation_orders is None:
        pool = (ROTATION_ORDERS * (J // 6 + 1))[:J]
        orders = [pool[i] for i in rng.permutation(J)]
    elif isinstance(rotation_orders, str):
        orders = [rotation_orders] * J
    else:
        orders = list(rotation_orders)
        if len(orders) != J:
            raise ValueError('one rotation order per joint')
    if positions == 'ROOT':
        has_pos = parents < 0
    elif positions == 'ALL':
        has_pos = np.ones(J, bool)
    else:
        has_pos = (parents < 0) | (rng.random(J) < 0.5)

    channels, channel_start, columns, c = [], [], [], 0
    for j in range(J):
        ch = (['Xposition', 'Yposition', 'Zposition'] if has_pos[j] else []) + [a + 'rotation' for a in orders[j]]
        channels.append(ch)
        channel_start.append(c)
        c += len(ch)
        if has_pos[j]:
            # Roots wander a few units; other joints wobble about their OFFSET.
            amp = (2.0 if parents[j] < 0 else 0.1) * scale
            columns.append(_smooth(rng, frames, 3, amp, offsets[j]))
        columns.append(_smooth(rng, frames, 3, rng.uniform(5.0, 30.0), rng.uniform(-40.0, 40.0, 3)))
    motion = np.concatenate(columns, axis=1) if columns else np.zeros((frames, 0))
    return {
        'names': names,
        'parents': parents,
        'offsets': offsets,
        'end_sites': ends,
        'channels': channels,
        'channel_start': np.array(channel_start, np.int32),
        'axes': np.tile(np.array([1.0, 0.0, 0.0, 0.0]), (J, 1)),
        'frame_time': float(rng.choice([1 / 30, 1 / 60, 1 / 120, 0.008333])),
        'motion': np.ascontiguousarray(motion),
    }


def _floats(values):
    return ' '.join(repr(float(v)) for v in values)


def write_bvh(path, take, crlf=False, indent='\t'):
    """Write `take` as BVH (floats at repr precision, so a reader gets them back exactly)."""
    nl = '\r\n' if crlf else '\n'
    parents = [int(p) for p in take['parents']]
    J = len(parents)
    children = [[] for _ in range(J)]
    for j, p in enumerate(parents):
        if p >= 0:
            children[p].append(j)
    lines = ['HIERARCHY']

    def joint(j, depth):
        pad = indent * depth
        lines.append(f"{pad}{'ROOT' if parents[j] < 0 else 'JOINT'} {take['names'][j]}")
        lines.append(pad + '{')
        lines.append(f"{pad}{indent}OFFSET {_floats(take['offsets'][j])}")
        ch = take['channels'][j]
        lines.append(f"{pad}{indent}CHANNELS {len(ch)}" + ''.join(' ' + c for c in ch))
        for k in children[j]:
            joint(k, depth + 1)
        end = np.asarray(take['end_sites'][j])
        if not np.isnan(end).any():
            lines.append(f'{pad}{indent}End Site')
            lines.append(f'{pad}{indent}' + '{')
            lines.append(f'{pad}{indent * 2}OFFSET {_floats(end)}')
            lines.append(f'{pad}{indent}' + '}')
        lines.append(pad + '}')

    for j in range(J):
        if parents[j] < 0:
            joint(j, 0)
    motion = np.asarray(take['motion'], dtype=np.float64)
    lines += ['MOTION', f'Frames: {motion.shape[0]}', f"Frame Time: {float(take['frame_time'])!r}"]
    with open(path, 'w', newline='') as f:
        f.write(nl.join(lines) + nl)
        for row in motion.tolist():
            f.write(' '.join(map(repr, row)) + nl)


def _axis_rotations(axis, degrees):
    """(F, 3, 3) rotations about the x, y or z axis by `degrees` (F,), on column vectors."""
    a = np.radians(degrees)
    c, s = np.cos(a), np.sin(a)
    R = np.zeros(a.shape + (3, 3))
    i = 'XYZ'.index(axis)
    j, k = (i + 1) % 3, (i + 2) % 3
    R[:, i, i] = 1.0
    R[:, j, j] = c
    R[:, k, k] = c
    R[:, k, j] = s
    R[:, j, k] = -s
    return R


def _quaternion_matrix(q):
    w, x, y, z = np.asarray(q, dtype=np.float64) / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def world_positions(take):
    """(F, J, 3) world joint positions by take.h's formula, in numpy:
    local_j = T(t_j) * C_j * R_j * C_j^-1, world_j = world_parent * local_j."""
    motion = np.asarray(take['motion'], dtype=np.float64)
    F = motion.shape[0]
    parents = [int(p) for p in take['parents']]
    J = len(parents)
    axes = np.asarray(take.get('axes', np.tile([1.0, 0, 0, 0], (J, 1))), dtype=np.float64)
    world_R = np.zeros((F, J, 3, 3))
    world_t = np.zeros((F, J, 3))
    for j in range(J):
        t = np.broadcast_to(np.asarray(take['offsets'][j], dtype=np.float64), (F, 3)).copy()
        if any(c.endswith('position') for c in take['channels'][j]):
            t[:] = 0.0
        R = np.broadcast_to(np.eye(3), (F, 3, 3)).copy()
        for k, c in enumerate(take['channels'][j]):
            col = motion[:, int(take['channel_start'][j]) + k]
            axis = 'XYZ'.index(c[0])
            if c.endswith('position'):
                t[:, axis] = col
            else:
                R = R @ _axis_rotations(c[0], col)
        C = _quaternion_matrix(axes[j])
        R = C @ R @ C.T
        p = parents[j]
        if p < 0:
            world_R[:, j], world_t[:, j] = R, t
        else:
            world_R[:, j] = world_R[:, p] @ R
            world_t[:, j] = world_t[:, p] + np.einsum('fab,fb->fa', world_R[:, p], t)
    return world_t


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--joints', type=int, default=31)
    ap.add_argument('--frames', type=int, default=20000)
    ap.add_argument('--roots', type=int, default=1)
    ap.add_argument('--positions', choices=['ROOT', 'ALL', 'MIXED'], default='ROOT')
    ap.add_argument('--rotation-order', default=None, help="one order for every joint (default: all orders)")
    ap.add_argument('--scale', type=float, default=1.0)
    ap.add_argument('--crlf', action='store_true')
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--out', required=True)
    a = ap.parse_args(argv)
    take = random_take(np.random.default_rng(a.seed), joints=a.joints, frames=a.frames, roots=a.roots,
                       rotation_orders=a.rotation_order, positions=a.positions, scale=a.scale)
    write_bvh(a.out, take, crlf=a.crlf)


if __name__ == '__main__':
    main()
