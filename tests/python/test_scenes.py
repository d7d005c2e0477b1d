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


def test_the_knot_is_walked_on_its_outside_along_its_top():
    # the route lies on the tube's top, never inside it: 0.03 m straight up from the centre line
    # was 3 mm inside where the tube climbs
    geometry = scenes.scene("torus_knot")
    route = geometry.route
    assert np.allclose(route[0], geometry.start) and np.allclose(route[-1], geometry.goal)
    centre = scenes.torus_knot_points()
    dense = np.concatenate([np.linspace(a, b, 8, endpoint=False)
                            for a, b in zip(centre, np.roll(centre, -1, axis=0))])
    # the 16-sided tube's faces lie between r cos(pi / 16) and r from the centre line
    for point in route:
        from_axis = np.min(np.linalg.norm(dense - point, axis=1))
        assert 0.03 * np.cos(np.pi / 16) - 1e-4 <= from_axis <= 0.03 + 1e-4, point
    # the start faces along the tube: its heading about the start's normal, from world +X
    tangent = centre[1] - centre[-1]
    tangent /= np.linalg.norm(tangent)
    normal = (np.asarray(geometry.start) - centre[0]) / 0.03
    x = np.array([1.0, 0.0, 0.0]) - normal[0] * normal
    x /= np.linalg.norm(x)
    angle = np.radians(geometry.heading)
    facing = np.cos(angle) * x + np.sin(angle) * np.cross(normal, x)
    assert facing @ tangent > 0.999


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


def test_the_knot_tube_closes_without_a_twist():
    # every face of the tube lies along the curve, the seam's too: rings joined with the frame's
    # 174-degree turn over one round had seam faces across the tube, facing along it
    knot = scenes.scene("torus_knot").meshes[0]
    path = scenes.torus_knot_points()
    tangents = scenes.path_tangents(path, True)
    a, b, c = (knot.positions[knot.triangles[:, k]] for k in range(3))
    normals = np.cross(b - a, c - a)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    rings = knot.triangles[:, 0] // 16
    along = np.abs(np.einsum("ij,ij->i", normals, tangents[rings]))
    turn = np.degrees(np.arcsin(along.max()))
    assert along.max() < 0.1, f"a face turns {turn:.0f} degrees along the tube"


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


def test_scene_props_are_valid_and_deterministic():
    for name in NAMES:
        first, second = scenes.scene(name), scenes.scene(name)
        assert len(first.props) == len(second.props)
        for a, b in zip(first.props, second.props):
            assert a.shape in scenes.PROP_SHAPES and a.mass > 0
            assert a.position == b.position and a.rotation == b.rotation and a.size == b.size
            assert np.isclose(np.linalg.norm(a.rotation), 1.0)
            mesh = a.local_mesh()
            assert signed_volume(mesh) > 0, f"{name}/{a.name}: not a solid facing out"
            if a.shape == "box":
                assert np.allclose(mesh.positions.max(0) - mesh.positions.min(0), a.size)


def test_prop_meshes_enclose_their_shapes():
    for shape, size, volume in (("box", (0.1, 0.2, 0.3), 0.006),
                                ("cylinder", (0.1, 0.0, 0.2), np.pi * 0.01 * 0.2),
                                ("sphere", (0.1, 0.0, 0.0), 4 / 3 * np.pi * 0.001),
                                ("capsule", (0.1, 0.0, 0.2),
                                 np.pi * 0.01 * 0.2 + 4 / 3 * np.pi * 0.001)):
        mesh = scenes.PropData("p", shape, size, 1.0, None, (0, 0, 0)).local_mesh(sides=32)
        assert signed_volume(mesh) == pytest.approx(volume, rel=0.03), shape
        extent = mesh.positions.max(0) - mesh.positions.min(0)
        if shape != "box":
            assert extent[0] == pytest.approx(2 * size[0])
            assert extent[2] == pytest.approx(2 * size[0] * (shape != "cylinder") + size[2])


def _support_polygon(prop):
    """The prop's outline where it stands (its lowest face) and its top face, world xy."""
    world = prop.world_mesh().positions
    z = world[:, 2]
    return world[np.isclose(z, z.min(), atol=1e-9)], world[np.isclose(z, z.max(), atol=1e-9)]


def test_pile_is_a_heap_of_light_and_heavy_props():
    geometry = scenes.scene("pile")
    props = geometry.props
    assert len(props) >= 30
    assert {p.shape for p in props} == {"box", "cylinder", "convex"}
    light = [p for p in props if p.label == "light"]
    heavy = [p for p in props if p.label == "heavy"]
    assert len(light) >= 8 and len(heavy) >= 8 and len(light) + len(heavy) == len(props)
    assert all(p.mass == scenes.PILE_LIGHT_MASS and p.material == "Wood" for p in light)
    assert all(p.mass == scenes.PILE_HEAVY_MASS and p.material == "Stone" for p in heavy)
    tops = [p.world_mesh().positions[:, 2].max() for p in props]
    assert 0.03 < max(tops) < 0.06  # climbable by a tarantula (legs 5-6 cm)
    # start before the heap, the goal beyond it, both on the ground
    xs = np.concatenate([p.world_mesh().positions[:, 0] for p in props])
    assert geometry.start[0] < xs.min() - 0.05 and geometry.goal[0] > xs.max() + 0.05
    assert geometry.start[2] == 0.0 and geometry.goal[2] == 0.0


