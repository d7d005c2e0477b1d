"""The add-on's built-in scenes (bpy-free numpy geometry): valid, deterministic, closed solids
facing out, and starts and goals on a surface."""

import importlib.util
import pathlib
import sys

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
# loaded by path: the add-on package itself needs bpy
_spec = importlib.util.spec_from_file_location("scuttle_scenes", ROOT / "addon/scuttle/io/scenes.py")
scenes = importlib.util.module_from_spec(_spec)
sys.modules["scuttle_scenes"] = scenes
_spec.loader.exec_module(scenes)

NAMES = sorted(scenes.SCENES)


def segment_distance(p, a, b):
    """Distance from p to each segment a[i]..b[i]."""
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.einsum("ij,ij->i", ab, ab), 0.0, 1.0)
    return np.linalg.norm(a + t[:, None] * ab - p, axis=1)


def nearest_distance(point, meshes):
    """Exact distance from point to the nearest triangle of meshes."""
    p = np.asarray(point, dtype=np.float64)
    best = np.inf
    for mesh in meshes:
        a, b, c = (mesh.positions[mesh.triangles[:, k]] for k in range(3))
        n = np.cross(b - a, c - a)
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        height = np.einsum("ij,ij->i", p - a, n)
        q = p - height[:, None] * n
        # inside the triangle when q is on the inner side of all three edges
        inside = np.ones(len(a), dtype=bool)
        for u, v in ((a, b), (b, c), (c, a)):
            inside &= np.einsum("ij,ij->i", np.cross(v - u, q - u), n) >= -1e-12
        edges = np.minimum(np.minimum(segment_distance(p, a, b), segment_distance(p, b, c)),
                           segment_distance(p, c, a))
        best = min(best, float(np.min(np.where(inside, np.abs(height), edges))))
    return best


@pytest.mark.parametrize("name", NAMES)
def test_scene_geometry_is_valid(name):
    geometry = scenes.scene(name)
    assert geometry.meshes, name
    for mesh in geometry.meshes:
        assert mesh.positions.dtype == np.float64 and mesh.positions.shape[1] == 3
        assert mesh.triangles.dtype == np.int32 and mesh.triangles.shape[1] == 3
        assert np.isfinite(mesh.positions).all()
        assert mesh.triangles.min() >= 0 and mesh.triangles.max() < len(mesh.positions)
        a, b, c = (mesh.positions[mesh.triangles[:, k]] for k in range(3))
        area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
        assert area.min() > 1e-10, f"{name}/{mesh.name}: a degenerate triangle"


@pytest.mark.parametrize("name", NAMES)
def test_scene_is_deterministic(name):
    first, second = scenes.scene(name), scenes.scene(name)
    assert [m.name for m in first.meshes] == [m.name for m in second.meshes]
    for a, b in zip(first.meshes, second.meshes):
        assert np.array_equal(a.positions, b.positions)
        assert np.array_equal(a.triangles, b.triangles)
    assert first.start == second.start and first.goal == second.goal


@pytest.mark.parametrize("name", NAMES)
def test_start_and_goal_lie_on_a_surface(name):
    geometry = scenes.scene(name)
    assert nearest_distance(geometry.start, geometry.meshes) < 0.01, f"{name}: start"
    assert nearest_distance(geometry.goal, geometry.meshes) < 0.01, f"{name}: goal"


def signed_volume(mesh):
    """Volume enclosed by a closed mesh: positive when its faces point outward."""
    a, b, c = (mesh.positions[mesh.triangles[:, k]] for k in range(3))
    return float(np.sum(np.einsum("ij,ij->i", a, np.cross(b, c))) / 6.0)


def test_closed_solids_face_outward_and_the_room_inward():
    table = scenes.scene("table").meshes[1]
    assert signed_volume(table) == pytest.approx(0.6 * 0.6 * 0.3)
    room = scenes.scene("box_room").meshes[0]
    assert signed_volume(room) == pytest.approx(-1.0 * 1.0 * 0.5)
    knot = scenes.scene("torus_knot").meshes[0]
    # a tube of radius r around a closed curve of length L encloses about pi r^2 L
    path = scenes.torus_knot_points()
    length = np.sum(np.linalg.norm(np.roll(path, -1, axis=0) - path, axis=1))
    assert signed_volume(knot) == pytest.approx(np.pi * 0.03 ** 2 * length, rel=0.1)
    pole = scenes.scene("pole").meshes[1]
    assert signed_volume(pole) == pytest.approx(np.pi * 0.015 ** 2 * 1.0, rel=0.05)


def test_unknown_scene_names_the_known_ones():
    with pytest.raises(ValueError, match="known: .*torus_knot"):
        scenes.scene("moon")


@pytest.mark.parametrize("name", NAMES)
def test_the_core_stands_and_walks_on_the_scene(name):
    import _scuttle as sc

    geometry = scenes.scene(name)
    world = sc.World()
    for mesh in geometry.meshes:
        world.add_mesh(np.ascontiguousarray(mesh.positions).ravel(),
                       np.ascontiguousarray(mesh.triangles).ravel())
    world.commit()
    model = sc.Model(sc.Skeleton.load(str(ROOT / "rigs" / "huntsman.skeleton.xml")),
                     sc.Attributes.load(str(ROOT / "presets" / "huntsman.json")))
    cid = world.add_creature(model, position=geometry.start, heading=geometry.heading)
    world.set_steering(cid, mode="goal", goal=geometry.goal, arrive_radius=0.02)
    frames = 60
    out = {"root_position": np.zeros((frames, 3)),
           "bone_rotations": np.zeros((frames, model.bone_count, 4)),
           "leg_states": np.zeros((frames, model.leg_count), dtype=np.int32)}
    world.run(frames, 1.0 / 60.0, [out])
    assert np.isfinite(out["root_position"]).all() and np.isfinite(out["bone_rotations"]).all()
    # it starts on the surface nearest its start point, and has feet on it
    assert nearest_distance(out["root_position"][0], geometry.meshes) < 0.02
    assert (out["leg_states"][0] == sc.LEG_STANCE).sum() >= model.leg_count // 2
