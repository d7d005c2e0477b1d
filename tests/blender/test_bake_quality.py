"""Bakes on flat ground and on the stairs, measured from the keyframes as Blender evaluates them
(frame_set + pose bone matrices; the surface from the scene's triangles), never from the core's
own report."""

import math

import bpy
import numpy as np
import pytest

from helpers import add_goal_empty, bake, build_scene, import_rig, measure

# 10 s at 60 fps on flat ground; 15 s up the stairs, a climb of ten risers (each a wall to the
# huntsman) that takes 9.8-10.5 s depending on the seed (twelve seeds, 3 to 41)
FRAMES = {"flat": (1, 600), "flat_turn": (1, 600), "stairs": (1, 900)}
ARRIVE = 0.02            # metres
SCENE_NAMES = ("flat", "flat_turn", "stairs")
SCENES = SCENE_NAMES


@pytest.fixture(scope="module")
def takes():
    """Bakes once per scene and keeps the samples for the checks below."""
    from scuttle.io import extension

    try:
        extension.load()
    except extension.ExtensionMissing as exc:
        pytest.fail(str(exc))
    results = {}
    for name in SCENE_NAMES:
        bpy.ops.wm.read_homefile(use_empty=True)
        geometry, collection = build_scene(name.split("_")[0])
        armature = import_rig("huntsman")
        goal = add_goal_empty(geometry.goal)
        # facing the goal, as in the core's scenario test; "flat_turn" starts facing the rig's
        # own forward (+Y), a quarter turn away from the goal
        heading = {} if name == "flat_turn" else {"use_heading": True, "heading": 0.0}
        bake(armature, FRAMES[name], seed=3, goal=goal.name, environment=collection,
             arrive_radius=ARRIVE, steering="GOAL", **heading)
        samples = measure(armature, FRAMES[name])
        elev = armature.scuttle.init_elev * armature.scale[0]
        results[name] = (geometry, samples, samples.quality(), elev)
    bpy.ops.wm.read_homefile(use_empty=True)
    return results


@pytest.mark.parametrize("scene", SCENES)
def test_planted_feet_do_not_slide(takes, scene):
    _, samples, q, _ = takes[scene]
    assert min(q.runs_per_leg) >= 3, f"every foot plants repeatedly: {q.runs_per_leg}"
    worst = int(np.argmax(q.max_slide / q.leg_lengths))
    assert q.max_slide_fraction < 0.01, (
        f"{scene}: a planted foot (leg {worst}) slid {q.max_slide[worst] * 1000:.2f} mm = "
        f"{q.max_slide_fraction * 100:.2f} % of its leg")


@pytest.mark.parametrize("scene", SCENES)
def test_no_leg_goes_below_the_surface(takes, scene):
    _, samples, q, _ = takes[scene]
    assert q.max_depth_fraction < 0.01, (
        f"{scene}: a leg point is {q.max_depth * 1000:.2f} mm below the surface = "
        f"{q.max_depth_fraction * 100:.2f} % of a leg")


@pytest.mark.parametrize("scene", SCENES)
def test_half_the_feet_are_planted_every_frame(takes, scene):
    _, samples, q, _ = takes[scene]
    legs = samples.feet.shape[1]
    worst = int(np.argmin(q.planted_per_frame))
    assert q.min_planted >= legs // 2, (
        f"{scene}: only {q.min_planted} of {legs} feet planted at frame {samples.frames[worst]}")
    assert np.max(q.contact_offset) < 0.01 * np.min(q.leg_lengths), "feet reach the surface"


@pytest.mark.parametrize("scene", SCENES)
def test_body_follows_the_surface(takes, scene):
    geometry, samples, q, elev = takes[scene]
    clearance = samples.root_clearance
    assert np.all(clearance > 0), f"{scene}: the body went into the surface"
    assert np.all(clearance < 3 * elev), (
        f"{scene}: the body left the surface ({clearance.max() * 1000:.1f} mm, "
        f"elevation {elev * 1000:.1f} mm)")
    tilt = np.degrees(np.arccos(np.clip(samples.root_up[:, 2], -1, 1)))
    if scene.startswith("flat"):
        assert tilt.max() < 5.0, f"flat: the body tilts {tilt.max():.1f} degrees"
        assert np.all(np.abs(samples.root_height - elev) < 0.5 * elev)
    else:
        from scuttle.io import scenes

        top = scenes.STAIR_COUNT * scenes.STAIR_RISER
        climbing = (samples.root[:, 0] > 0.25 + 0.1) & (samples.root[:, 2] < top - 0.05)
        assert climbing.sum() > 30, "the creature spends time on the staircase"
        pitch = np.mean(tilt[climbing])
        slope = math.degrees(math.atan2(scenes.STAIR_RISER, scenes.STAIR_TREAD))
        assert 0.3 * slope < pitch < 2.0 * slope, (
            f"stairs: mean body pitch {pitch:.1f} degrees on a {slope:.1f} degree staircase")
        assert samples.root[-1, 2] > top, "the body ends on the top landing"


@pytest.mark.parametrize("scene", SCENES)
def test_goal_is_reached(takes, scene):
    geometry, samples, q, elev = takes[scene]
    distance = np.linalg.norm(samples.root - np.asarray(geometry.goal), axis=1)
    assert distance[-1] < ARRIVE + 3 * elev, (
        f"{scene}: {distance[-1]:.3f} m from the goal after {len(distance)} frames")
