"""Tests of the _scuttle extension against docs/python_api.md (run with /usr/bin/python3 -m pytest)."""
import gc
import json
import math
import pathlib
import re
import sys
import threading

import numpy as np
import pytest

import _scuttle as sc

ROOT = pathlib.Path(__file__).resolve().parents[2]
RIGS = sorted((ROOT / "rigs").glob("*.skeleton.xml"))
PRESETS = sorted((ROOT / "presets").glob("*.json"))
HUNTSMAN_RIG = ROOT / "rigs" / "huntsman.skeleton.xml"
HUNTSMAN_PRESET = ROOT / "presets" / "huntsman.json"

OUTPUT_KEYS = ("root_position", "root_rotation", "bone_rotations", "leg_states", "leg_flags",
               "targets", "contacts", "contact_normals")


# ---------------------------------------------------------------------------------------------
# helpers


def huntsman_model():
    """The huntsman rig compiled with its preset."""
    return sc.Model(sc.Skeleton.load(str(HUNTSMAN_RIG)), sc.Attributes.load(str(HUNTSMAN_PRESET)))


def flat_world(size=4.0):
    """A committed world whose only surface is a size x size m square at z = 0 (two triangles)."""
    h = size / 2
    world = sc.World()
    positions = np.array([[-h, -h, 0.0], [h, -h, 0.0], [h, h, 0.0], [-h, h, 0.0]])
    triangles = np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int32)
    world.add_mesh(positions, triangles)
    world.commit()
    return world


def output_arrays(model, frames):
    """One NaN-filled buffer per output key, shaped as world.run expects."""
    b, legs = model.bone_count, model.leg_count
    return {
        "root_position": np.full((frames, 3), np.nan),
        "root_rotation": np.full((frames, 4), np.nan),
        "bone_rotations": np.full((frames, b, 4), np.nan),
        "leg_states": np.full((frames, legs), -1, dtype=np.int32),
        "leg_flags": np.full((frames, legs), -1, dtype=np.int32),
        "targets": np.full((frames, legs, 3), np.nan),
        "contacts": np.full((frames, legs, 3), np.nan),
        "contact_normals": np.full((frames, legs, 3), np.nan),
    }


def walk_to_goal(frames=120, dt=1.0 / 60.0, goal=(1.0, 0.0, 0.0)):
    """A huntsman on flat ground seeking goal for frames steps; returns (world, outputs, start)."""
    world = flat_world()
    model = huntsman_model()
    cid = world.add_creature(model, position=(0.0, 0.0, 0.0))
    start = np.array(world.read(cid)["root_position"])
    world.set_steering(cid, mode="goal", goal=goal)
    out = output_arrays(model, frames)
    world.run(frames, dt, [out])
    return world, out, start


def quat_norms(q):
    """Norms of the quaternions in the last axis."""
    return np.linalg.norm(np.asarray(q), axis=-1)


def three_bone_arrays():
    """A tiny root-hip-foot chain for Skeleton.from_arrays."""
    names = ["root", "hip", "foot"]
    parents = [-1, 0, 1]
    positions = np.array([[0.0, 0.0, 0.1], [0.05, 0.0, 0.0], [0.0, 0.0, -0.08]])
    c, s = math.cos(0.3), math.sin(0.3)
    rotations = np.array([[1.0, 0.0, 0.0, 0.0], [c, 0.0, s, 0.0], [1.0, 0.0, 0.0, 0.0]])
    return names, parents, positions, rotations


# ---------------------------------------------------------------------------------------------
# module


def test_module_constants():
    assert (sc.LEG_STANCE, sc.LEG_SWING, sc.LEG_SEARCH) == (0, 1, 2)
    assert (sc.FLAG_STRETCHED, sc.FLAG_HOP) == (1, 2)
    assert re.fullmatch(r"\d+\.\d+\.\d+", sc.__version__)
    assert issubclass(sc.ScuttleError, Exception)


def test_every_public_callable_has_a_docstring():
    for type_ in (sc.Skeleton, sc.Attributes, sc.Model, sc.World, sc.ScuttleError):
        assert type_.__doc__, type_
        for name, member in vars(type_).items():
            if not name.startswith("_"):
                assert getattr(member, "__doc__", None), f"{type_.__name__}.{name}"


def test_built_for_the_debian_python():
    assert sys.version_info[:2] == (3, 11)
    assert sc.__file__.startswith(str(ROOT / "addon" / "scuttle"))


