"""Scuttle's settings stored on an armature object (``object.scuttle``): the creature's attributes
(global and per leg, with per-joint limits), its leg mapping, and the bake's environment, steering,
frame range and seed."""

import json
import math

import bpy
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty,
                       FloatVectorProperty, IntProperty, PointerProperty, StringProperty)

from ..io import attributes as attrs

_UNIT = {"LENGTH": ("DISTANCE", "LENGTH"), "VELOCITY": ("NONE", "VELOCITY"),
         "TIME": ("TIME_ABSOLUTE", "TIME_ABSOLUTE"), "MASS": ("NONE", "MASS"),
         "NONE": ("NONE", "NONE"), "ANGLE": ("ANGLE", "ROTATION")}


def _float(field: attrs.Field, **extra) -> FloatProperty:
    # one FloatProperty from the attribute table; angles are stored in radians like Blender's
    subtype, unit = _UNIT[field.unit]
    factor = math.radians(1.0) if field.unit == "ANGLE" else 1.0
    return FloatProperty(name=field.label, description=field.description,
                         default=field.default * factor, min=field.hard_min * factor,
                         max=field.hard_max * factor, soft_min=field.soft_min * factor,
                         soft_max=field.soft_max * factor, subtype=subtype, unit=unit,
                         precision=4 if field.unit in ("LENGTH", "MASS") else 3, **extra)


GAIT_ITEMS = [(g, g.title(), d) for g, d in attrs.GAITS.items()]


class ScuttleJoint(bpy.types.PropertyGroup):
    """One hinge joint of a leg: the segment it moves, its axis, limits and stiffness."""

    segment: StringProperty(name="Segment", description="Leg segment the joint moves (coxa, "
                            "femur, tibia, ...), as named in the preset")
    axis: FloatVectorProperty(name="Axis", description=attrs.JOINT_AXIS_DESCRIPTION, size=3,
                              default=(0.0, 0.0, 1.0), soft_min=-1.0, soft_max=1.0,
                              subtype="DIRECTION")
    limit_min: _float(attrs.JOINT_FIELDS[0])
    limit_max: _float(attrs.JOINT_FIELDS[1])
    stiffness: _float(attrs.JOINT_FIELDS[2])


class ScuttleLeg(bpy.types.PropertyGroup):
    """One leg: its name (L1..R4), the bone its chain starts at (the mapping), and its attributes."""

    name: StringProperty(name="Leg", description="Leg name in the core's order (L1 front left "
                         "... R4 back right)")
    bone: StringProperty(name="Coxa Bone", description="First bone of this leg's chain (the "
                         "coxa); the chain runs to a leaf bone, the end effector at the foot")
    max_stride: _float(attrs.LEG_FIELDS[0])
    max_height: _float(attrs.LEG_FIELDS[1])
    joints: CollectionProperty(type=ScuttleJoint)
    show_joints: BoolProperty(name="Joints", description="Show this leg's joint limits",
                              default=False)


def _is_curve(self, obj):
    return obj.type == "CURVE"


AXES = [("AUTO", "Detect", "Detect from the rig (naming convention, else geometry)"),
        ("+X", "+X", ""), ("-X", "-X", ""), ("+Y", "+Y", ""), ("-Y", "-Y", ""),
        ("+Z", "+Z", ""), ("-Z", "-Z", "")]
AXIS_VECTORS = {"+X": (1, 0, 0), "-X": (-1, 0, 0), "+Y": (0, 1, 0), "-Y": (0, -1, 0),
                "+Z": (0, 0, 1), "-Z": (0, 0, -1)}


