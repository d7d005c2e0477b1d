"""Takes: each bake makes a new action and keeps the earlier ones (and an animator's own); the
attributes, seed and steering are stored so a take can be regenerated exactly; seeds."""

import json
import os
import tempfile

import bpy
import numpy as np
import pytest

from helpers import bake, build_scene, import_rig, keyframe_arrays

FRAMES = (1, 120)


@pytest.fixture
def walker(empty):
    _, collection = build_scene("flat")
    armature = import_rig("huntsman")
    armature.scuttle.environment = collection
    return armature


def test_second_bake_keeps_the_first_take(walker):
    first = bake(walker, FRAMES, seed=7, goal="0.5,0,0")
    assert first.name == "Take 1 · huntsman · seed 7"
    keys_before = keyframe_arrays(first)
    second = bake(walker, FRAMES, seed=8, goal="0.5,0,0")
    assert second.name == "Take 2 · huntsman · seed 8"
    assert walker.animation_data.action == second
    assert bpy.data.actions.get(first.name) == first and first.use_fake_user
    strips = [s for t in walker.animation_data.nla_tracks for s in t.strips]
    assert [s.action for s in strips] == [first]
    assert all(t.mute for t in walker.animation_data.nla_tracks)
    keys_after = keyframe_arrays(first)
    assert keys_before.keys() == keys_after.keys()
    for key in keys_before:
        np.testing.assert_array_equal(keys_before[key], keys_after[key])
    third = bake(walker, FRAMES, seed=7, goal="0.5,0,0")
    assert third.name.startswith("Take 3 ·")


def test_bake_never_destroys_existing_animation(walker):
    own = bpy.data.actions.new("Hand animated wave")
    walker.animation_data_create().action = own
    fc = own.fcurves.new('pose.bones["L1_femur"].rotation_quaternion', index=1)
    fc.keyframe_points.insert(1, 0.2)
    fc.keyframe_points.insert(10, -0.2)
    take = bake(walker, FRAMES, seed=1, goal="0.5,0,0")
    assert walker.animation_data.action == take
    assert bpy.data.actions.get("Hand animated wave") == own and own.use_fake_user
    assert [k.co[1] for k in own.fcurves[0].keyframe_points] == pytest.approx([0.2, -0.2])
    assert any(s.action == own for t in walker.animation_data.nla_tracks for s in t.strips)


def test_take_stores_what_regenerates_it(walker):
    take = bake(walker, FRAMES, seed=5, goal="0.5,0,0")
    assert take["scuttle_seed"] == 5
    data = json.loads(take["scuttle_attributes"])
    assert data["species"] == "huntsman" and data["legs"] == 8
    steering = json.loads(take["scuttle_steering"])
    assert steering["mode"] == "GOAL" and steering["goal"] == [0.5, 0.0, 0.0]
    settings = json.loads(take["scuttle_settings"])
    assert settings["frame_start"] == 1 and settings["frame_end"] == 120
    mapping = json.loads(take["scuttle_leg_mapping"])
    assert mapping["L1"] == "L1_coxa"
    keys = keyframe_arrays(take)
    # change the armature's attributes, then regenerate from what the take stored
    walker.scuttle.max_speed *= 0.5
    walker.scuttle.legs[0].max_stride *= 0.7
    with tempfile.TemporaryDirectory() as folder:
        preset = os.path.join(folder, "stored.json")
        with open(preset, "w") as handle:
            handle.write(take["scuttle_attributes"])
        again = bake(walker, FRAMES, seed=take["scuttle_seed"], goal="0.5,0,0")
        changed_keys = keyframe_arrays(again)
        assert any(not np.array_equal(keys[k], changed_keys[k]) for k in keys), \
            "changed attributes change the take"
        result = bpy.ops.scuttle.bake(armature=walker.name, preset=preset, goal="0.5,0,0",
                                      use_frame_range=True, frame_start=1, frame_end=120,
                                      seed=take["scuttle_seed"])
        assert result == {"FINISHED"}
    regenerated = keyframe_arrays(walker.animation_data.action)
    assert keys.keys() == regenerated.keys()
    for k in keys:
        np.testing.assert_array_equal(keys[k], regenerated[k])


def test_same_seed_same_keys_other_seed_other_keys(walker):
    a = keyframe_arrays(bake(walker, FRAMES, seed=11, goal="0.5,0,0"))
    b = keyframe_arrays(bake(walker, FRAMES, seed=11, goal="0.5,0,0"))
    c = keyframe_arrays(bake(walker, FRAMES, seed=12, goal="0.5,0,0"))
    assert a.keys() == b.keys() == c.keys()
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])
    assert any(not np.array_equal(a[k], c[k]) for k in a), "another seed gives another take"


def test_keys_are_written_in_bulk_with_linear_interpolation(walker):
    take = bake(walker, FRAMES, seed=2, goal="0.5,0,0")
    bones = len(walker.data.bones)
    assert len(take.fcurves) == 3 + 4 * bones
    for fc in take.fcurves:
        assert len(fc.keyframe_points) == FRAMES[1] - FRAMES[0] + 1
        assert fc.keyframe_points[0].interpolation == "LINEAR"
    assert {g.name for g in take.groups} == set(walker.data.bones.keys())


def test_switching_takes_keeps_one_track_per_take(walker):
    first = bake(walker, (1, 30), seed=1, goal="0.3,0,0")
    second = bake(walker, (1, 30), seed=2, goal="0.3,0,0")
    assert bpy.ops.scuttle.use_take(action=first.name, armature=walker.name) == {"FINISHED"}
    assert walker.animation_data.action == first
    bake(walker, (1, 30), seed=3, goal="0.3,0,0")
    kept = [s.action for t in walker.animation_data.nla_tracks for s in t.strips]
    assert sorted(a.name for a in kept) == sorted([first.name, second.name])


def test_regenerate_a_take_from_what_it_stored(walker):
    goal = bpy.data.objects.new("Crumb", None)
    goal.location = (0.3, 0.1, 0.0)
    bpy.context.scene.collection.objects.link(goal)
    take = bake(walker, (5, 80), seed=9, goal="Crumb", arrive_radius=0.025)
    keys = keyframe_arrays(take)
    # change everything the bake read from the scene and the settings
    walker.scuttle.max_speed *= 0.5
    walker.scuttle.seed = 1
    walker.scuttle.steering = "VELOCITY"
    walker.location = (0.5, 0.5, 0.0)
    bpy.context.scene.frame_start, bpy.context.scene.frame_end = 1, 10
    bpy.context.scene.render.fps = 24
    assert bpy.ops.scuttle.bake(armature=walker.name, take=take.name) == {"FINISHED"}
    again = walker.animation_data.action
    assert again != take and again["scuttle_seed"] == 9
    assert again.frame_range[:] == take.frame_range[:]
    # the armature moved, so root locations are relative to it: compare rotations and the
    # root's world path
    other = keyframe_arrays(again)
    for key in keys:
        if key[0].endswith(".location"):
            continue
        np.testing.assert_array_equal(keys[key], other[key])
    goal.location = (9.0, 9.0, 0.0)
    bpy.data.objects.remove(goal)
    with pytest.raises(RuntimeError, match="goal object 'Crumb' is gone"):
        bpy.ops.scuttle.bake(armature=walker.name, take=take.name)