def test_loaders_cannot_be_bypassed():
    with pytest.raises(TypeError):
        sc.Skeleton()
    with pytest.raises(TypeError):
        sc.Attributes()


# ---------------------------------------------------------------------------------------------
# Skeleton


def test_rigs_present():
    assert HUNTSMAN_RIG in RIGS


@pytest.mark.parametrize("path", RIGS, ids=lambda p: p.name)
def test_skeleton_load(path):
    skel = sc.Skeleton.load(str(path))
    n = skel.bone_count
    assert n > 0
    for prop in (skel.names, skel.parents, skel.ids, skel.positions, skel.rotations, skel.scales):
        assert isinstance(prop, list) and len(prop) == n
    assert len(set(skel.names)) == n
    assert all(-1 <= p < n for p in skel.parents)
    assert -1 in skel.parents
    assert all(len(p) == 3 for p in skel.positions)
    assert np.allclose(quat_norms(skel.rotations), 1.0, atol=1e-6)
    assert skel.animation_count >= 0
    for i, name in enumerate(skel.names):
        assert skel.find(name) == i
    assert skel.find("no such bone") == -1


def test_skeleton_load_accepts_pathlike_and_axes():
    a = sc.Skeleton.load(HUNTSMAN_RIG)
    b = sc.Skeleton.load(str(HUNTSMAN_RIG), up="+Y", forward="-Z")
    assert a.positions == b.positions
    # up +Z, forward +Y keeps the file's coordinates, OGRE's maps file (x, y, z) to (x, -z, y)
    c = sc.Skeleton.load(str(HUNTSMAN_RIG), up="+Z", forward="+Y")
    for (x, y, z), file_xyz in zip(a.positions, c.positions):
        assert file_xyz == pytest.approx((x, z, -y), abs=1e-9)


def test_skeleton_load_bad_axis():
    with pytest.raises(ValueError, match="up"):
        sc.Skeleton.load(str(HUNTSMAN_RIG), up="sideways")


def test_skeleton_save_round_trip(tmp_path):
    skel = sc.Skeleton.load(str(HUNTSMAN_RIG))
    out = tmp_path / "copy.skeleton.xml"
    skel.save(str(out))
    again = sc.Skeleton.load(str(out))
    assert again.names == skel.names
    assert again.parents == skel.parents
    assert again.ids == skel.ids
    assert np.allclose(again.positions, skel.positions, atol=1e-6)
    # q and -q are the same rotation
    dots = np.abs(np.sum(np.array(again.rotations) * np.array(skel.rotations), axis=1))
    assert np.allclose(dots, 1.0, atol=1e-6)
    assert np.allclose(again.scales, skel.scales, atol=1e-6)


def test_skeleton_missing_file():
    missing = str(ROOT / "rigs" / "does_not_exist.skeleton.xml")
    with pytest.raises(sc.ScuttleError, match="does_not_exist"):
        sc.Skeleton.load(missing)


def test_skeleton_bad_xml_names_the_file(tmp_path):
    bad = tmp_path / "broken.skeleton.xml"
    bad.write_text("<skeleton>\n  <bones>\n    <bone id='0' name='a'>\n</skeleton>\n")
    with pytest.raises(sc.ScuttleError) as info:
        sc.Skeleton.load(str(bad))
    assert "broken.skeleton.xml" in str(info.value)


def test_skeleton_from_arrays():
    names, parents, positions, rotations = three_bone_arrays()
    skel = sc.Skeleton.from_arrays(names, parents, positions, rotations)
    assert skel.bone_count == 3
    assert skel.names == names
    assert skel.parents == parents
    assert np.allclose(skel.positions, positions)
    assert np.allclose(skel.rotations, rotations)
    assert np.allclose(skel.scales, 1.0)
    assert skel.find("hip") == 1


def test_skeleton_from_arrays_accepts_other_buffers():
    names, parents, positions, rotations = three_bone_arrays()
    import array

    skel = sc.Skeleton.from_arrays(names, parents, array.array("d", positions.ravel()),
                                   memoryview(rotations.tobytes()).cast("d"))
    assert np.allclose(skel.positions, positions)


