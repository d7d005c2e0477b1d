"""Steering inputs: goal points, headings on a surface, and following a path polyline."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def parse_vector(text: str, what: str = "point") -> tuple[float, float, float]:
    """Parses ``X,Y,Z`` into a tuple; ValueError naming ``what`` otherwise."""
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != 3:
        raise ValueError(f"{what} '{text}' is not X,Y,Z")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise ValueError(f"{what} '{text}' is not X,Y,Z (numbers)") from None
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f"{what} '{text}' has a non-finite coordinate")
    return values  # type: ignore[return-value]


def looks_like_vector(text: str) -> bool:
    """True when text has the shape of ``X,Y,Z`` (three comma-separated fields)."""
    return text.count(",") == 2


def parse_frames(text: str) -> tuple[int, int]:
    """Parses ``A-B`` (integers, B > A) into (A, B); ValueError otherwise."""
    body = text.strip()
    # allow negative start frames: split on the last '-' that follows a digit
    cut = -1
    for i in range(1, len(body)):
        if body[i] == "-" and body[i - 1].isdigit():
            cut = i
            break
    if cut < 0:
        raise ValueError(f"frame range '{text}' is not A-B")
    try:
        start, end = int(body[:cut]), int(body[cut + 1:])
    except ValueError:
        raise ValueError(f"frame range '{text}' is not A-B (integers)") from None
    check_frame_range(start, end)
    return start, end


def check_frame_range(start: int, end: int) -> None:
    """Raises ValueError unless the range has at least one step (end > start)."""
    if end <= start:
        raise ValueError(f"frame range {start}-{end} has zero length: the end frame must be "
                         "after the start frame")


def heading_direction(normal: tuple[float, float, float], heading_deg: float) -> np.ndarray:
    """Unit direction on the plane of ``normal``: world +X projected onto it (world +Y where +X is
    parallel to the normal), turned counter-clockwise about the normal by ``heading_deg``."""
    n = np.asarray(normal, dtype=np.float64)
    n = n / max(np.linalg.norm(n), 1e-12)
    ref = np.array([1.0, 0.0, 0.0])
    x = ref - n * float(ref @ n)
    if np.linalg.norm(x) < 1e-6:
        ref = np.array([0.0, 1.0, 0.0])
        x = ref - n * float(ref @ n)
    x /= np.linalg.norm(x)
    y = np.cross(n, x)
    a = math.radians(heading_deg)
    return x * math.cos(a) + y * math.sin(a)


@dataclass
class PathFollower:
    """Carrot following along a polyline: the goal is the path point ``lookahead`` metres ahead of
    the point of the path nearest to the creature (never going back), the end point at the end."""

    points: np.ndarray
    lookahead: float
    _progress: float = 0.0

    def __post_init__(self) -> None:
        pts = np.asarray(self.points, dtype=np.float64).reshape(-1, 3)
        keep = np.concatenate([[True], np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-9])
        pts = pts[keep]
        if len(pts) < 2:
            raise ValueError("path has fewer than two distinct points")
        self.points = pts
        seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        self._cumulative = np.concatenate([[0.0], np.cumsum(seg)])
        if self.lookahead <= 0:
            raise ValueError("path lookahead must be > 0")

    @property
    def length(self) -> float:
        """Length of the polyline, metres."""
        return float(self._cumulative[-1])

    @property
    def end(self) -> np.ndarray:
        """Last point of the path."""
        return self.points[-1]

    def point_at(self, s: float) -> np.ndarray:
        """Point at arc length s (clamped to the path)."""
        s = min(max(s, 0.0), self.length)
        k = int(np.searchsorted(self._cumulative, s, side="right")) - 1
        k = min(max(k, 0), len(self.points) - 2)
        span = self._cumulative[k + 1] - self._cumulative[k]
        t = 0.0 if span <= 0 else (s - self._cumulative[k]) / span
        return self.points[k] + (self.points[k + 1] - self.points[k]) * t

    def project(self, position: np.ndarray) -> float:
        """Arc length of the path point nearest to position."""
        p = np.asarray(position, dtype=np.float64)
        a = self.points[:-1]
        d = self.points[1:] - a
        t = np.clip(np.einsum("ij,ij->i", p - a, d) / np.einsum("ij,ij->i", d, d), 0.0, 1.0)
        closest = a + d * t[:, None]
        k = int(np.argmin(np.linalg.norm(closest - p, axis=1)))
        return float(self._cumulative[k] + t[k] * np.linalg.norm(d[k]))

    def goal(self, position: np.ndarray) -> np.ndarray:
        """The goal point for a creature at position; progress along the path never decreases."""
        self._progress = max(self._progress, self.project(position))
        return self.point_at(self._progress + self.lookahead)

    def at_end(self) -> bool:
        """True once the goal has reached the path's last point (time to arrive and stop)."""
        return self._progress + self.lookahead >= self.length
