"""The bake report: per frame and leg, the leg's state, its target node and its contact point."""

from __future__ import annotations

import json
import math
import os
from typing import Any, Sequence

import numpy as np

REPORT_VERSION = 1
LEG_STATE_NAMES = {0: "stance", 1: "swing", 2: "search"}
# the core's per-leg flag bits (SC_FLAG_STRETCHED, SC_FLAG_HOP)
FLAG_STRETCHED = 1
FLAG_HOP = 2


def _vector(row: np.ndarray) -> list[float] | None:
    values = [float(v) for v in row]
    if not all(math.isfinite(v) for v in values):
        return None
    return [round(v, 7) for v in values]


def build_report(meta: dict[str, Any], frames: Sequence[int], leg_names: Sequence[str],
                 outputs: dict[str, np.ndarray]) -> dict[str, Any]:
    """Builds the report dict from the per-frame output arrays of a bake.

    ``outputs`` holds ``leg_states`` (F, L) and optionally ``leg_flags`` (F, L), ``targets``,
    ``contacts`` (F, L, 3), ``root_position`` (F, 3) and ``root_rotation`` (F, 4).
    """
    states = np.asarray(outputs["leg_states"])
    count = len(frames)
    if states.shape != (count, len(leg_names)):
        raise ValueError(f"leg_states has shape {states.shape}, expected {(count, len(leg_names))}")
    flags = outputs.get("leg_flags")
    targets = outputs.get("targets")
    contacts = outputs.get("contacts")
    root_position = outputs.get("root_position")
    root_rotation = outputs.get("root_rotation")
    per_frame = []
    for row, frame in enumerate(frames):
        legs = []
        for leg, name in enumerate(leg_names):
            state = int(states[row, leg])
            entry: dict[str, Any] = {"leg": name, "state": LEG_STATE_NAMES.get(state, str(state))}
            if flags is not None:
                entry["stretched"] = bool(int(flags[row, leg]) & FLAG_STRETCHED)
                entry["hopping"] = bool(int(flags[row, leg]) & FLAG_HOP)
            if targets is not None:
                entry["target"] = _vector(targets[row, leg])
            if contacts is not None:
                entry["contact"] = _vector(contacts[row, leg])
            legs.append(entry)
        record: dict[str, Any] = {"frame": int(frame)}
        if root_position is not None:
            record["root_position"] = _vector(root_position[row])
        if root_rotation is not None:
            record["root_rotation"] = _vector(root_rotation[row])
        record["anchored"] = int(np.count_nonzero(states[row] == 0))
        record["legs"] = legs
        per_frame.append(record)
    return {"scuttle_report": REPORT_VERSION, **meta, "legs": list(leg_names), "frames": per_frame}


def write_report(path: str, report: dict[str, Any]) -> None:
    """Writes the report as JSON, atomically (a temporary file renamed into place)."""
    directory = os.path.dirname(os.path.abspath(path))
    tmp = os.path.join(directory, f".{os.path.basename(path)}.tmp")
    with open(tmp, "w", encoding="utf-8") as handle:
        json.dump(report, handle, indent=1, allow_nan=False)
        handle.write("\n")
    os.replace(tmp, path)