def test_skeleton_from_arrays_bad_sizes_and_types():
    names, parents, positions, rotations = three_bone_arrays()
    with pytest.raises(ValueError, match=r"positions.*9"):
        sc.Skeleton.from_arrays(names, parents, positions[:2], rotations)
    with pytest.raises(ValueError, match=r"rotations.*12"):
        sc.Skeleton.from_arrays(names, parents, positions, rotations[:2])
    with pytest.raises(ValueError, match="parents"):
        sc.Skeleton.from_arrays(names, parents[:2], positions, rotations)
    with pytest.raises(TypeError, match="positions"):
        sc.Skeleton.from_arrays(names, parents, positions.astype(np.float32), rotations)
    with pytest.raises(TypeError, match="rotations"):
        sc.Skeleton.from_arrays(names, parents, positions, np.zeros((4, 3)).T)
    with pytest.raises(TypeError, match="names"):
        sc.Skeleton.from_arrays(["root", 7, "foot"], parents, positions, rotations)


def test_skeleton_from_arrays_core_errors():
    names, parents, positions, rotations = three_bone_arrays()
    with pytest.raises(sc.ScuttleError):
        sc.Skeleton.from_arrays(names, [-1, 0, 5], positions, rotations)
    with pytest.raises(sc.ScuttleError):
        sc.Skeleton.from_arrays(["root", "root", "foot"], parents, positions, rotations)


# ---------------------------------------------------------------------------------------------
# Attributes


def test_presets_present():
    assert HUNTSMAN_PRESET in PRESETS


@pytest.mark.parametrize("path", PRESETS, ids=lambda p: p.name)
def test_attributes_load_and_round_trip(path):
    attrs = sc.Attributes.load(str(path))
    assert attrs.leg_count in (6, 8)
    assert attrs.gait in ("tripod", "ripple", "tetrapod", "wave")
    assert attrs.species
    d = attrs.to_dict()
    assert d["species"] == attrs.species
    assert d["legs"] == attrs.leg_count
    assert d["gait"] == attrs.gait
    assert len(d["per_leg"]) == attrs.leg_count
    again = sc.Attributes.parse(json.dumps(d))
    assert again.to_dict() == d
    # parsing the file's own text gives what loading it gave
    assert sc.Attributes.parse(path.read_text(), str(path)).to_dict() == d


@pytest.mark.parametrize("legs", [6, 8])
def test_attributes_default(legs):
    attrs = sc.Attributes.default(legs)
    assert attrs.leg_count == legs
    d = attrs.to_dict()
    assert len(d["per_leg"]) == legs
    assert sc.Attributes.parse(json.dumps(d)).to_dict() == d


def test_attributes_default_bad_leg_count():
    with pytest.raises(sc.ScuttleError):
        sc.Attributes.default(5)


def test_attributes_parse_error_has_position():
    text = '{\n  "species": "x",\n  "leg_count": ,\n}\n'
    with pytest.raises(sc.ScuttleError) as info:
        sc.Attributes.parse(text)
    assert re.search(r"<string>:\d+:\d+", str(info.value)), str(info.value)
    with pytest.raises(sc.ScuttleError, match=r"^mine\.json:\d+:\d+"):
        sc.Attributes.parse(text, source_name="mine.json")


def test_attributes_parse_bad_value_names_key():
    d = sc.Attributes.load(str(HUNTSMAN_PRESET)).to_dict()
    d["MaxSpeed"] = -1.0
    with pytest.raises(sc.ScuttleError, match="MaxSpeed"):
        sc.Attributes.parse(json.dumps(d))


def test_attributes_load_missing_file():
    with pytest.raises(sc.ScuttleError, match="nope.json"):
        sc.Attributes.load(str(ROOT / "presets" / "nope.json"))


# ---------------------------------------------------------------------------------------------
# Model


