"""The bpy-free layer: take names, parsing, scenes, headings, path following, metrics, report."""

import json

import numpy as np
import pytest

from scuttle.io import metrics, report, rig, scenes, steering, takes


def test_take_names_and_numbering():
    assert takes.take_name(3, "huntsman", 7) == "Take 3 · huntsman · seed 7"
    parsed = takes.parse_take_name("Take 12 · house_spider · seed 0.001")
    assert parsed == takes.TakeName(12, "house_spider", 0)
    assert takes.parse_take_name("Walk cycle") is None
    assert takes.next_take_number([]) == 1
    assert takes.next_take_number(["Take 1 · a · seed 1", "Take 4 · b · seed 2", "x"]) == 5
    assert takes.unique_take_name(2, "a", 1, ["Take 2 · a · seed 1"]) == (3, "Take 3 · a · seed 1")


def test_frame_range_and_vectors():
    assert steering.parse_frames("1-600") == (1, 600)
    assert steering.parse_frames("-10-5") == (-10, 5)
    for bad in ("10-10", "20-5", "abc", "3"):
        with pytest.raises(ValueError):
            steering.parse_frames(bad)
    with pytest.raises(ValueError, match="zero length"):
        steering.parse_frames("10-10")
    assert steering.parse_vector("1, 2.5,-3") == (1.0, 2.5, -3.0)
    for bad in ("1,2", "a,b,c", "1,2,nan"):
        with pytest.raises(ValueError):
            steering.parse_vector(bad)
    assert steering.looks_like_vector("1,2,3") and not steering.looks_like_vector("Goal")


def test_heading_directions():
    np.testing.assert_allclose(steering.heading_direction((0, 0, 1), 0), (1, 0, 0), atol=1e-12)
    np.testing.assert_allclose(steering.heading_direction((0, 0, 1), 90), (0, 1, 0), atol=1e-12)
    # a wall facing -X: +X is parallel to its normal, so heading 0 is world +Y
    np.testing.assert_allclose(steering.heading_direction((-1, 0, 0), 0), (0, 1, 0), atol=1e-12)
    tilted = np.array([0.0, -0.3, 1.0]) / np.linalg.norm([0.0, -0.3, 1.0])
    d = steering.heading_direction(tuple(tilted), 37.0)
    assert abs(d @ tilted) < 1e-12 and abs(np.linalg.norm(d) - 1) < 1e-12


def test_path_follower_moves_forward_only():
    follower = steering.PathFollower(np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0]], float), 0.2)
    assert follower.length == pytest.approx(2.0)
    np.testing.assert_allclose(follower.goal(np.array([0.5, 0.1, 0])), (0.7, 0, 0))
    # stepping back does not pull the goal back
    np.testing.assert_allclose(follower.goal(np.array([0.1, 0.0, 0])), (0.7, 0, 0))
    np.testing.assert_allclose(follower.goal(np.array([1.0, 0.95, 0])), (1, 1, 0))
    with pytest.raises(ValueError):
        steering.PathFollower(np.zeros((3, 3)), 0.1)


def test_stairs_geometry():
    mesh = scenes.stairs()
    p = mesh.positions[mesh.triangles]
    normals = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    # outward faces only: treads up, risers toward -X, two side walls and the back wall
    ups = normals[:, 2] > 0.99
    tread_heights = np.unique(np.round(p[ups][:, 0, 2], 6))
    np.testing.assert_allclose(tread_heights, scenes.STAIR_RISER * np.arange(1, scenes.STAIR_COUNT + 1))
    risers = normals[:, 0] < -0.99
    riser_x = np.unique(np.round(p[risers][:, 0, 0], 6))
    np.testing.assert_allclose(np.diff(riser_x), scenes.STAIR_TREAD)
    assert not np.any(normals[:, 2] < -0.5), "the staircase has no downward faces"
    # shared vertices: no duplicates after welding
    assert len(np.unique(np.round(mesh.positions, 9), axis=0)) == len(mesh.positions)
    assert scenes.stairs_height(np.array([-0.1, 0.05, 0.13, 5.0]), np.zeros(4))[1] == pytest.approx(0.05)


def test_scenes_by_name():
    assert {s.name for s in (scenes.scene("flat"), scenes.scene("stairs"))} == {"flat", "stairs"}
    with pytest.raises(ValueError, match="known: .*flat.*stairs"):
        scenes.scene("moon")
    stairs = scenes.stairs_scene()
    assert stairs.goal[2] == pytest.approx(scenes.STAIR_COUNT * scenes.STAIR_RISER)


