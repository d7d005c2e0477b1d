"""The extension's props, materials and strikes, and the bpy-free material table."""

import importlib
import pathlib
import sys

import numpy as np
import pytest

import _scuttle as scuttle

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "addon"))
materials = importlib.import_module("scuttle.io.materials")


def load_model(name):
    """A rig compiled with its preset."""
    skeleton = scuttle.Skeleton.load(str(ROOT / "rigs" / f"{name}.skeleton.xml"))
    return scuttle.Model(skeleton, scuttle.Attributes.load(str(ROOT / "presets" / f"{name}.json")))


def ground(world, half=2.0):
    pos = np.array([[-half, -half, 0], [half, -half, 0], [half, half, 0], [-half, half, 0]],
                   dtype=np.float64)
    world.add_mesh(pos, np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int32))


def test_dropped_box_lands_and_run_writes_prop_poses():
    w = scuttle.World()
    ground(w)
    box = w.add_prop("box", size=(0.1, 0.1, 0.1), dynamic=True, mass=0.2,
                     position=(0.0, 0.0, 0.5))
    still = w.add_prop("sphere", size=(0.05, 0, 0), position=(0.5, 0, 0.05))
    w.commit()
    assert w.prop_count == 2
    frames = 120
    pos = np.zeros((frames, 2, 3))
    rot = np.zeros((frames, 2, 4))
    assert w.run(frames, 1 / 60, [], props={"position": pos, "rotation": rot}) == 0
    assert pos[0, box, 2] < 0.5 and abs(pos[-1, box, 2] - 0.05) < 2e-3
    assert np.allclose(pos[:, still], (0.5, 0, 0.05)) and np.allclose(rot[:, still], (1, 0, 0, 0))
    assert w.read_prop(box)[0] == pytest.approx(tuple(pos[-1, box]))


def test_bad_props_and_materials_raise():
    w = scuttle.World(max_props=1)
    ground(w)
    with pytest.raises(ValueError, match="shape"):
        w.add_prop("cone")
    with pytest.raises(scuttle.ScuttleError, match="mass"):
        w.add_prop("box", dynamic=True, mass=0.0)
    with pytest.raises(scuttle.ScuttleError, match="no material 3"):
        w.add_prop("box", material=3)
    glass = w.add_material("Glass", friction=0.1, slip_angle=30)
    assert w.find_material("GLASS") == glass == 1 and w.material_count == 2
    with pytest.raises(scuttle.ScuttleError, match="already defined"):
        w.add_material("glass")
    with pytest.raises(scuttle.ScuttleError, match="restitution"):
        w.add_material("rubber", restitution=2.0)
    w.set_mesh_material(0, glass)
    with pytest.raises(scuttle.ScuttleError, match="no mesh 1"):
        w.set_mesh_material(1, glass)
    w.add_prop("box")
    with pytest.raises(scuttle.ScuttleError, match="max_props"):
        w.add_prop("box")


def test_sand_strikes_through_run():
    model = load_model("huntsman")
    w = scuttle.World()
    ground(w)
    w.set_mesh_material(0, w.add_material("sand", dust=40))
    w.commit()
    cid = w.add_creature(model)
    w.set_steering(cid, mode="velocity", velocity=(0.2, 0, 0))
    strikes = np.zeros((500, 8))
    n = w.run(120, 1 / 60, [None], strikes=strikes)
    assert n > 10
    rows = strikes[:n]
    assert np.all(np.diff(rows[:, 0]) >= 0) and np.all(rows[:, 1] == cid)
    assert np.allclose(rows[:, 7], 40 * rows[:, 6]) and np.all(np.abs(rows[:, 5]) < 1e-3)


def test_material_table_parses_and_names_file_line_col_key(tmp_path):
    table = materials.table()
    assert {"glass", "wood", "sand", "default"} <= set(table)
    assert materials.lookup(table, "GLASS").slip_angle < 90
    assert table["default"] == materials.Material("default")
    user = tmp_path / "mine.json"
    user.write_text('{"materials": {\n  "Rubber": {"friction": 1.5},\n  "glass": {"dust": 1}\n}}')
    merged = materials.table(str(user))
    assert merged["rubber"].friction == 1.5 and merged["glass"].dust == 1.0
    user.write_text('{"materials": {\n  "ice": {\n    "friction": "low"}}}')
    with pytest.raises(materials.MaterialError) as e:
        materials.load(str(user))
    assert str(e.value) == f"{user}:3:17: materials.ice.friction: expected a number"
    with pytest.raises(materials.MaterialError, match=r":1:36: materials.x.slip_angle: must be"):
        materials.parse('{"materials": {"x": {"slip_angle": 200}}}', "t.json")