def test_model_info():
    skel = sc.Skeleton.load(str(HUNTSMAN_RIG))
    attrs = sc.Attributes.load(str(HUNTSMAN_PRESET))
    model = sc.Model(skel, attrs)
    assert model.bone_count == skel.bone_count
    assert model.leg_count == attrs.leg_count == 8
    assert 0 <= model.root_bone < skel.bone_count
    assert model.leg_detection in ("explicit", "naming", "geometry")
    legs = model.leg_count // 2
    expected = [f"L{i}" for i in range(1, legs + 1)] + [f"R{i}" for i in range(1, legs + 1)]
    assert [model.leg_info(i)["name"] for i in range(model.leg_count)] == expected
    for i in range(model.leg_count):
        info = model.leg_info(i)
        assert set(info) == {"name", "joint_count", "bones", "length", "rest_foot"}
        assert len(info["bones"]) == info["joint_count"] + 1
        assert all(0 <= b < skel.bone_count for b in info["bones"])
        assert info["length"] > 0
        assert len(info["rest_foot"]) == 3
        for j in range(info["joint_count"]):
            joint = model.joint_info(i, j)
            assert set(joint) == {"bone", "axis", "rest_deg", "min_deg", "max_deg", "stiffness"}
            assert joint["bone"] == info["bones"][j]
            assert np.linalg.norm(joint["axis"]) == pytest.approx(1.0, abs=1e-6)
            assert joint["min_deg"] <= joint["rest_deg"] <= joint["max_deg"]
            assert joint["stiffness"] > 0
        with pytest.raises(IndexError):
            model.joint_info(i, info["joint_count"])
    with pytest.raises(IndexError):
        model.leg_info(model.leg_count)
    with pytest.raises(IndexError):
        model.leg_info(-1)


def test_model_body_frame_is_orthonormal():
    frame = huntsman_model().body_frame()
    f, l, u = (np.array(frame[k]) for k in ("forward", "left", "up"))
    assert np.allclose([np.linalg.norm(f), np.linalg.norm(l), np.linalg.norm(u)], 1.0, atol=1e-6)
    assert np.allclose(np.cross(u, f), l, atol=1e-6)
    assert len(frame["origin"]) == 3


def test_model_explicit_leg_roots_match_detection():
    skel = sc.Skeleton.load(str(HUNTSMAN_RIG))
    attrs = sc.Attributes.load(str(HUNTSMAN_PRESET))
    detected = sc.Model(skel, attrs)
    roots = [skel.names[detected.leg_info(i)["bones"][0]] for i in range(detected.leg_count)]
    explicit = sc.Model(skel, attrs, leg_roots=roots)
    assert explicit.leg_detection == "explicit"
    for i in range(detected.leg_count):
        assert explicit.leg_info(i)["bones"] == detected.leg_info(i)["bones"]
    frame = detected.body_frame()
    given = sc.Model(skel, attrs, forward=frame["forward"], up=frame["up"])
    assert np.allclose(given.body_frame()["forward"], frame["forward"], atol=1e-6)


def test_model_bad_leg_roots():
    skel = sc.Skeleton.load(str(HUNTSMAN_RIG))
    attrs = sc.Attributes.load(str(HUNTSMAN_PRESET))
    with pytest.raises(sc.ScuttleError):
        sc.Model(skel, attrs, leg_roots=["no such bone"] * attrs.leg_count)
    with pytest.raises(TypeError):
        sc.Model(attrs, skel)


def test_model_leg_count_mismatch():
    skel = sc.Skeleton.load(str(HUNTSMAN_RIG))
    with pytest.raises(sc.ScuttleError):
        sc.Model(skel, sc.Attributes.default(6))


def test_model_outlives_its_inputs():
    skel = sc.Skeleton.load(str(HUNTSMAN_RIG))
    model = sc.Model(skel, sc.Attributes.load(str(HUNTSMAN_PRESET)))
    count = skel.bone_count
    del skel
    gc.collect()
    assert model.bone_count == count
    assert model.leg_info(0)["length"] > 0


def test_forward_kinematics_is_rigid():
    skel = sc.Skeleton.load(str(HUNTSMAN_RIG))
    model = sc.Model(skel, sc.Attributes.load(str(HUNTSMAN_PRESET)))
    b = model.bone_count
    rng = np.random.default_rng(7)
    rotations = rng.normal(size=(b, 4))
    rotations /= np.linalg.norm(rotations, axis=1, keepdims=True)
    out = np.full((b, 3), np.nan)
    model.forward_kinematics((0.5, -0.2, 0.1), (1.0, 0.0, 0.0, 0.0), 2.0, rotations, out)
    assert np.isfinite(out).all()
    # every bone sits at scale * its rest offset from its parent, whatever the rotations
    for i, parent in enumerate(skel.parents):
        if parent >= 0:
            expected = 2.0 * np.linalg.norm(skel.positions[i])
            assert np.linalg.norm(out[i] - out[parent]) == pytest.approx(expected, abs=1e-9)


