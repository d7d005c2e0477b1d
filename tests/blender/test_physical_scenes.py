"""The physical built-in scenes baked in Blender, measured from the baked keyframes: the pile's
props at rest stay at rest, a tarantula crossing the pile reaches the far side and moves light
props but not heavy ones, a house spider gets nowhere up 70 degree glass but climbs the wooden
pane beside it, and dust appears only on sand, bigger for faster strikes."""

import bpy
import numpy as np
import pytest

from helpers import bake, build_scene, import_rig, keyframe_arrays

FPS = 60


def _quat_matrices(q):
    # (F, 4) wxyz -> (F, 3, 3)
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1)], 1)


def prop_drift(obj):
    """How far (m) any vertex of a prop gets from where it was at the first baked frame, from
    the keys of its baked action."""
    keys = keyframe_arrays(obj.animation_data.action)
    loc = np.stack([keys[("location", i)][:, 1] for i in range(3)], 1).astype(np.float64)
    quat = np.stack([keys[("rotation_quaternion", i)][:, 1] for i in range(4)], 1)
    co = np.empty(len(obj.data.vertices) * 3, dtype=np.float32)
    obj.data.vertices.foreach_get("co", co)
    local = co.reshape(-1, 3).astype(np.float64)
    points = np.einsum("fij,vj->fvi", _quat_matrices(quat.astype(np.float64)), local) + \
        loc[:, None]
    return float(np.linalg.norm(points - points[:1], axis=2).max())


def _rig(name, location, heading_deg=0.0):
    armature = import_rig(name)
    armature.location = location
    armature.scuttle.use_heading = True
    armature.scuttle.heading = np.radians(heading_deg)
    bpy.context.view_layer.update()
    return armature


def _pile_objects(geometry):
    return [bpy.data.objects[p.name] for p in geometry.props]


def _root_track(armature, frames):
    from helpers import measure_scenario

    return measure_scenario(armature, frames)["root"]


@pytest.fixture
def pile_at_rest(empty):
    geometry, collection = build_scene("pile")
    # the tarantula idles a metre away: nothing comes near the props
    armature = _rig("tarantula", (-1.0, 0.0, 0.0))
    bake(armature, (1, 601), seed=1, environment=collection, steering="IDLE")
    return geometry, {o.name: prop_drift(o) for o in _pile_objects(geometry)}


def test_pile_is_built_as_rigid_bodies_with_materials(empty):
    geometry, collection = build_scene("pile")
    objs = _pile_objects(geometry)
    assert len(objs) >= 30
    shapes = {o.rigid_body.collision_shape for o in objs}
    assert shapes == {"BOX", "CYLINDER", "CONVEX_HULL"}
    for prop, obj in zip(geometry.props, objs):
        assert obj.rigid_body.type == "ACTIVE" and obj.rigid_body.mass == pytest.approx(prop.mass)
        assert obj.material_slots[0].material.name == prop.material
    from scuttle.blender import props as props_mod

    read = [props_mod.read_prop(o, bpy.context.evaluated_depsgraph_get()) for o in objs]
    for prop, got in zip(geometry.props, read):
        assert got.shape == prop.shape
        assert np.allclose(got.position, prop.position, atol=1e-6)
        if prop.shape == "box":
            assert np.allclose(got.size, prop.size, atol=1e-6)
        if prop.shape == "cylinder":
            assert np.allclose((got.size[0], got.size[2]), (prop.size[0], prop.size[2]),
                               atol=1e-6)


def test_pile_boxes_and_cylinders_at_rest_stay_at_rest(pile_at_rest):
    geometry, drift = pile_at_rest
    worst = max((drift[p.name], p.name) for p in geometry.props if p.shape != "convex")
    print(f"pile at rest, boxes and cylinders: worst drift in 10 s {1000 * worst[0]:.3f} mm "
          f"({worst[1]})")
    assert worst[0] < 1e-3, worst


