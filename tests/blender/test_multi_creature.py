"""Several creatures baked in one pass: two huntsmen meeting head on get a take each in one
operator call, their hulls (measured from the baked keyframes) never overlap by more than 1 mm,
both reach their goals, and baking again gives the same keys."""

import math

import bpy
import numpy as np
import pytest
from mathutils import Quaternion, Vector

from helpers import build_scene, import_rig, keyframe_arrays

FRAMES = (1, 420)
GOALS = {"A": (0.6, 0.0, 0.0), "B": (-0.6, -0.002, 0.0)}


def _gap(a: np.ndarray, b: np.ndarray) -> float:
    # signed gap of two boxes (8 corners, x fastest): the largest separation over the 15 axes
    ea = [a[1] - a[0], a[2] - a[0], a[4] - a[0]]
    eb = [b[1] - b[0], b[2] - b[0], b[4] - b[0]]
    axes = ea + eb + [np.cross(u, v) for u in ea for v in eb]
    best = -math.inf
    for axis in axes:
        n = np.linalg.norm(axis)
        if n < 1e-12:
            continue
        pa, pb = a @ (axis / n), b @ (axis / n)
        best = max(best, pb.min() - pa.max(), pa.min() - pb.max())
    return best


def _hull_corners(armature, frames):
    # the core's hull in the root bone's frame, carried by the baked root bone through Blender
    from scuttle.blender import armature as arm, creature
    from scuttle.io import extension

    c = creature.build(extension.load(), armature)
    k = Quaternion(tuple(arm.bone_axes(armature.data))).conjugated()
    local = [k @ Vector(corner) for corner in c.model.body_hull()]
    root = armature.pose.bones[c.root_name]
    out = np.empty((len(frames), 8, 3))
    for i, frame in enumerate(frames):
        bpy.context.scene.frame_set(frame)
        matrix = armature.matrix_world @ root.matrix
        out[i] = [tuple(matrix @ v) for v in local]
    return out


def _setup():
    bpy.ops.wm.read_homefile(use_empty=True)
    _, collection = build_scene("flat")
    creatures = {}
    for name, start, heading in (("A", (-0.6, 0.0, 0.0), 0.0), ("B", (0.6, -0.002, 0.0), 180.0)):
        armature = import_rig("huntsman")
        armature.name = name
        armature.location = start
        s = armature.scuttle
        s.environment = collection
        s.steering, s.goal_point, s.arrive_radius = "GOAL", GOALS[name], 0.05
        s.use_heading, s.heading = True, math.radians(heading)
        s.seed = 7 if name == "A" else 8
        creatures[name] = armature
    bpy.context.view_layer.update()
    scene = bpy.context.scene
    scene.render.fps, scene.render.fps_base = 60, 1.0
    return creatures


def _bake_both(creatures):
    result = bpy.ops.scuttle.bake(armatures="A,B", use_frame_range=True, frame_start=FRAMES[0],
                                  frame_end=FRAMES[1])
    assert result == {"FINISHED"}
    return {n: a.animation_data.action for n, a in creatures.items()}


@pytest.fixture(scope="module")
def baked():
    creatures = _setup()
    takes = _bake_both(creatures)
    frames = range(FRAMES[0], FRAMES[1] + 1)
    hulls = {n: _hull_corners(a, frames) for n, a in creatures.items()}
    return creatures, takes, hulls


def test_one_take_per_creature(baked):
    creatures, takes, _ = baked
    assert takes["A"] is not takes["B"]
    assert takes["A"]["scuttle_armature"] == "A" and takes["B"]["scuttle_armature"] == "B"
    assert takes["A"]["scuttle_seed"] == 7 and takes["B"]["scuttle_seed"] == 8
    assert "seed 7" in takes["A"].name and "seed 8" in takes["B"].name


def test_hulls_never_interpenetrate_and_goals_are_reached(baked):
    creatures, _, hulls = baked
    gaps = np.array([_gap(a, b) for a, b in zip(hulls["A"], hulls["B"])])
    worst = int(np.argmin(gaps))
    print(f"closest hull gap {1000 * gaps[worst]:.2f} mm at frame {FRAMES[0] + worst}")
    assert gaps.min() >= -1e-3, f"hulls overlap by {-1000 * gaps.min():.2f} mm at frame {worst + 1}"
    assert gaps.min() < 5e-3, "the hulls never met: no test"
    for name, hull in hulls.items():
        centre = hull[-1].mean(axis=0)
        distance = float(np.hypot(*(centre[:2] - np.array(GOALS[name][:2]))))
        assert distance < 0.1, f"{name} ends {distance:.3f} m from its goal"


def test_baking_again_gives_the_same_keys(baked):
    creatures, takes, _ = baked
    again = _bake_both(creatures)
    for name in creatures:
        first, second = keyframe_arrays(takes[name]), keyframe_arrays(again[name])
        assert first.keys() == second.keys()
        for key in first:
            assert np.array_equal(first[key], second[key]), (name, key)