def test_forward_kinematics_bad_buffers():
    model = huntsman_model()
    b = model.bone_count
    ident = np.tile([1.0, 0.0, 0.0, 0.0], (b, 1))
    with pytest.raises(ValueError, match=rf"out_positions.*{b * 3}"):
        model.forward_kinematics((0, 0, 0), (1, 0, 0, 0), 1.0, ident, np.zeros((b + 1, 3)))
    with pytest.raises(ValueError, match=rf"bone_rotations.*{b * 4}"):
        model.forward_kinematics((0, 0, 0), (1, 0, 0, 0), 1.0, ident[1:], np.zeros((b, 3)))
    readonly = np.zeros((b, 3))
    readonly.setflags(write=False)
    with pytest.raises(TypeError, match="out_positions"):
        model.forward_kinematics((0, 0, 0), (1, 0, 0, 0), 1.0, ident, readonly)
    with pytest.raises(ValueError, match="root_rotation"):
        model.forward_kinematics((0, 0, 0), (1, 0, 0), 1.0, ident, np.zeros((b, 3)))


# ---------------------------------------------------------------------------------------------
# World


def test_world_queries_on_flat_ground():
    world = flat_world()
    hit = world.raycast((0.3, 0.2, 1.0), (0.0, 0.0, -1.0), 10.0)
    assert hit is not None
    t, normal = hit
    assert t == pytest.approx(1.0, abs=1e-4)
    assert normal == pytest.approx((0.0, 0.0, 1.0), abs=1e-4)
    # an unnormalised direction measures t in metres all the same
    t2, _ = world.raycast((0.3, 0.2, 1.0), (0.0, 0.0, -5.0), 10.0)
    assert t2 == pytest.approx(1.0, abs=1e-4)
    assert world.raycast((0.3, 0.2, 1.0), (0.0, 0.0, 1.0), 10.0) is None
    assert world.raycast((0.3, 0.2, 1.0), (0.0, 0.0, -1.0), 0.5) is None
    point, normal = world.nearest_surface((0.5, -0.5, 0.3), 1.0)
    assert point == pytest.approx((0.5, -0.5, 0.0), abs=1e-4)
    assert normal[2] == pytest.approx(1.0, abs=1e-4)
    assert world.nearest_surface((0.5, -0.5, 3.0), 1.0) is None
    with pytest.raises(ValueError, match="direction"):
        world.raycast((0, 0, 1), (0, 0, 0), 1.0)


def test_world_mesh_buffer_checks():
    world = sc.World()
    positions = np.zeros((4, 3))
    with pytest.raises(TypeError, match="triangles"):
        world.add_mesh(positions, np.array([[0, 1, 2]], dtype=np.int64))
    with pytest.raises(TypeError, match="positions"):
        world.add_mesh(positions.astype(np.float32), np.array([[0, 1, 2]], dtype=np.int32))
    with pytest.raises(ValueError, match="positions"):
        world.add_mesh(np.zeros(10), np.array([[0, 1, 2]], dtype=np.int32))
    with pytest.raises(ValueError, match="triangles"):
        world.add_mesh(positions, np.array([0, 1], dtype=np.int32))


def test_world_state_errors_are_scuttle_errors():
    world = flat_world()
    with pytest.raises(sc.ScuttleError):
        world.add_mesh(np.zeros((3, 3)), np.array([[0, 1, 2]], dtype=np.int32))
    bad = sc.World()
    with pytest.raises(sc.ScuttleError):
        bad.add_mesh(np.zeros((3, 3)), np.array([[0, 1, 7]], dtype=np.int32))


def test_world_creature_bookkeeping():
    world = flat_world()
    model = huntsman_model()
    assert world.creature_count == 0
    assert world.add_creature(model) == 0
    assert world.add_creature(model, position=(1.0, 1.0, 0.0), heading=90.0, seed=3) == 1
    assert world.creature_count == 2
    with pytest.raises(IndexError):
        world.read(2)
    with pytest.raises(IndexError):
        world.set_steering(5, mode="idle")
    with pytest.raises(ValueError, match="mode"):
        world.set_steering(0, mode="run away")
    with pytest.raises(TypeError):
        world.add_creature("not a model")


def test_world_keeps_models_alive():
    world = flat_world()
    model = huntsman_model()
    before = sys.getrefcount(model)
    world.add_creature(model)
    assert sys.getrefcount(model) == before + 1
    bones = model.bone_count
    del model
    gc.collect()
    world.step(1.0 / 60.0)
    state = world.read(0)
    assert len(state["bone_rotations"]) == bones