def test_pile_rocks_at_rest_stay_at_rest(pile_at_rest):
    geometry, drift = pile_at_rest
    worst = max((drift[p.name], p.name) for p in geometry.props if p.shape == "convex")
    print(f"pile at rest, rocks: worst drift in 10 s {1000 * worst[0]:.3f} mm ({worst[1]})")
    assert worst[0] < 1e-3, worst


def test_tarantula_crosses_the_pile_moving_light_props_only(empty):
    from scuttle.io import scenes

    geometry, collection = build_scene("pile")
    armature = _rig("tarantula", geometry.start)
    # the crossing is slow: the tarantula stalls at rock edges whose gap beyond is out of its
    # reach (it needs about 3150 frames, 52 s); the take leaves it room
    frames = (1, 4001)
    goal = ",".join(str(v) for v in geometry.goal)
    bake(armature, frames, seed=1, environment=collection, steering="GOAL", goal=goal,
         arrive_radius=0.02)
    root = _root_track(armature, range(frames[0], frames[1] + 1, 10))
    far = scenes.PILE_X0 + scenes.PILE_CELLS[0] * scenes.PILE_CELL
    drift = {o.name: prop_drift(o) for o in _pile_objects(geometry)}
    light = max(drift[p.name] for p in geometry.props if p.label == "light")
    heavy = max((drift[p.name], p.name) for p in geometry.props if p.label == "heavy")
    print(f"tarantula over the pile: highest root {1000 * root[:, 2].max():.1f} mm, end x "
          f"{root[-1, 0]:.3f} m (pile ends at {far:.2f}), light props moved up to "
          f"{1000 * light:.1f} mm, heavy up to {1000 * heavy[0]:.2f} mm ({heavy[1]})")
    assert root[:, 2].max() > 0.03, "it went around or through the pile, not over it"
    assert root[-1, 0] > far, "it did not reach the far side"
    assert light > 3e-3, "no light prop was displaced"
    assert heavy[0] < 1e-3, heavy


def test_a_take_baked_again_over_moved_props_is_the_same(empty):
    # the first take keys the props it moved; the second starts from those keys at frame 1,
    # which must give the props' start bit for bit, or the take drifts apart (mm in 100 frames)
    geometry, collection = build_scene("pile")
    armature = _rig("tarantula", geometry.start)
    goal = ",".join(str(v) for v in geometry.goal)
    props = [o for o in _pile_objects(geometry) if o.rigid_body.type == "ACTIVE"]
    takes = []
    for _ in range(2):
        action = bake(armature, (1, 240), seed=1, environment=collection, steering="GOAL",
                      goal=goal, arrive_radius=0.02)
        moved = {o.name: keyframe_arrays(o.animation_data.action) for o in props}
        takes.append((keyframe_arrays(action), moved))
    (first, first_props), (second, second_props) = takes
    assert any(abs(v[-1, 1] - v[0, 1]) > 1e-4 for keys in first_props.values()
               for v in keys.values()), "the take moved no prop"
    for k in first:
        np.testing.assert_array_equal(first[k], second[k], err_msg=str(k))
    for name in first_props:
        for k in first_props[name]:
            np.testing.assert_array_equal(first_props[name][k], second_props[name][k],
                                          err_msg=f"{name} {k}")


def _climb(pane):
    from scuttle.io import scenes

    geometry, collection = build_scene("glass")
    start, goal = geometry.points[f"{pane}_start"], geometry.points[f"{pane}_goal"]
    armature = _rig("house_spider", start)
    frames = (1, 601)
    bake(armature, frames, seed=1, environment=collection, steering="GOAL",
         goal=",".join(str(v) for v in goal), arrive_radius=0.005)
    root = _root_track(armature, range(frames[0], frames[1] + 1, 5))
    top = scenes.PANE_LENGTH * np.sin(np.radians(scenes.PANE_SLOPE))
    print(f"house spider at the {pane} pane: highest root {1000 * root[:, 2].max():.1f} mm of "
          f"{1000 * top:.0f} mm, end {np.round(root[-1], 3)}")
    return root, goal


