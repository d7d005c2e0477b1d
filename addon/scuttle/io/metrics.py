"""Quality metrics of a baked walk, computed from sampled bone positions (no core output used).

Inputs are per-frame samples: foot points (F, L, 3), each foot's height over the surface below it
and that surface's normal, and points along every leg with their depth under the surface.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


def runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Maximal runs of True in a 1-D mask as (first, last) inclusive index pairs."""
    m = np.asarray(mask, dtype=bool).astype(np.int8)
    edges = np.diff(np.concatenate([[0], m, [0]]))
    starts = np.flatnonzero(edges == 1)
    ends = np.flatnonzero(edges == -1) - 1
    return list(zip(starts.tolist(), ends.tolist()))


@dataclass
class WalkQuality:
    """Summary of a baked walk; lengths in metres, fractions of the leg length where named so."""

    leg_lengths: np.ndarray
    contact_offset: np.ndarray          # per leg: lowest height the foot reaches over the surface
    max_slide: np.ndarray               # per leg: worst tangential drift inside one planted run
    max_slide_fraction: float           # worst of max_slide / leg length
    max_depth: float                    # deepest leg point under the surface
    max_depth_fraction: float           # the same over the leg length
    min_planted: int                    # fewest feet planted in any frame
    planted_per_frame: np.ndarray
    runs_per_leg: list[int] = field(default_factory=list)

    def as_dict(self) -> dict:
        """Plain numbers for printing and JSON."""
        return {
            "max_slide_fraction": float(self.max_slide_fraction),
            "max_depth_fraction": float(self.max_depth_fraction),
            "max_depth_m": float(self.max_depth),
            "min_planted": int(self.min_planted),
            "contact_offset_max_m": float(np.max(self.contact_offset)),
            "runs_per_leg": list(self.runs_per_leg),
        }


def contact_mask(heights: np.ndarray, leg_lengths: np.ndarray,
                 tolerance_fraction: float = 0.01) -> tuple[np.ndarray, np.ndarray]:
    """Which feet touch the surface: height within ``tolerance_fraction`` of the leg length of
    the lowest height that foot reaches over the surface in the take (its resting offset, e.g. a
    foot pad radius; zero when the foot ever goes below the surface).

    Returns (mask (F, L), offsets (L,)).
    """
    h = np.asarray(heights, dtype=np.float64)
    offsets = np.maximum(h.min(axis=0), 0.0)
    tolerance = tolerance_fraction * np.asarray(leg_lengths)
    # a foot pushed into the surface is not planted (and is caught as a depth failure)
    return np.abs(h - offsets) <= tolerance, offsets