def test_world_read_and_body_state():
    world = flat_world()
    model = huntsman_model()
    cid = world.add_creature(model)
    world.step(1.0 / 60.0)
    state = world.read(cid)
    assert set(state) == set(OUTPUT_KEYS)
    assert len(state["root_position"]) == 3
    assert len(state["root_rotation"]) == 4
    assert len(state["bone_rotations"]) == model.bone_count
    for key in ("leg_states", "leg_flags", "targets", "contacts", "contact_normals"):
        assert len(state[key]) == model.leg_count
    assert all(s in (sc.LEG_STANCE, sc.LEG_SWING, sc.LEG_SEARCH) for s in state["leg_states"])
    body = world.body_state(cid)
    assert set(body) == {"position", "rotation", "velocity", "elevation", "anchored"}
    assert 0 <= body["anchored"] <= model.leg_count
    assert body["elevation"] > 0


def test_world_run_walks_toward_goal():
    frames = 120
    goal = np.array([1.0, 0.0, 0.0])
    world, out, start = walk_to_goal(frames, goal=tuple(goal))
    model_legs = out["leg_states"].shape[1]
    for key in OUTPUT_KEYS:
        if out[key].dtype == np.float64:
            assert not np.isnan(out[key]).any(), key
    assert np.isin(out["leg_states"], [sc.LEG_STANCE, sc.LEG_SWING, sc.LEG_SEARCH]).all()
    assert ((out["leg_flags"] & ~(sc.FLAG_STRETCHED | sc.FLAG_HOP)) == 0).all()
    # a hop is a swing
    hopping = (out["leg_flags"] & sc.FLAG_HOP) != 0
    assert (out["leg_states"][hopping] == sc.LEG_SWING).all()
    assert np.allclose(quat_norms(out["root_rotation"]), 1.0, atol=1e-6)
    assert np.allclose(quat_norms(out["bone_rotations"]), 1.0, atol=1e-6)
    # the body moved toward the goal, at least half and at most all the way MaxSpeed allows
    max_speed = sc.Attributes.load(str(HUNTSMAN_PRESET)).to_dict()["MaxSpeed"]
    most = max_speed * frames / 60.0
    end = out["root_position"][-1]
    approach = np.linalg.norm(start[:2] - goal[:2]) - np.linalg.norm(end[:2] - goal[:2])
    assert 0.5 * most < approach <= most + 1e-6
    # its legs took steps, and anchored feet stand on the ground plane
    assert (out["leg_states"] == sc.LEG_SWING).any()
    stance = out["leg_states"] == sc.LEG_STANCE
    assert stance.any()
    assert np.allclose(out["contacts"][stance][:, 2], 0.0, atol=1e-4)
    assert np.allclose(out["contact_normals"][stance], (0.0, 0.0, 1.0), atol=1e-4)
    assert model_legs == 8
    # the last row is the state world.read reports now
    now = world.read(0)
    assert np.array_equal(out["root_position"][-1], now["root_position"])
    assert np.array_equal(out["leg_states"][-1], now["leg_states"])


def test_world_run_is_deterministic():
    _, a, _ = walk_to_goal(90)
    _, b, _ = walk_to_goal(90)
    for key in OUTPUT_KEYS:
        assert np.array_equal(a[key], b[key]), key


def test_world_run_matches_step_and_read():
    model = huntsman_model()
    frames, dt = 30, 1.0 / 60.0
    stepped = flat_world()
    ran = flat_world()
    for w in (stepped, ran):
        w.add_creature(model)
        w.set_steering(0, mode="velocity", velocity=(0.2, 0.0, 0.0))
    rows = []
    for _ in range(frames):
        stepped.step(dt)
        rows.append(stepped.read(0)["root_position"])
    out = {"root_position": np.zeros((frames, 3))}
    ran.run(frames, dt, [out])
    assert np.array_equal(out["root_position"], np.array(rows))


def test_world_run_subset_and_none_entries():
    world = flat_world()
    model = huntsman_model()
    world.add_creature(model)
    world.add_creature(model, position=(1.0, 1.0, 0.0))
    out = {"leg_states": np.full((10, model.leg_count), -1, dtype=np.int32)}
    world.run(10, 1.0 / 60.0, [None, out])
    assert (out["leg_states"] >= 0).all()
    world.run(0, 1.0 / 60.0, [])


