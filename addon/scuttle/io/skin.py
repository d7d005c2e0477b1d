"""A low-poly skin for an arthropod rig, as plain arrays: one tapered segment per leg bone and
ellipsoid body parts, each a separate sub-mesh bound rigidly to one bone."""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from .rig import children_of, quat_rotate

PART_BODY = 0
PART_LEG = 1
PART_NAMES = ("Body", "Legs")

_ABDOMEN = re.compile(r"abdomen|opisthosoma|gaster|abd\b|abdo", re.IGNORECASE)
_HEAD = re.compile(r"head|caput|ceph", re.IGNORECASE)
_BODY = re.compile(r"body|thorax|prosoma|torso|root|pelvis|spine", re.IGNORECASE)


@dataclass
class SkinGeometry:
    """Vertices (V, 3), polygons (list of index tuples), the bone of each vertex and each polygon's
    part (PART_BODY or PART_LEG)."""

    vertices: list = field(default_factory=list)
    polygons: list = field(default_factory=list)
    vertex_bone: list = field(default_factory=list)
    polygon_part: list = field(default_factory=list)

    def as_arrays(self) -> tuple[np.ndarray, list, np.ndarray, np.ndarray]:
        """(vertices float64 (V, 3), polygons, vertex_bone int (V,), polygon_part int (P,))."""
        return (np.array(self.vertices, dtype=np.float64).reshape(-1, 3), self.polygons,
                np.array(self.vertex_bone, dtype=np.int32),
                np.array(self.polygon_part, dtype=np.int32))

    def _add(self, verts: np.ndarray, polys: list, bone: int, part: int) -> None:
        base = len(self.vertices)
        self.vertices.extend(map(tuple, verts))
        self.vertex_bone.extend([bone] * len(verts))
        for poly in polys:
            self.polygons.append(tuple(base + i for i in poly))
            self.polygon_part.append(part)