def test_quaternion_helpers():
    rng = np.random.default_rng(3)
    q = rig.quat_normalize(rng.normal(size=(50, 4)))
    m = rig.quat_to_matrix(q)
    back = rig.matrix_to_quat(m)
    assert np.allclose(np.abs(np.sum(back * q, axis=1)), 1, atol=1e-12)
    v = rng.normal(size=(50, 3))
    np.testing.assert_allclose(rig.quat_rotate(q, v), np.einsum("nij,nj->ni", m, v), atol=1e-12)
    signs = np.array([[1], [-1], [1], [-1], [1], [-1]])
    cont = rig.make_hemisphere_continuous(np.repeat(q[:1], 6, axis=0) * signs)
    assert np.all(np.sum(cont[1:] * cont[:-1], axis=1) > 0)
    k = rig.bone_axes_quat("+Y", "-Z")
    np.testing.assert_allclose(rig.quat_rotate(k, [0, 1, 0]), [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(rig.axis_change("+Y", "-Z") @ [1, 2, 3], [1, -3, 2])


def test_world_local_frames_round_trip():
    rng = np.random.default_rng(5)
    parents = [-1, 0, 1, 1, 0]
    pos = rng.normal(size=(5, 3))
    rot = rig.quat_normalize(rng.normal(size=(5, 4)))
    wp, wr = rig.world_frames(parents, pos, rot)
    lp, lr = rig.local_frames(parents, wp, wr)
    np.testing.assert_allclose(lp, pos, atol=1e-12)
    assert np.allclose(np.abs(np.sum(lr * rot, axis=1)), 1, atol=1e-12)


def test_metrics_detect_sliding_and_penetration():
    frames, legs = 40, 2
    feet = np.zeros((frames, legs, 3))
    heights = np.zeros((frames, legs))
    # leg 0: planted at x=0 for 18 frames, swings, lands skimming in one frame, planted at
    # x=0.02; leg 1: slides while down
    feet[20:, 0, 0] = 0.02
    feet[22, 0, 0] = 0.019
    heights[18:22, 0] = [0.003, 0.006, 0.006, 0.003]
    feet[:, 1, 0] = np.linspace(0, 0.004, frames)
    normals = np.tile([0.0, 0.0, 1.0], (frames, legs, 1))
    depths = np.zeros((frames, legs, 3))
    depths[5, 1, 2] = 0.0008
    q = metrics.walk_quality(feet, heights, normals, depths, np.array([0.05, 0.05]))
    assert q.max_slide[0] < 1e-12, "the landing frame is not part of the planted stance"
    assert q.max_slide[1] == pytest.approx(0.002, rel=0.06)
    assert q.max_depth == pytest.approx(0.0008)
    assert q.min_planted == 1
    assert q.runs_per_leg == [2, 1]


def test_report_codes_match_the_core():
    # the report names the core's leg states and flag bits without loading the extension
    from scuttle.io import extension
    sc = extension.load()
    assert report.LEG_STATE_NAMES == {sc.LEG_STANCE: "stance", sc.LEG_SWING: "swing",
                                      sc.LEG_SEARCH: "search"}
    assert (report.FLAG_STRETCHED, report.FLAG_HOP) == (sc.FLAG_STRETCHED, sc.FLAG_HOP)


def test_report_layout(tmp_path):
    outputs = {"leg_states": np.array([[0, 1], [2, 0]], np.int32),
               "leg_flags": np.array([[0, 3], [0, 0]], np.int32),
               "targets": np.arange(12, dtype=float).reshape(2, 2, 3),
               "contacts": np.ones((2, 2, 3)), "root_position": np.zeros((2, 3))}
    data = report.build_report({"species": "x"}, [1, 2], ["L1", "R1"], outputs)
    path = tmp_path / "r.json"
    report.write_report(str(path), data)
    back = json.loads(path.read_text())
    assert back["legs"] == ["L1", "R1"] and back["species"] == "x"
    leg = back["frames"][0]["legs"][1]
    assert leg == {"leg": "R1", "state": "swing", "stretched": True, "hopping": True,
                   "target": [3.0, 4.0, 5.0], "contact": [1.0, 1.0, 1.0]}
    assert back["frames"][0]["legs"][0]["hopping"] is False
    assert back["frames"][1]["legs"][0]["state"] == "search"
    assert back["frames"][1]["anchored"] == 1


def test_stairs_scene_ground_has_no_surface_inside_the_staircase():
    scene = scenes.stairs_scene()
    ground, steps = scene.meshes
    lo, hi = steps.positions.min(axis=0), steps.positions.max(axis=0)
    centres = ground.positions[ground.triangles].mean(axis=1)
    under = ((centres[:, 0] > lo[0]) & (centres[:, 0] < hi[0]) & (centres[:, 1] > lo[1])
             & (centres[:, 1] < hi[1]))
    assert not under.any()
    p = ground.positions[ground.triangles]
    area = np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum() / 2
    assert area == pytest.approx(6.0 * 6.0 - (hi[0] - lo[0]) * (hi[1] - lo[1]))