class ScuttleCreature(bpy.types.PropertyGroup):
    """Everything Scuttle keeps on a creature's armature object."""

    # attributes (global)
    species: StringProperty(name="Species", description="Species name, used in take names",
                            default="creature")
    leg_count: IntProperty(name="Legs", description="Number of legs the attributes are for (6 or "
                           "8); 0 until attributes are loaded", default=0, min=0, max=8)
    gait: EnumProperty(name="Gait", description="Stepping order of the legs (tripod or ripple for "
                       "six legs, tetrapod or wave for eight)", items=GAIT_ITEMS)
    max_speed: _float(attrs.GLOBAL_FIELDS[0])
    init_elev: _float(attrs.GLOBAL_FIELDS[1])
    init_duration: _float(attrs.GLOBAL_FIELDS[2])
    init_orient_sens: _float(attrs.GLOBAL_FIELDS[3])
    init_orient_bias: _float(attrs.GLOBAL_FIELDS[4])
    orient_damping: _float(attrs.GLOBAL_FIELDS[5])
    body_mass: _float(attrs.GLOBAL_FIELDS[6])
    extra_json: StringProperty(name="Other Keys", description="Preset keys this add-on version "
                               "does not show, kept as JSON and passed through", default="{}")
    preset_name: StringProperty(name="Preset", description="Preset the attributes came from")

    # leg mapping
    legs: CollectionProperty(type=ScuttleLeg)
    active_leg: IntProperty(name="Active Leg", default=0, min=0)
    mapping: EnumProperty(name="Leg Mapping", default="AUTO", items=[
        ("AUTO", "Detect", "Find the legs by the naming convention (L1_..., R1_...), else by "
         "geometry (chains that branch off the body and end in a leaf bone)"),
        ("EXPLICIT", "Explicit", "Use the coxa bones listed per leg")])
    detection: StringProperty(name="Detected By", description="How the legs were found the last "
                              "time they were detected")
    forward_axis: EnumProperty(name="Forward", items=AXES, default="AUTO",
                               description="The creature's forward axis in the armature's space")
    up_axis: EnumProperty(name="Up", items=AXES, default="AUTO",
                          description="The creature's up axis in the armature's space")

    # environment
    environment: PointerProperty(type=bpy.types.Collection, name="Environment",
                                 description="Collection whose meshes the creature walks on; "
                                 "empty: every visible mesh that is not the creature")

    # steering
    steering: EnumProperty(name="Steering", default="GOAL", items=[
        ("GOAL", "Goal", "Walk to a goal object (an empty or any object, possibly animated: it "
         "is followed frame by frame) or to a fixed point"),
        ("PATH", "Path", "Follow a curve from its nearest point to its end"),
        ("VELOCITY", "Speed & Heading", "Walk at a speed along a heading"),
        ("IDLE", "Stand", "Stand still (settle the pose)")])
    goal_object: PointerProperty(type=bpy.types.Object, name="Goal Object",
                                 description="Object to walk to; its world location is sampled "
                                 "at every frame")
    goal_point: FloatVectorProperty(name="Goal Point", description="World point to walk to when "
                                    "no goal object is set", size=3, subtype="TRANSLATION",
                                    unit="LENGTH", default=(0.5, 0.0, 0.0))
    path: PointerProperty(type=bpy.types.Object, name="Path", poll=_is_curve,
                          description="Curve to follow")
    speed: FloatProperty(name="Speed", description="Walking speed; 0 uses the creature's Max "
                         "Speed", default=0.0, min=0.0, soft_max=1.0, unit="VELOCITY")
    arrive_radius: FloatProperty(name="Arrive Radius", description="Stop within this distance "
                                 "of the goal (slowing down inside three times it); 0: a third "
                                 "of a leg", default=0.0, min=0.0, soft_max=0.2, unit="LENGTH",
                                 subtype="DISTANCE")
    use_heading: BoolProperty(name="Set Heading", description="Start facing the heading below; "
                              "off: the armature's own facing", default=False)
    heading: FloatProperty(name="Heading", description="Start heading about the surface normal, "
                           "counter-clockwise from world +X projected on the surface",
                           default=0.0, subtype="ANGLE", unit="ROTATION")

    # frame range and randomness
    use_scene_range: BoolProperty(name="Scene Range", description="Bake the scene's frame range",
                                  default=True)
    frame_start: IntProperty(name="Start", description="First frame of the take (the standing "
                             "pose)", default=1)
    frame_end: IntProperty(name="End", description="Last frame of the take", default=250)
    seed: IntProperty(name="Seed", description="Seed of the creature's random choices: the same "
                      "seed and settings give the same take", default=1, min=0)


