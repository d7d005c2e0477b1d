"""A creature's model from its armature and settings: skeleton, leg detection and attributes."""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

import bpy

from ..io import attributes as attrs
from ..io import rig
from . import armature as arm
from .properties import AXIS_VECTORS, attributes_to_settings, has_attributes, settings_to_attributes

_FOUND = re.compile(r"found (\d+) legs")


class CreatureError(ValueError):
    """The armature or its settings cannot make a creature."""


@dataclass
class Creature:
    """A compiled creature: the core's Skeleton, Attributes and Model plus the names involved."""

    skeleton: Any
    attributes: Any
    model: Any
    data: dict
    names: list
    leg_names: list
    leg_bones: list        # per leg: bone indices from coxa to end effector
    leg_lengths: list      # per leg, rest length in armature units
    root_name: str


def _axes(settings) -> tuple:
    forward = AXIS_VECTORS.get(settings.forward_axis)
    up = AXIS_VECTORS.get(settings.up_axis)
    return forward, up


def _leg_roots(settings) -> list | None:
    if settings.mapping != "EXPLICIT":
        return None
    roots = [leg.bone for leg in settings.legs]
    if not roots or any(not r for r in roots):
        missing = [leg.name for leg in settings.legs if not leg.bone] or ["all legs"]
        raise CreatureError(f"explicit leg mapping: no coxa bone set for {', '.join(missing)}")
    return roots


def _model(core, skeleton, attributes, forward, up, roots, armature_name: str, names, parents):
    try:
        return core.Model(skeleton, attributes, forward=forward, up=up, leg_roots=roots)
    except core.ScuttleError as exc:
        message = str(exc)
        if "found 0 legs" in message or "legs found" in message:
            raise CreatureError(f"armature '{armature_name}': no detectable legs: {message}; the "
                                f"rig has {rig.describe_skeleton(names, parents)}") from None
        raise CreatureError(f"armature '{armature_name}': {message}") from None


def detect_leg_count(core, skeleton, armature_name: str, settings, names, parents) -> int:
    """The number of legs the core finds in the rig (with the settings' mapping and axes)."""
    forward, up = _axes(settings)
    roots = _leg_roots(settings)
    if roots is not None:
        if len(roots) not in attrs.LEG_COUNTS:
            raise CreatureError(f"explicit leg mapping lists {len(roots)} legs; a creature has 6 "
                                "or 8")
        return len(roots)
    first_error = None
    for count in attrs.LEG_COUNTS[::-1]:
        try:
            core.Model(skeleton, core.Attributes.default(count), forward=forward, up=up)
            return count
        except core.ScuttleError as exc:
            first_error = first_error or str(exc)
            match = _FOUND.search(str(exc))
            if match and int(match.group(1)) in attrs.LEG_COUNTS and int(match.group(1)) != count:
                continue
            if match is None:
                # a structural problem (no end effector, axes): the same for any leg count
                raise CreatureError(f"armature '{armature_name}': {exc}") from None
    raise CreatureError(f"armature '{armature_name}': no detectable legs: {first_error}; the rig "
                        f"has {rig.describe_skeleton(names, parents)}")


def build(core, armature_object: bpy.types.Object, data: dict | None = None,
          source: str = "attributes") -> Creature:
    """Compiles the creature; ``data`` overrides the attributes stored on the armature.

    Nothing in Blender is changed. CreatureError for any problem, naming the armature, the bone or
    the attribute at fault.
    """
    if armature_object is None or armature_object.type != "ARMATURE":
        raise CreatureError("the creature must be an armature object"
                            + (f" ('{armature_object.name}' is a {armature_object.type.lower()})"
                               if armature_object is not None else ""))
    settings = armature_object.scuttle
    names, parents, _, _, _ = arm.rest_arrays(armature_object.data)
    if not names:
        raise CreatureError(f"armature '{armature_object.name}' has no bones")
    try:
        skeleton = arm.skeleton_from_armature(core, armature_object.data)
    except core.ScuttleError as exc:
        raise CreatureError(f"armature '{armature_object.name}': {exc}") from None
    leg_count = detect_leg_count(core, skeleton, armature_object.name, settings, names, parents)
    if data is None:
        if has_attributes(settings):
            data = settings_to_attributes(settings)
            source = f"the attributes of '{armature_object.name}'"
        else:
            data = attrs.defaults(leg_count)
            source = "the core's defaults"
    try:
        attrs.check_leg_count(data, leg_count, source, f"armature '{armature_object.name}'")
        attributes = attrs.from_dict(data, source)
    except attrs.AttributesError as exc:
        raise CreatureError(str(exc)) from None
    forward, up = _axes(settings)
    model = _model(core, skeleton, attributes, forward, up, _leg_roots(settings),
                   armature_object.name, names, parents)
    leg_names, leg_bones, leg_lengths = [], [], []
    for i in range(model.leg_count):
        info = model.leg_info(i)
        leg_names.append(info["name"])
        leg_bones.append(list(info["bones"]))
        leg_lengths.append(float(info["length"]))
    return Creature(skeleton, attributes, model, attrs.to_dict(attributes), names, leg_names,
                    leg_bones, leg_lengths, names[model.root_bone])


def store_mapping(armature_object: bpy.types.Object, creature: Creature) -> None:
    """Writes the detected mapping (coxa bone per leg) and attributes into the settings."""
    settings = armature_object.scuttle
    if not has_attributes(settings) or settings.leg_count != len(creature.leg_names):
        attributes_to_settings(creature.data, settings, keep_mapping=False)
    by_name = {leg.name: leg for leg in settings.legs}
    for name, bones in zip(creature.leg_names, creature.leg_bones):
        if name in by_name:
            by_name[name].bone = creature.names[bones[0]]
    settings.detection = creature.model.leg_detection


def build_detected(core, armature_object: bpy.types.Object, data: dict | None = None,
                   source: str = "attributes") -> tuple[Creature, str | None]:
    """Like build, but when ``data`` (or the stored attributes) do not fit the legs found, falls
    back to the core's defaults for that leg count; returns (creature, the reason or None)."""
    try:
        return build(core, armature_object, data, source), None
    except CreatureError as exc:
        if "attributes are for" not in str(exc):
            raise
        reason = str(exc)
    names, parents, _, _, _ = arm.rest_arrays(armature_object.data)
    skeleton = arm.skeleton_from_armature(core, armature_object.data)
    count = detect_leg_count(core, skeleton, armature_object.name, armature_object.scuttle, names,
                             parents)
    return build(core, armature_object, attrs.defaults(count), "the core's defaults"), reason