def test_house_spider_gets_nowhere_up_glass(empty):
    root, _ = _climb("glass")
    assert root[:, 2].max() < 0.02
    # no dust on glass
    from scuttle.blender import dust

    assert dust.dust_objects() == []


def test_house_spider_climbs_the_wooden_pane(empty):
    root, goal = _climb("wood")
    assert root[:, 2].max() > 0.1
    assert np.linalg.norm(root[-1] - np.asarray(goal)) < 0.03


def test_dust_only_on_sand(empty):
    from scuttle.blender import dust
    from scuttle.io import scenes

    geometry, collection = build_scene("sand")
    armature = _rig("huntsman", geometry.start)
    take = bake(armature, (1, 361), seed=1, environment=collection, steering="VELOCITY",
                speed=0.25)
    objs = dust.dust_objects(take.name)
    assert len(objs) == 1
    mesh = objs[0].data
    co = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    root = _root_track(armature, range(1, 362, 10))
    print(f"dust on sand: {len(co)} puffs, x {co[:, 0].min():.3f}..{co[:, 0].max():.3f} m; "
          f"the root went {root[0, 0]:.3f} -> {root[-1, 0]:.3f} m")
    assert root[0, 0] < scenes.SAND_X0 - 0.1 and root[-1, 0] > scenes.SAND_X0 + 0.3
    assert len(co) > 10
    # every puff is on the sand, none on the wooden deck the creature walked first
    assert co[:, 0].min() >= scenes.SAND_X0 - 1e-3 and np.abs(co[:, 2]).max() < 1e-3
    # the evaluated point cloud: a puff is there from its frame for its lifetime only
    frame_attr = np.empty(len(mesh.vertices), dtype=np.float32)
    mesh.attributes["dust_frame"].data.foreach_get("value", frame_attr)
    probe = int(np.median(frame_attr)) + 5
    points, radii, _ = dust.evaluated_puffs(bpy.context, objs[0], probe)
    alive = ((probe - frame_attr) >= 0) & ((probe - frame_attr) < dust.LIFETIME)
    assert len(points) == int(alive.sum()) > 0 and (radii > 0).all()


def _dust_at(speed):
    from scuttle.blender import dust

    geometry, collection = build_scene("sand")
    armature = _rig("huntsman", geometry.points["sand_start"])
    take = bake(armature, (1, 241), seed=1, environment=collection, steering="VELOCITY",
                speed=speed)
    obj = dust.dust_objects(take.name)[0]
    mesh = obj.data
    birth = np.empty(len(mesh.vertices), dtype=np.float32)
    mesh.attributes["dust_frame"].data.foreach_get("value", birth)
    # every puff at its full size: the last frame of its life, measured as Blender evaluates it
    amount = np.empty(len(mesh.vertices), dtype=np.float32)
    mesh.attributes["dust_amount"].data.foreach_get("value", amount)
    sizes = []
    for frame in sorted(set(int(b) for b in birth))[:12]:
        _, radii, births = dust.evaluated_puffs(bpy.context, obj, frame + int(dust.LIFETIME) - 1)
        sizes.extend(radii[births == frame].tolist())
    bpy.ops.wm.read_homefile(use_empty=True)
    return len(birth), float(np.mean(sizes)), float(np.mean(amount))


def test_dust_grows_with_impact_speed(empty):
    slow_n, slow, slow_amount = _dust_at(0.05)
    fast_n, fast, fast_amount = _dust_at(0.25)
    print(f"dust puffs: slow walk {slow_n} puffs, mean amount {slow_amount:.2f}, full radius "
          f"{1000 * slow:.2f} mm; fast {fast_n} puffs, {fast_amount:.2f}, {1000 * fast:.2f} mm")
    assert slow_n > 5 and fast_n > 5
    # faster strikes kick up more (the core's test_material_sand_dust: > 1.2x per strike), and
    # the puffs Blender shows are bigger by at least the cube root of that
    assert fast_amount > 1.2 * slow_amount
    assert fast > 1.2 ** (1 / 3) * slow
