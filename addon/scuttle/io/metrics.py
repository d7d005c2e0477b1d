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
            # interior frames only (see above); a run that starts or ends the take keeps its end
            a = first + 1 if first > 0 else first
            b = last - 1 if last < len(feet) - 1 else last
            if b <= a:
                continue
            pts = feet[a:b + 1, leg]
            n = normals[a:b + 1, leg].mean(axis=0)
            n /= max(np.linalg.norm(n), 1e-12)
            centre = pts[(b - a) // 2]
            d = pts - centre
            d -= np.outer(d @ n, n)
            worst[leg] = max(worst[leg], float(np.linalg.norm(d, axis=1).max()))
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