def test_world_run_buffer_mismatches():
    world = flat_world()
    model = huntsman_model()
    world.add_creature(model)
    dt = 1.0 / 60.0
    with pytest.raises(ValueError, match=r"outputs\[0\]\['root_position'\].*30"):
        world.run(10, dt, [{"root_position": np.zeros((9, 3))}])
    with pytest.raises(ValueError, match="bone_rotations"):
        world.run(10, dt, [{"bone_rotations": np.zeros((10, model.bone_count + 1, 4))}])
    with pytest.raises(TypeError, match="leg_states"):
        world.run(10, dt, [{"leg_states": np.zeros((10, model.leg_count), dtype=np.int64)}])
    with pytest.raises(TypeError, match="targets"):
        world.run(10, dt, [{"targets": np.zeros((10, model.leg_count, 3), dtype=np.float32)}])
    with pytest.raises(TypeError, match="contacts"):
        world.run(10, dt, [{"contacts": np.zeros((model.leg_count, 3, 10)).T}])
    readonly = np.zeros((10, 3))
    readonly.setflags(write=False)
    with pytest.raises(TypeError, match="root_position"):
        world.run(10, dt, [{"root_position": readonly}])
    with pytest.raises(ValueError, match="unknown key"):
        world.run(10, dt, [{"root_positions": np.zeros((10, 3))}])
    with pytest.raises(ValueError, match="outputs"):
        world.run(10, dt, [None, None])
    with pytest.raises(TypeError):
        world.run(10, dt, [[np.zeros((10, 3))]])
    with pytest.raises(ValueError, match="frames"):
        world.run(-1, dt, [])
    # nothing was stepped by the failed calls: the creature is where a fresh one stands
    fresh = flat_world()
    fresh.add_creature(model)
    assert world.read(0)["root_position"] == fresh.read(0)["root_position"]


def test_world_run_animated_goal():
    frames = 120
    world = flat_world()
    model = huntsman_model()
    world.add_creature(model)
    goals = np.zeros((frames, 3))
    with pytest.raises(ValueError, match="goal"):
        world.run(frames, 1.0 / 60.0, [None], goals=[goals])
    world.set_steering(0, mode="goal", goal=(0.0, 0.0, 0.0))
    start = np.array(world.read(0)["root_position"])
    # the goal slides from beside the creature out to 1 m along -Y
    goals[:, 1] = -np.linspace(0.1, 1.0, frames)
    out = {"root_position": np.zeros((frames, 3))}
    with pytest.raises(ValueError, match=r"goals\[0\]"):
        world.run(frames, 1.0 / 60.0, [out], goals=[goals[1:]])
    world.run(frames, 1.0 / 60.0, [out], goals=[goals])
    assert out["root_position"][-1][1] < start[1] - 0.05


def test_world_step_without_creatures():
    world = flat_world()
    world.step(1.0 / 60.0)
    world.run(5, 1.0 / 60.0, [])


def test_world_run_releases_the_gil_and_guards_the_world():
    world = flat_world()
    world.add_creature(huntsman_model())
    world.set_steering(0, mode="velocity", velocity=(0.1, 0.0, 0.0))
    outcome = {"busy": 0, "error": None}

    def run():
        try:
            world.run(6000, 1.0 / 60.0, [{"root_position": np.zeros((6000, 3))}])
        except Exception as exc:  # reported below
            outcome["error"] = exc

    thread = threading.Thread(target=run)
    thread.start()
    # this thread keeps running Python while the other is inside run(); the world refuses it
    while thread.is_alive():
        try:
            world.creature_count  # holds the GIL throughout, so never blocks the run
        except RuntimeError:
            outcome["busy"] += 1
    thread.join()
    assert outcome["error"] is None
    assert outcome["busy"] > 0
    world.step(1.0 / 60.0)


def test_add_creature_orientation_options():
    world = flat_world()
    model = huntsman_model()
    feet = world.add_creature(model, orient_mode="feet", orient_swing_rate=20.0)
    legacy = world.add_creature(model, position=(0.5, 0.0, 0.0), orient_mode="raycast")
    assert (feet, legacy) == (0, 1)
    with pytest.raises(ValueError, match="orient_mode"):
        world.add_creature(model, orient_mode="sideways")
    with pytest.raises(sc.ScuttleError, match="orient_swing_rate"):
        world.add_creature(model, orient_swing_rate=-1.0)
    assert world.creature_count == 2
