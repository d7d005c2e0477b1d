"""Rig math without Blender: quaternions (w, x, y, z), rest frames, bone lengths and leg guesses."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of quaternion arrays (..., 4), scalar first."""
    aw, ax, ay, az = np.moveaxis(np.asarray(a, dtype=np.float64), -1, 0)
    bw, bx, by, bz = np.moveaxis(np.asarray(b, dtype=np.float64), -1, 0)
    return np.stack([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw], axis=-1)


def quat_conj(q: np.ndarray) -> np.ndarray:
    """Conjugate (the inverse of a unit quaternion)."""
    q = np.array(q, dtype=np.float64)
    q[..., 1:] *= -1.0
    return q


def quat_normalize(q: np.ndarray) -> np.ndarray:
    """Unit quaternions; zero rows become the identity."""
    q = np.asarray(q, dtype=np.float64)
    norm = np.linalg.norm(q, axis=-1, keepdims=True)
    out = np.where(norm > 1e-12, q / np.where(norm > 1e-12, norm, 1.0), 0.0)
    out[..., 0] = np.where(norm[..., 0] > 1e-12, out[..., 0], 1.0)
    return out


def quat_rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotates vectors (..., 3) by unit quaternions (..., 4)."""
    q = np.asarray(q, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    u = q[..., 1:]
    t = 2.0 * np.cross(u, v)
    return v + q[..., :1] * t + np.cross(u, t)


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """3x3 rotation matrices (..., 3, 3) of unit quaternions (..., 4)."""
    w, x, y, z = np.moveaxis(np.asarray(q, dtype=np.float64), -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def matrix_to_quat(m: np.ndarray) -> np.ndarray:
    """Unit quaternions (w >= 0) of rotation matrices (..., 3, 3), robust on every branch."""
    m = np.asarray(m, dtype=np.float64)
    shape = m.shape[:-2]
    m = m.reshape(-1, 3, 3)
    out = np.empty((m.shape[0], 4))
    for i, r in enumerate(m):
        tr = r[0, 0] + r[1, 1] + r[2, 2]
        if tr > 0:
            s = np.sqrt(tr + 1.0) * 2
            q = (0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s,
                 (r[1, 0] - r[0, 1]) / s)
        elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
            s = np.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2]) * 2
            q = ((r[2, 1] - r[1, 2]) / s, 0.25 * s, (r[0, 1] + r[1, 0]) / s,
                 (r[0, 2] + r[2, 0]) / s)
        elif r[1, 1] > r[2, 2]:
            s = np.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2]) * 2
            q = ((r[0, 2] - r[2, 0]) / s, (r[0, 1] + r[1, 0]) / s, 0.25 * s,
                 (r[1, 2] + r[2, 1]) / s)
        else:
            s = np.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1]) * 2
            q = ((r[1, 0] - r[0, 1]) / s, (r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s,
                 0.25 * s)
        out[i] = q
    out = quat_normalize(out)
    out[out[:, 0] < 0] *= -1.0
    return out.reshape(shape + (4,))


def make_hemisphere_continuous(q: np.ndarray, axis: int = 0) -> np.ndarray:
    """Flips signs along ``axis`` so consecutive quaternions lie in the same hemisphere.

    q and -q are the same rotation, but keyframes interpolate component-wise, so a sign flip
    between two frames would swing the bone through a full turn.
    """
    q = np.array(q, dtype=np.float64)
    moved = np.moveaxis(q, axis, 0)
    if moved.shape[0] < 2:
        return q
    # each quaternion's sign relative to the one before, carried down the whole run at once
    steps = np.where(np.sum(moved[1:] * moved[:-1], axis=-1) < 0, -1.0, 1.0)
    signs = np.cumprod(np.concatenate([np.ones_like(steps[:1]), steps]), axis=0)
    moved *= signs[..., None]
    return q


def parents_first(parents: list[int]) -> list[int]:
    """Bone indices ordered so that every parent comes before its children."""
    count = len(parents)
    order: list[int] = []
    state = [0] * count

    def visit(i: int) -> None:
        # iterative to stay safe on deep chains
        stack = [i]
        while stack:
            j = stack[-1]
            if state[j] == 2:
                stack.pop()
                continue
            p = parents[j]
            if p >= 0 and state[p] != 2:
                if state[p] == 1:
                    raise ValueError(f"bone hierarchy has a cycle through bone {p}")
                state[j] = 1
                stack.append(p)
                continue
            state[j] = 2
            order.append(j)
            stack.pop()

    for i in range(count):
        if state[i] == 0:
            visit(i)
    return order


def world_frames(parents: list[int], positions: np.ndarray,
                 rotations: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World (skeleton-frame) rest positions (n, 3) and rotations (n, 4) from parent-local ones."""
    positions = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    rotations = quat_normalize(np.asarray(rotations, dtype=np.float64).reshape(-1, 4))
    wp = np.zeros_like(positions)
    wr = np.zeros_like(rotations)
    for i in parents_first(parents):
        p = parents[i]
        if p < 0:
            wp[i] = positions[i]
            wr[i] = rotations[i]
        else:
            wp[i] = wp[p] + quat_rotate(wr[p], positions[i])
            wr[i] = quat_normalize(quat_mul(wr[p], rotations[i]))
    return wp, wr