def test_pile_props_rest_without_interpenetrating():
    """Every prop stands on the ground or centred on one prop's flat top (its bottom face at the
    support's top, its centre of mass above the support), and no two props overlap: the outline
    circles of props on different supports never meet, and stacked props touch only at the
    support's top."""
    props = scenes.scene("pile").props
    meshes = [p.world_mesh().positions for p in props]
    lows = [m[:, 2].min() for m in meshes]
    highs = [m[:, 2].max() for m in meshes]
    centres = [np.array(p.position[:2]) for p in props]
    radii = [np.linalg.norm(m[:, :2] - c, axis=1).max() for m, c in zip(meshes, centres)]
    support = {}
    for i, p in enumerate(props):
        bottom, _ = _support_polygon(p)
        assert len(bottom) >= 3, f"{p.name} does not stand on a face"
        if abs(lows[i]) < 1e-9:
            support[i] = None
            continue
        below = [j for j in range(len(props)) if abs(highs[j] - lows[i]) < 1e-9
                 and np.linalg.norm(centres[j] - centres[i]) < 1e-9]
        assert len(below) == 1, f"{p.name} floats at {lows[i]:.4f} m"
        j = below[0]
        support[i] = j
        # centred on a support at least as wide, whose top face holds the centre
        _, top = _support_polygon(props[j])
        assert radii[i] <= radii[j] + 1e-9
        ring = top[:, :2] - centres[i]
        ring = ring[np.linalg.norm(ring, axis=1) > 1e-9]
        ring = ring[np.argsort(np.arctan2(ring[:, 1], ring[:, 0]))]
        edges = np.roll(ring, -1, axis=0) - ring
        inner = np.abs(np.cross(edges, -ring)) / np.linalg.norm(edges, axis=1)
        assert inner.min() > 0.004, f"{p.name}: its centre is near the edge of {props[j].name}"
    for i in range(len(props)):
        for j in range(i + 1, len(props)):
            overlap_z = min(highs[i], highs[j]) - max(lows[i], lows[j])
            if overlap_z <= 1e-9:
                continue  # one above the other (stacked or not)
            gap = np.linalg.norm(centres[i] - centres[j]) - radii[i] - radii[j]
            assert gap > 0.005, f"{props[i].name} and {props[j].name} are {gap:.4f} m apart"
    # the heap has three layers
    depth = {}
    for i in range(len(props)):
        k, n = i, 0
        while support[k] is not None:
            k, n = support[k], n + 1
        depth[i] = n
    assert max(depth.values()) == 2


def test_rocks_are_convex_and_rest_on_a_face():
    for p in scenes.scene("pile").props:
        if p.shape != "convex":
            continue
        pts, tris = p.positions, p.triangles
        a, b, c = (pts[tris[:, k]] for k in range(3))
        n = np.cross(b - a, c - a)
        # every vertex on the inner side of every face plane: convex
        assert (np.einsum("tj,vtj->vt", n, pts[:, None] - a[None]) <= 1e-12).all(), p.name
        assert np.isclose(pts[:, 2].min(), 0.0) and (pts[:, 2] >= 0).all()
        assert p.label == "heavy"


def test_panes_are_steep_glass_and_wood_with_goals_at_their_tops():
    geometry = scenes.scene("glass")
    meshes = {m.name: m for m in geometry.meshes}
    assert meshes["GlassPane"].material == "Glass" and meshes["WoodPane"].material == "Wood"
    for pane in ("glass", "wood"):
        mesh = meshes[f"{pane.capitalize()}Pane"]
        assert signed_volume(mesh) > 0
        a, b, c = (mesh.positions[mesh.triangles[:, k]] for k in range(3))
        n = np.cross(b - a, c - a)
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        slopes = np.degrees(np.arccos(np.clip(n[:, 2], -1, 1)))
        # the face toward the start (normal against +X) is the 70 degree slope
        front = n[:, 0] < -0.1
        assert np.allclose(slopes[front], scenes.PANE_SLOPE)
        goal, start = geometry.points[f"{pane}_goal"], geometry.points[f"{pane}_start"]
        assert nearest_distance(goal, [mesh]) < 1e-9
        assert goal[2] > 0.7 * mesh.positions[:, 2].max()
        assert nearest_distance(start, geometry.meshes) < 1e-9 and start[2] == 0.0
        lo, hi = mesh.positions[:, 1].min(), mesh.positions[:, 1].max()
        assert lo < goal[1] < hi and lo < start[1] < hi
    assert meshes["GlassPane"].positions[:, 1].max() < meshes["WoodPane"].positions[:, 1].min()


def test_sand_lies_past_the_wooden_deck():
    geometry = scenes.scene("sand")
    meshes = {m.name: m for m in geometry.meshes}
    deck, sand = meshes["Deck"], meshes["Sand"]
    assert deck.material == "Wood" and sand.material == "Sand"
    assert np.allclose(deck.positions[:, 2], 0) and np.allclose(sand.positions[:, 2], 0)
    assert deck.positions[:, 0].max() == pytest.approx(scenes.SAND_X0)
    assert sand.positions[:, 0].min() == pytest.approx(scenes.SAND_X0)
    assert geometry.start[0] < scenes.SAND_X0 < geometry.goal[0]
    assert nearest_distance(geometry.goal, [sand]) < 1e-9


def test_materials_of_the_scenes_are_in_the_shipped_table():
    import json

    known = json.loads((ROOT / "presets/materials/materials.json").read_text())["materials"]
    for name in NAMES:
        geometry = scenes.scene(name)
        for item in list(geometry.meshes) + list(geometry.props):
            if item.material is not None:
                assert item.material.lower() in known, (name, item.name, item.material)