def run_drift(feet: np.ndarray, normals: np.ndarray, leg: int, first: int,
              last: int) -> float | None:
    """The drift along the surface of leg's foot over the contact run of frames first..last (see
    tangential_slide), or None for a run with no interior frames to measure."""
    # interior frames only; a run that starts or ends the take keeps its end
    a = first + 1 if first > 0 else first
    b = last - 1 if last < len(feet) - 1 else last
    if b <= a:
        return None
    pts = feet[a:b + 1, leg]
    n = normals[a:b + 1, leg].mean(axis=0)
    n /= max(np.linalg.norm(n), 1e-12)
    d = pts - pts[(b - a) // 2]
    d -= np.outer(d @ n, n)
    return float(np.linalg.norm(d, axis=1).max())


def tangential_slide(feet: np.ndarray, normals: np.ndarray,
                     mask: np.ndarray) -> tuple[np.ndarray, list[int]]:
    """Per leg, the largest drift of a planted foot along the surface within one contact run.

    A foot is planted on the frames of a contact run whose neighbours are in contact too: the
    run's first frame is the landing (the foot is still arriving) and its last the lift-off, so
    drift is measured over the run without them, from the foot's position at the middle of the
    run, with the component along the run's mean surface normal removed.
    """
    feet = np.asarray(feet, dtype=np.float64)
    normals = np.asarray(normals, dtype=np.float64)
    legs = feet.shape[1]
    worst = np.zeros(legs)
    counts = []
    for leg in range(legs):
        leg_runs = [r for r in runs(mask[:, leg]) if r[1] > r[0]]
        counts.append(len(leg_runs))
        for first, last in leg_runs:
            drift = run_drift(feet, normals, leg, first, last)
            if drift is not None:
                worst[leg] = max(worst[leg], drift)
    return worst, counts


def walk_quality(feet: np.ndarray, foot_heights: np.ndarray, foot_normals: np.ndarray,
                 leg_point_depths: np.ndarray, leg_lengths: np.ndarray,
                 tolerance_fraction: float = 0.01) -> WalkQuality:
    """Measures a walk: feet (F, L, 3), foot_heights (F, L), foot_normals (F, L, 3),
    leg_point_depths (F, L, K) (>= 0, how far each sampled leg point is under the surface) and
    leg_lengths (L,)."""
    lengths = np.asarray(leg_lengths, dtype=np.float64)
    mask, offsets = contact_mask(foot_heights, lengths, tolerance_fraction)
    slide, counts = tangential_slide(feet, foot_normals, mask)
    depths = np.asarray(leg_point_depths, dtype=np.float64)
    per_leg_depth = depths.max(axis=(0, 2)) if depths.size else np.zeros(len(lengths))
    planted = mask.sum(axis=1)
    return WalkQuality(
        leg_lengths=lengths,
        contact_offset=offsets,
        max_slide=slide,
        max_slide_fraction=float(np.max(slide / lengths)),
        max_depth=float(per_leg_depth.max()),
        max_depth_fraction=float(np.max(per_leg_depth / lengths)),
        min_planted=int(planted.min()),
        planted_per_frame=planted,
        runs_per_leg=counts,
    )


# scenario metrics ---------------------------------------------------------------------------------
# The scenario suite (tests/blender/test_scenarios.py) measures every species on every scene with
# the functions below; all inputs are samples of the baked keyframes, never the core's output.

def rotation_steps(rotations: np.ndarray) -> np.ndarray:
    """Angle in radians each rotation turns between consecutive frames: rotations are (F, B, 3, 3)
    matrices (columns normalised first, so a scaled bone still gives its rotation); returns
    (F - 1, B). The angle of R_prev^T R comes from atan2(|sin|, cos), exact at small angles."""
    r = np.asarray(rotations, dtype=np.float64)
    r = r / np.maximum(np.linalg.norm(r, axis=-2, keepdims=True), 1e-12)
    rel = np.einsum("...ji,...jk->...ik", r[:-1], r[1:])
    cos = rel[..., 0, 0] + rel[..., 1, 1] + rel[..., 2, 2] - 1.0
    sin = np.linalg.norm(np.stack([rel[..., 2, 1] - rel[..., 1, 2], rel[..., 0, 2] - rel[..., 2, 0],
                                   rel[..., 1, 0] - rel[..., 0, 1]], axis=-1), axis=-1)
    return np.arctan2(sin, cos)


def goal_reach(root: np.ndarray, goal, radius: float) -> dict:
    """When the body (root points (F, 3)) first comes within ``radius`` of the goal: frame index
    (None if never), the closest and the final distance."""
    distance = np.linalg.norm(np.asarray(root, dtype=np.float64) - np.asarray(goal), axis=1)
    inside = np.flatnonzero(distance <= radius)
    return {"first_index": int(inside[0]) if inside.size else None,
            "min_distance": float(distance.min()), "final_distance": float(distance[-1])}


def up_alignment(up: np.ndarray, normals: np.ndarray, settle_frames: int,
                 jump_degrees: float = 45.0, min_fraction: float = 0.25,
                 on_face: np.ndarray | None = None) -> dict:
    """How well the body's up axis follows the surface under it.

    ``up`` (F, 3) is the body's up axis and ``normals`` (F, 3) the normal of the surface point
    nearest to the body at each frame. The angle between them is taken per frame. A transition
    is a frame where the surface's normal turns by more than ``jump_degrees`` from the previous
    frame (the body moved onto another surface: a wall, a riser, a ceiling). With ``on_face``
    (F,), whether the nearest point lies inside a face rather than on an edge or a corner, that
    normal is the one of the last face the body was over: the mean normal over an edge between
    faces 90 degrees apart lies exactly 45 degrees from both, and whether a turn onto or off it
    counted would otherwise be down to rounding. The take is cut into segments
    at transitions; each segment's first ``settle_frames`` frames (the time the body is given to
    turn) are left out and the rest averaged. ``worst`` is the largest of those segment means;
    when fewer than ``min_fraction`` of the frames are left after settling (a body that keeps
    hovering at an edge), ``worst`` is the mean over every frame instead.
    Returns degrees: worst, mean (every frame), the per-frame angles, the transitions and the
    number of frames averaged.
    """
    up = np.asarray(up, dtype=np.float64)
    n = np.asarray(normals, dtype=np.float64)
    up = up / np.maximum(np.linalg.norm(up, axis=1, keepdims=True), 1e-12)
    n = n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    angle = np.degrees(np.arccos(np.clip(np.sum(up * n, axis=1), -1.0, 1.0)))
    faces = n
    if on_face is not None:
        # over an edge or a corner, the face the body was last over
        last_face = np.maximum.accumulate(np.where(on_face, np.arange(len(n)), 0))
        faces = n[last_face]
    turn = np.degrees(np.arccos(np.clip(np.sum(faces[1:] * faces[:-1], axis=1), -1.0, 1.0)))
    transitions = (np.flatnonzero(turn > jump_degrees) + 1).tolist()
    bounds = [0] + transitions + [len(angle)]
    means, used = [], 0
    for a, b in zip(bounds[:-1], bounds[1:]):
        first = a + settle_frames if a > 0 else a
        if first < b:
            means.append(float(angle[first:b].mean()))
            used += b - first
    mean = float(angle.mean())
    worst = max(means) if means and used >= min_fraction * len(angle) else mean
    return {"worst": worst, "mean": mean, "angles": angle, "transitions": transitions,
            "frames_used": used}


@dataclass
class Check:
    """One metric of one scenario cell: its value, the threshold and whether it passes."""

    value: float
    threshold: float
    passed: bool
    unit: str
    detail: str

    def as_dict(self) -> dict:
        """Plain values for JSON."""
        return {"value": float(self.value), "threshold": float(self.threshold),
                "passed": bool(self.passed), "unit": self.unit, "detail": self.detail}


SCENARIO_METRICS = ("goal", "slip", "depth", "surface", "upright", "planted", "rotation")
"""The scenario suite's metrics, in table order."""

SCENARIO_METRIC_TEXT = {
    "goal": "goal: closest distance of the body root to the goal (m); passes within arrive "
            "radius + tolerance",
    "slip": "slip: worst drift of a planted foot along the surface, % of its leg length (< 1 %)",
    "depth": "depth: deepest leg or body point inside the geometry, % of the leg length (< 1 %)",
    "surface": "surface: farthest the body root gets from the nearest surface, in rest heights "
               "(< 3)",
    "upright": "upright: worst mean angle between the body's up and the nearest surface's "
               "normal over a segment between transitions, after settling (degrees, < 30)",
    "planted": "planted: fewest feet planted in any frame / number of feet (at least half)",
    "rotation": "rotation: largest turn of any bone between two frames (degrees, < 30)",
}


def scenario_checks(samples: dict, goal, arrive_radius: float, goal_tolerance: float,
                    rest_height: float, fps: float, settle_seconds: float) -> dict:
    """Every scenario metric of one baked take, as {metric: Check}.

    ``samples`` holds: feet (F, L, 3), foot_heights (F, L), foot_normals (F, L, 3), leg_depths
    (F, L, K), body_depths (F, P), root (F, 3), root_up (F, 3), root_distance (F,) (signed
    distance of the root to the nearest surface), root_normal (F, 3), rotations (F, B, 3, 3)
    (each bone relative to its parent, the root relative to the armature), bone_names (B,) and
    leg_lengths (L,), and optionally root_on_face (F,) (whether the root's nearest surface point
    lies inside a face, see up_alignment). Lengths in world units.
    """
    lengths = np.asarray(samples["leg_lengths"], dtype=np.float64)
    q = walk_quality(samples["feet"], samples["foot_heights"], samples["foot_normals"],
                     samples["leg_depths"], lengths)
    checks = {}
    frames = len(samples["root"])

    reach = goal_reach(samples["root"], goal, arrive_radius + goal_tolerance)
    first = reach["first_index"]
    checks["goal"] = Check(
        reach["min_distance"], arrive_radius + goal_tolerance, first is not None, "m",
        (f"within at {first / fps:.2f} s" if first is not None else "never within")
        + f", final {reach['final_distance']:.3f} m")

    worst_leg = int(np.argmax(q.max_slide / lengths))
    checks["slip"] = Check(100 * q.max_slide_fraction, 1.0, q.max_slide_fraction < 0.01, "%",
                           f"leg {worst_leg}: {q.max_slide[worst_leg] * 1000:.2f} mm; "
                           f"stances per leg {min(q.runs_per_leg)}-{max(q.runs_per_leg)}")

    body = np.asarray(samples["body_depths"], dtype=np.float64)
    body_depth = float(body.max()) if body.size else 0.0
    body_fraction = body_depth / float(lengths.mean())
    depth_fraction = max(q.max_depth_fraction, body_fraction)
    where = "a leg" if q.max_depth_fraction >= body_fraction else "the body"
    checks["depth"] = Check(100 * depth_fraction, 1.0, depth_fraction < 0.01, "%",
                            f"{where}, {max(q.max_depth, body_depth) * 1000:.2f} mm")

    distance = np.abs(np.asarray(samples["root_distance"], dtype=np.float64))
    far = int(np.argmax(distance))
    ratio = float(distance[far] / rest_height)
    checks["surface"] = Check(ratio, 3.0, ratio < 3.0, "x",
                              f"{distance[far] * 1000:.1f} mm at {far / fps:.2f} s; rest "
                              f"height {rest_height * 1000:.1f} mm")

    align = up_alignment(samples["root_up"], samples["root_normal"],
                         int(round(settle_seconds * fps)), on_face=samples.get("root_on_face"))
    checks["upright"] = Check(align["worst"], 30.0, align["worst"] < 30.0, "deg",
                              f"mean {align['mean']:.1f} deg, {len(align['transitions'])} "
                              f"transitions, {align['frames_used']}/{frames} frames")

    legs = lengths.size
    checks["planted"] = Check(q.min_planted, legs / 2, q.min_planted >= legs / 2, "feet",
                              f"of {legs}, fewest at {int(np.argmin(q.planted_per_frame)) / fps:.2f}"
                              " s")

    steps = np.degrees(rotation_steps(samples["rotations"]))
    frame, bone = np.unravel_index(int(np.argmax(steps)), steps.shape) if steps.size else (0, 0)
    worst = float(steps[frame, bone]) if steps.size else 0.0
    checks["rotation"] = Check(worst, 30.0, worst < 30.0, "deg",
                               f"{samples['bone_names'][bone]} at {(frame + 1) / fps:.2f} s")
    return checks