def _frame(direction: np.ndarray, up_hint: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    # two unit vectors perpendicular to direction, the first as close to up_hint as possible
    d = direction / max(np.linalg.norm(direction), 1e-12)
    u = up_hint - d * float(up_hint @ d)
    if np.linalg.norm(u) < 1e-6:
        alt = np.array([1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        u = alt - d * float(alt @ d)
    u /= np.linalg.norm(u)
    return u, np.cross(d, u)


def tapered_segment(a: np.ndarray, b: np.ndarray, radius_a: float, radius_b: float,
                    up_hint: np.ndarray, sides: int = 6) -> tuple[np.ndarray, list]:
    """A closed prism from a to b whose cross-section shrinks from radius_a to radius_b."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    u, v = _frame(b - a, np.asarray(up_hint, dtype=np.float64))
    angles = np.linspace(0.0, 2.0 * np.pi, sides, endpoint=False)
    ring = np.outer(np.cos(angles), u) + np.outer(np.sin(angles), v)
    verts = np.concatenate([a + ring * radius_a, b + ring * radius_b])
    polys = [(i, (i + 1) % sides, sides + (i + 1) % sides, sides + i) for i in range(sides)]
    polys.append(tuple(reversed(range(sides))))
    polys.append(tuple(range(sides, 2 * sides)))
    return verts, polys


def ellipsoid(centre: np.ndarray, axes: np.ndarray, radii: tuple[float, float, float],
              segments: int = 10, rings: int = 6) -> tuple[np.ndarray, list]:
    """A low-poly UV ellipsoid: axes (3, 3) rows are its unit axes, radii their half-lengths."""
    verts = [np.asarray(centre) - axes[2] * radii[2]]
    for r in range(1, rings):
        polar = np.pi * r / rings
        z = -np.cos(polar)
        s = np.sin(polar)
        for k in range(segments):
            az = 2.0 * np.pi * k / segments
            local = np.array([s * np.cos(az) * radii[0], s * np.sin(az) * radii[1], z * radii[2]])
            verts.append(np.asarray(centre) + local @ axes)
    verts.append(np.asarray(centre) + axes[2] * radii[2])
    top = len(verts) - 1
    polys = []
    for k in range(segments):
        polys.append((0, 1 + (k + 1) % segments, 1 + k))
    for r in range(rings - 2):
        row, nxt = 1 + r * segments, 1 + (r + 1) * segments
        for k in range(segments):
            k1 = (k + 1) % segments
            polys.append((row + k, row + k1, nxt + k1, nxt + k))
    last = 1 + (rings - 2) * segments
    for k in range(segments):
        polys.append((last + k, last + (k + 1) % segments, top))
    return np.array(verts), polys


def build_skin(names: list[str], parents: list[int], world_positions: np.ndarray,
               world_rotations: np.ndarray, lengths: np.ndarray, legs: list[list[int]],
               body_forward: np.ndarray, body_up: np.ndarray) -> SkinGeometry:
    """Skin geometry in the armature's rest space.

    ``legs`` are chains of bone indices from coxa to end effector (the end effector gets no
    segment: it only marks the foot). A bone that carries legs becomes an ellipsoid spanning its
    coxae (the cephalothorax, or each thoracic segment); other body bones become ellipsoids along
    the bone (abdomen, head); thin side chains (palps, chelicerae, antennae) become tapered
    segments.
    """
    wp = np.asarray(world_positions, dtype=np.float64)
    wr = np.asarray(world_rotations, dtype=np.float64)
    forward = np.asarray(body_forward, dtype=np.float64)
    forward /= max(np.linalg.norm(forward), 1e-12)
    up = np.asarray(body_up, dtype=np.float64)
    up -= forward * float(up @ forward)
    up /= max(np.linalg.norm(up), 1e-12)
    left = np.cross(up, forward)
    skin = SkinGeometry()
    in_leg = set()
    leg_lengths = []
    carriers: dict[int, list[int]] = {}
    for chain in legs:
        in_leg.update(chain)
        points = wp[chain]
        leg_lengths.append(float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum()))
        carriers.setdefault(parents[chain[0]], []).append(chain[0])
    mean_leg = float(np.mean(leg_lengths)) if leg_lengths else float(np.max(lengths))
    coxae = np.array([wp[c[0]] for c in legs]) if legs else wp[:1]
    body_width = float(np.ptp(coxae @ left)) if legs else mean_leg * 0.3
    # leg radius from the body: thick-bodied species get thick legs
    base_radius = max(0.05 * body_width + 0.012 * mean_leg, 1e-4)

    # legs: tapered segments from each joint to the next, thinning toward the foot
    for chain, length in zip(legs, leg_lengths):
        travelled = 0.0
        for a, b in zip(chain[:-1], chain[1:]):
            seg = float(np.linalg.norm(wp[b] - wp[a]))
            if seg < 1e-9:
                continue
            t0 = travelled / max(length, 1e-12)
            t1 = (travelled + seg) / max(length, 1e-12)
            r0 = base_radius * (1.0 - 0.6 * t0)
            r1 = base_radius * (1.0 - 0.6 * t1)
            verts, polys = tapered_segment(wp[a], wp[b], r0, r1, up)
            skin._add(verts, polys, a, PART_LEG)
            travelled += seg

    # body bones and side chains
    children = children_of(parents)
    for bone in range(len(names)):
        if bone in in_leg:
            continue
        y_axis = quat_rotate(wr[bone], np.array([0.0, 1.0, 0.0]))
        if bone in carriers:
            pts = np.array([wp[c] for c in carriers[bone]] + [wp[bone]])
            along = pts @ forward
            side = pts @ left
            half_len = max(0.5 * float(np.ptp(along)) * 1.35, 0.45 * body_width * 0.6, 1e-4)
            half_wid = max(0.5 * float(np.ptp(side)) * 0.95, half_len * 0.55, 1e-4)
            half_hgt = 0.45 * min(half_len, half_wid)
            centre = np.array([along.mean(), side.mean(), 0.0])
            centre = forward * centre[0] + left * centre[1] + up * float(pts.mean(axis=0) @ up)
            verts, polys = ellipsoid(centre, np.stack([forward, left, up]),
                                     (half_len, half_wid, half_hgt))
            skin._add(verts, polys, bone, PART_BODY)
            continue
        length = float(lengths[bone])
        name = names[bone]
        if _ABDOMEN.search(name) and not children[bone] and parents[bone] >= 0:
            # a leaf abdomen has no tip to measure: make it a little longer than the prosoma
            length = max(length, 1.1 * float(np.linalg.norm(wp[bone] - wp[parents[bone]])))
        elif _HEAD.search(name) and not _ABDOMEN.search(name) and not children[bone]:
            # a leaf head (an insect's) is about a seventh of a mean leg long
            length = max(length, 0.15 * mean_leg)
        is_body_part = (_ABDOMEN.search(name) or _HEAD.search(name) or _BODY.search(name)
                        or parents[bone] < 0 or parents[bone] in carriers and not children[bone])
        if is_body_part and not re.search(r"chel|palp|fang|anten|spinn|pedicel|neck|tip|end",
                                          name, re.IGNORECASE):
            along = y_axis
            half_len = 0.5 * length
            if _ABDOMEN.search(name):
                radii = (half_len, half_len * 0.72, half_len * 0.6)
            elif _HEAD.search(name):
                radii = (half_len, half_len * 0.9, half_len * 0.7)
            else:
                radii = (half_len, half_len * 0.7, half_len * 0.5)
            axis_u, axis_v = _frame(along, up)
            side_axis = np.cross(axis_u, along)
            axes = np.stack([along, side_axis, axis_u])
            verts, polys = ellipsoid(wp[bone] + along * half_len, axes, radii)
            skin._add(verts, polys, bone, PART_BODY)
        else:
            tip = wp[bone] + y_axis * length
            radius = max(0.12 * length, 0.4 * base_radius)
            verts, polys = tapered_segment(wp[bone], tip, radius, radius * 0.5, up)
            skin._add(verts, polys, bone, PART_LEG)
    return skin
