"""Leg mapping: detected by the naming convention, else by geometry, or given explicitly."""

import bpy
import pytest

from helpers import bake, build_scene, import_rig


def _rename_legs(armature):
    # drop the naming convention: L1_femur -> limb_a_femur, ...
    for bone in armature.data.bones:
        if bone.name[:1] in "LR" and bone.name[2:3] == "_":
            bone.name = f"limb_{bone.name[0].lower()}{bone.name[1]}x_{bone.name[3:]}"


def test_naming_then_geometry(empty, core):
    armature = import_rig("huntsman")
    assert armature.scuttle.detection == "naming"
    _rename_legs(armature)
    assert bpy.ops.scuttle.detect_legs(armature=armature.name) == {"FINISHED"}
    s = armature.scuttle
    assert s.detection == "geometry" and s.leg_count == 8
    coxae = sorted(leg.bone for leg in s.legs)
    assert coxae == sorted(f"limb_{side}{n}x_coxa" for side in "lr" for n in range(1, 5))
    by_leg = {leg.name: leg.bone for leg in s.legs}
    # geometry names sides and ranks the same as the naming convention would
    assert by_leg["L1"] == "limb_l1x_coxa" and by_leg["R4"] == "limb_r4x_coxa"


def test_explicit_mapping(empty, core):
    _, collection = build_scene("flat")
    armature = import_rig("huntsman")
    armature.scuttle.environment = collection
    _rename_legs(armature)
    s = armature.scuttle
    s.mapping = "EXPLICIT"
    for leg in s.legs:
        leg.bone = f"limb_{leg.name[0].lower()}{leg.name[1]}x_coxa"
    take = bake(armature, (1, 20), goal="0.2,0,0")
    assert s.detection == "explicit"
    assert '"L1": "limb_l1x_coxa"' in take["scuttle_leg_mapping"]
    s.legs[2].bone = "no_such_bone"
    with pytest.raises(RuntimeError, match='no bone named "no_such_bone"'):
        bpy.ops.scuttle.bake(armature=armature.name, goal="0.2,0,0", use_frame_range=True,
                             frame_start=1, frame_end=20)
    s.legs[2].bone = ""
    with pytest.raises(RuntimeError, match="no coxa bone set for L3"):
        bpy.ops.scuttle.bake(armature=armature.name, goal="0.2,0,0", use_frame_range=True,
                             frame_start=1, frame_end=20)