CLASSES = (ScuttleJoint, ScuttleLeg, ScuttleCreature)


# attributes dict <-> properties ------------------------------------------------------------------

def has_attributes(settings: ScuttleCreature) -> bool:
    """True when attributes have been loaded (from a preset, defaults or an earlier bake)."""
    return settings.leg_count in attrs.LEG_COUNTS and len(settings.legs) == settings.leg_count


def attributes_to_settings(data: dict, settings: ScuttleCreature, keep_mapping: bool = True) -> None:
    """Copies an expanded attributes dict (core.to_dict) into the properties."""
    known = {f.key for f in attrs.GLOBAL_FIELDS} | {"species", attrs.LEG_COUNT_KEY, "gait",
                                                     "per_leg"}
    bones = {leg.name: leg.bone for leg in settings.legs} if keep_mapping else {}
    settings.leg_count = int(data[attrs.LEG_COUNT_KEY])
    settings.species = str(data.get("species") or "creature")
    for field in attrs.GLOBAL_FIELDS:
        if field.key in data:
            setattr(settings, field.prop, float(data[field.key]))
    settings.gait = str(data["gait"])
    settings.extra_json = json.dumps({k: v for k, v in data.items() if k not in known},
                                     sort_keys=True)
    settings.legs.clear()
    per_leg = data.get("per_leg", {})
    for name in attrs.leg_names(settings.leg_count):
        leg = settings.legs.add()
        leg.name = name
        leg.bone = bones.get(name, "")
        values = per_leg.get(name, {})
        for field in attrs.LEG_FIELDS:
            if field.key in values:
                setattr(leg, field.prop, float(values[field.key]))
        for segment, joint_values in values.get("joints", {}).items():
            joint = leg.joints.add()
            joint.segment = segment
            joint.axis = tuple(float(v) for v in joint_values["axis"])
            low, high = joint_values["limits"]
            joint.limit_min = math.radians(float(low))
            joint.limit_max = math.radians(float(high))
            joint.stiffness = float(joint_values["stiffness"])


def _f(value: float) -> float:
    # Blender keeps single precision: 7 significant digits give back the value that was set
    return float(f"{float(value):.7g}")


def settings_to_attributes(settings: ScuttleCreature) -> dict:
    """The attributes dict the properties describe (to be validated by the core)."""
    try:
        data = json.loads(settings.extra_json or "{}")
    except json.JSONDecodeError:
        data = {}
    data.update({"species": settings.species, attrs.LEG_COUNT_KEY: settings.leg_count,
                 "gait": settings.gait})
    for field in attrs.GLOBAL_FIELDS:
        data[field.key] = _f(getattr(settings, field.prop))
    per_leg = {}
    for leg in settings.legs:
        entry = {f.key: _f(getattr(leg, f.prop)) for f in attrs.LEG_FIELDS}
        entry["joints"] = {
            j.segment: {"axis": [_f(v) for v in j.axis],
                        "limits": [_f(math.degrees(j.limit_min)), _f(math.degrees(j.limit_max))],
                        "stiffness": _f(j.stiffness)}
            for j in leg.joints}
        per_leg[leg.name] = entry
    data["per_leg"] = per_leg
    return data


def register() -> None:
    """Registers the property groups and ``Object.scuttle``."""
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Object.scuttle = PointerProperty(type=ScuttleCreature)


def unregister() -> None:
    """Removes ``Object.scuttle`` and the property groups."""
    del bpy.types.Object.scuttle
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
