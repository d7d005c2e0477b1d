"""Steering: an animated goal object followed frame by frame, a curve path, speed and heading."""

import json

import bpy
import numpy as np

from helpers import bake, build_scene, import_rig

FRAMES = (1, 240)


def _root_track(armature, frames):
    out = []
    for f in frames:
        bpy.context.scene.frame_set(f)
        out.append(tuple(armature.matrix_world @ armature.pose.bones["cephalothorax"].head))
    return np.array(out)


def _walker(empty):
    _, collection = build_scene("flat")
    armature = import_rig("huntsman")
    armature.scuttle.environment = collection
    return armature


def test_animated_goal_is_followed(empty):
    armature = _walker(empty)
    goal = bpy.data.objects.new("Fly", None)
    bpy.context.scene.collection.objects.link(goal)
    goal.location = (0.5, 0.0, 0.0)
    goal.keyframe_insert("location", frame=1)
    goal.location = (0.5, 0.6, 0.0)
    goal.keyframe_insert("location", frame=FRAMES[1])
    take = bake(armature, FRAMES, goal="Fly", arrive_radius=0.03)
    steering = json.loads(take["scuttle_steering"])
    assert steering["goal_object"] == "Fly" and "goal" not in steering, "sampled per frame"
    assert bpy.context.scene.frame_current == 1, "sampling restored the current frame"
    track = _root_track(armature, [1, FRAMES[1]])
    end = np.array([0.5, 0.6, 0.0])
    start_goal = np.array([0.5, 0.0, 0.0])
    assert np.linalg.norm(track[-1, :2] - end[:2]) < np.linalg.norm(track[-1, :2] - start_goal[:2])
    assert track[-1, 1] > 0.3, "the creature turned to follow the goal sideways"


def test_curve_path_is_followed(empty):
    armature = _walker(empty)
    data = bpy.data.curves.new("Route", "CURVE")
    data.dimensions = "3D"
    spline = data.splines.new("POLY")
    points = [(0, 0, 0), (0.3, 0, 0), (0.3, 0.3, 0), (0.0, 0.3, 0)]
    spline.points.add(len(points) - 1)
    for p, co in zip(spline.points, points):
        p.co = (*co, 1.0)
    curve = bpy.data.objects.new("Route", data)
    bpy.context.scene.collection.objects.link(curve)
    take = bake(armature, (1, 480), steering="PATH", path=curve, arrive_radius=0.03)
    assert json.loads(take["scuttle_steering"])["path"] == "Route"
    track = _root_track(armature, range(1, 481, 8))
    # it passes the far corner and ends near the path's end
    assert np.min(np.linalg.norm(track[:, :2] - [0.3, 0.3], axis=1)) < 0.08
    assert np.linalg.norm(track[-1, :2] - [0.0, 0.3]) < 0.1


def test_speed_and_heading(empty):
    armature = _walker(empty)
    take = bake(armature, (1, 120), steering="VELOCITY", speed=0.05, use_heading=True,
                heading=np.radians(90.0))
    steering = json.loads(take["scuttle_steering"])
    np.testing.assert_allclose(steering["velocity"], [0.0, 0.05, 0.0], atol=1e-6)
    track = _root_track(armature, [1, 120])
    move = track[-1] - track[0]
    assert move[1] > 0.02 and abs(move[0]) < 0.5 * move[1], f"moved {move}"