def local_frames(parents: list[int], world_positions: np.ndarray,
                 world_rotations: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Parent-local positions and rotations from world ones (the inverse of world_frames)."""
    wp = np.asarray(world_positions, dtype=np.float64).reshape(-1, 3)
    wr = quat_normalize(np.asarray(world_rotations, dtype=np.float64).reshape(-1, 4))
    lp = np.zeros_like(wp)
    lr = np.zeros_like(wr)
    for i, p in enumerate(parents):
        if p < 0:
            lp[i] = wp[i]
            lr[i] = wr[i]
        else:
            inv = quat_conj(wr[p])
            lp[i] = quat_rotate(inv, wp[i] - wp[p])
            lr[i] = quat_normalize(quat_mul(inv, wr[i]))
    lr[lr[:, 0] < 0] *= -1.0
    return lp, lr


def children_of(parents: list[int]) -> list[list[int]]:
    """Children lists per bone."""
    children: list[list[int]] = [[] for _ in parents]
    for i, p in enumerate(parents):
        if p >= 0:
            children[p].append(i)
    return children


def bone_lengths(parents: list[int], world_positions: np.ndarray, world_rotations: np.ndarray,
                 minimum_fraction: float = 0.02) -> np.ndarray:
    """Display lengths for Blender bones (which cannot have zero length).

    A bone reaches to its children: the longest projection of a child's offset on the bone's +Y
    (Blender's bone axis), else the longest child distance; a leaf gets 40 % of the distance to
    its parent. No bone is shorter than ``minimum_fraction`` of the skeleton's extent.
    """
    wp = np.asarray(world_positions, dtype=np.float64)
    y_axes = quat_rotate(world_rotations, np.tile([0.0, 1.0, 0.0], (len(parents), 1)))
    extent = float(np.max(np.ptp(wp, axis=0))) if len(parents) > 1 else 1.0
    floor = max(extent * minimum_fraction, 1e-4)
    children = children_of(parents)
    lengths = np.zeros(len(parents))
    for i in range(len(parents)):
        if children[i]:
            offsets = wp[children[i]] - wp[i]
            along = offsets @ y_axes[i]
            best = float(along.max())
            if best < 0.25 * float(np.linalg.norm(offsets, axis=1).max()):
                best = float(np.linalg.norm(offsets, axis=1).max())
            lengths[i] = best
        elif parents[i] >= 0:
            lengths[i] = 0.4 * float(np.linalg.norm(wp[i] - wp[parents[i]]))
    return np.maximum(lengths, floor)


@dataclass
class LegChain:
    """A leg as a chain of bone indices from coxa to end effector."""

    name: str
    bones: list[int]


def leaf_chains(parents: list[int], minimum_bones: int = 3) -> list[list[int]]:
    """Unbranched chains that end in a leaf, walked up to the first branching bone (excluded)."""
    children = children_of(parents)
    chains = []
    for leaf, kids in enumerate(children):
        if kids:
            continue
        chain = [leaf]
        bone = parents[leaf]
        while bone >= 0 and len(children[bone]) == 1 and parents[bone] >= 0:
            chain.append(bone)
            bone = parents[bone]
        if bone >= 0 and len(children[bone]) == 1 and parents[bone] < 0:
            chain.append(bone)
        chain.reverse()
        if len(chain) >= minimum_bones:
            chains.append(chain)
    return chains


def describe_skeleton(names: list[str], parents: list[int]) -> str:
    """A one-line summary of a hierarchy for error messages: bone count, roots, leaf chains."""
    roots = [names[i] for i, p in enumerate(parents) if p < 0]
    chains = leaf_chains(parents, minimum_bones=1)
    lengths = sorted((len(c) for c in chains), reverse=True)
    leaves = [names[c[-1]] for c in chains][:8]
    more = "" if len(chains) <= 8 else f", ... ({len(chains)} in all)"
    return (f"{len(names)} bones, roots [{', '.join(roots)}], {len(chains)} leaf chains of "
            f"lengths {lengths[:8]} ending in [{', '.join(leaves)}{more}]")


_AXES = {"+X": (1, 0, 0), "-X": (-1, 0, 0), "+Y": (0, 1, 0), "-Y": (0, -1, 0),
         "+Z": (0, 0, 1), "-Z": (0, 0, -1)}


def axis_change(up: str = "+Y", forward: str = "-Z") -> np.ndarray:
    """The rotation C taking a file's axes to the core's: file up -> +Z, file forward -> +Y
    (right-handed). OGRE's default (+Y up, -Z forward) gives (x, y, z) -> (x, -z, y)."""
    try:
        u = np.array(_AXES[up.upper() if up[0] in "+-" else "+" + up.upper()], dtype=np.float64)
        f = np.array(_AXES[forward.upper() if forward[0] in "+-" else "+" + forward.upper()],
                     dtype=np.float64)
    except (KeyError, IndexError):
        raise ValueError(f"bad axes up={up!r} forward={forward!r}") from None
    if abs(float(u @ f)) > 0.5:
        raise ValueError(f"up {up} and forward {forward} are the same axis")
    return np.stack([np.cross(f, u), f, u])


def bone_axes_quat(up: str = "+Y", forward: str = "-Z") -> np.ndarray:
    """The fixed local rotation K between a core bone frame and its Blender bone (whose +Y runs
    along the bone): Blender rest = core rest * K, as K maps the file's bone axis +Y onto the
    core's (+Z for OGRE files). Pose rotations convert as q_blender = K^-1 q_core K."""
    return matrix_to_quat(axis_change(up, forward))
