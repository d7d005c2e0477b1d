"""Creature attributes as plain dicts in the preset JSON schema, validated by the core.

The core (``_scuttle.Attributes.parse``) is the one validator; ``to_dict`` expands every value, so a
dict taken from the core can be edited and handed back. The field tables below describe the schema
for user interfaces (labels, units, soft limits and what each attribute does).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

from . import extension

LEG_COUNTS = (6, 8)
LEG_COUNT_KEY = "legs"
GAITS = {
    "tripod": "hexapod: two alternating tripods (L1 R2 L3 / R1 L2 R3)",
    "ripple": "hexapod: a back-to-front ripple, the two sides half a cycle apart",
    "tetrapod": "octopod: alternating tetrapods (L1 R2 L3 R4 / R1 L2 R3 L4)",
    "wave": "octopod: a back-to-front metachronal wave",
}
GAITS_FOR_LEGS = {6: ("tripod", "ripple"), 8: ("tetrapod", "wave")}


@dataclass(frozen=True)
class Field:
    """One numeric attribute: its property name, key in the JSON schema, UI label, unit kind, soft
    and hard limits."""

    prop: str
    key: str
    label: str
    unit: str            # "LENGTH", "VELOCITY", "TIME", "MASS", "NONE", "ANGLE"
    description: str
    soft_min: float
    soft_max: float
    hard_min: float
    hard_max: float
    default: float


# the paper's §5.1 global parameters plus the core's orientation damping and body mass
GLOBAL_FIELDS = (
    Field("max_speed", "MaxSpeed", "Max Speed", "VELOCITY",
          "MaxSpeed: the fastest the creature walks; steering requests above it are clamped",
          0.005, 1.0, 0.0, 100.0, 0.2),
    Field("init_elev", "initElev", "Body Height", "LENGTH",
          "initElev: height at which the body is held above the surface its feet stand on",
          0.001, 0.05, 0.0, 10.0, 0.01),
    Field("init_duration", "initDuration", "Stride Duration", "TIME",
          "initDuration: seconds one full stride path takes at MaxSpeed; slower walking makes "
          "strides last longer",
          0.02, 1.0, 0.001, 60.0, 0.1),
    Field("init_orient_sens", "initOrientSens", "Orientation Sensitivity", "NONE",
          "initOrientSens (c1, 1/s²): how fast the body turns to match the plane of its anchored "
          "feet; high values look jittery and alert, low values slow and deliberate",
          1.0, 400.0, 0.0, 1.0e5, 60.0),
    Field("init_orient_bias", "initOrientBias", "Front Bias", "NONE",
          "initOrientBias: extra weight of the front legs in the body's pitch, so it reacts sooner "
          "to a step or a wall ahead (1 = no bias)",
          1.0, 5.0, 1.0, 100.0, 1.5),
    Field("orient_damping", "orientDamping", "Orientation Damping", "NONE",
          "c2 (1/s): damping of the body's rotation; higher settles faster with less overshoot",
          0.0, 60.0, 0.0, 1.0e4, 12.0),
    Field("body_mass", "mass", "Body Mass", "MASS",
          "Mass of the body's rigid body in the physics simulation",
          0.0001, 0.1, 1.0e-7, 1000.0, 0.002),
)

LEG_FIELDS = (
    Field("max_stride", "MaxStride", "Max Stride", "LENGTH",
          "MaxStride: the longest step this leg takes along the surface",
          0.002, 0.1, 1.0e-5, 10.0, 0.02),
    Field("max_height", "MaxHeight", "Max Height", "LENGTH",
          "MaxHeight: how high this foot lifts at the top of its swing",
          0.0005, 0.03, 1.0e-5, 10.0, 0.004),
)

JOINT_FIELDS = (
    Field("limit_min", "limits[0]", "Min", "ANGLE",
          "Lower limit of the joint, degrees relative to the rest pose (the rig's default stance)",
          -120.0, 0.0, -180.0, 0.0, -30.0),
    Field("limit_max", "limits[1]", "Max", "ANGLE",
          "Upper limit of the joint, degrees relative to the rest pose (the rig's default stance)",
          0.0, 120.0, 0.0, 180.0, 30.0),
    Field("stiffness", "stiffness", "Stiffness", "NONE",
          "How reluctantly the IK solver moves this joint: higher values keep it nearer its rest",
          0.05, 10.0, 1.0e-4, 1000.0, 1.0),
)
JOINT_AXIS_DESCRIPTION = "Hinge axis in the leg frame: x outward from the body, z the creature's up"


def leg_names(leg_count: int) -> list[str]:
    """Leg names in the core's order: L1..Ln then R1..Rn, front to back."""
    half = leg_count // 2
    return [f"L{i}" for i in range(1, half + 1)] + [f"R{i}" for i in range(1, half + 1)]


class AttributesError(ValueError):
    """Attributes that the core rejected, or that do not fit the creature."""


def parse(text: str, source_name: str = "<string>") -> Any:
    """Parses and validates preset JSON with the core; AttributesError carrying its message."""
    core = extension.load()
    try:
        return core.Attributes.parse(text, source_name)
    except core.ScuttleError as exc:
        raise AttributesError(str(exc)) from None


def from_dict(data: dict[str, Any], source_name: str = "<attributes>") -> Any:
    """Validates a dict in the preset schema and returns the core's Attributes."""
    return parse(to_json(data), source_name)


def to_dict(attributes: Any) -> dict[str, Any]:
    """Every value of the core's Attributes, expanded, in the preset schema."""
    return attributes.to_dict()


def defaults(leg_count: int) -> dict[str, Any]:
    """The core's default attributes for a creature with ``leg_count`` legs, as a dict."""
    if leg_count not in LEG_COUNTS:
        raise AttributesError(f"a creature has 6 or 8 legs, not {leg_count}")
    core = extension.load()
    return core.Attributes.default(leg_count).to_dict()


def to_json(data: dict[str, Any]) -> str:
    """Canonical JSON text of an attributes dict (sorted keys, two-space indent)."""
    return json.dumps(data, indent=2, sort_keys=True, allow_nan=False) + "\n"


def normalized(data: dict[str, Any]) -> dict[str, Any]:
    """The dict as the core expands it (validates on the way)."""
    return to_dict(from_dict(data))


def check_leg_count(data: dict[str, Any], leg_count: int, source: str, creature: str) -> None:
    """Raises AttributesError when attributes made for another number of legs meet a creature."""
    have = int(data.get(LEG_COUNT_KEY, 0))
    if have != leg_count:
        raise AttributesError(f"{source}: attributes are for {have} legs, but {creature} has "
                              f"{leg_count} legs")
