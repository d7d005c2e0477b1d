"""The headless entry point: bake on a built-in scene or an opened .blend, the report, and the
import/export commands."""

import json

import bpy
import numpy as np

from conftest import error_lines, rig_path, run_cli
from helpers import build_scene, import_rig


def test_bake_builtin_stairs_scene(empty, tmp_path):
    out, report = str(tmp_path / "stairs.blend"), str(tmp_path / "stairs.json")
    result = run_cli("bake", "--rig", "huntsman", "--scene", "stairs", "--frames", "1-90",
                     "--seed", "7", "--fps", "60", "--out", out, "--report", report)
    assert result.returncode == 0, result.stderr[-3000:]
    assert not error_lines(result)
    assert "scuttle: baking huntsman: frame 89/89 (100%)" in result.stdout
    assert "baked 'Take 1 · huntsman · seed 7'" in result.stdout
    data = json.loads(open(report).read())
    assert data["legs"] == ["L1", "L2", "L3", "L4", "R1", "R2", "R3", "R4"]
    assert [f["frame"] for f in data["frames"]] == list(range(1, 91))
    assert data["seed"] == 7 and data["take"] == "Take 1 · huntsman · seed 7"
    leg = data["frames"][45]["legs"][3]
    assert leg["state"] in ("stance", "swing", "search")
    assert len(leg["target"]) == 3 and len(leg["contact"]) == 3
    bpy.ops.wm.open_mainfile(filepath=out)
    assert bpy.data.actions.get("Take 1 · huntsman · seed 7") is not None
    arm = bpy.data.objects["huntsman"]
    assert arm.animation_data.action.name == "Take 1 · huntsman · seed 7"
    assert (bpy.context.scene.frame_start, bpy.context.scene.frame_end) == (1, 90)
    assert {"Ground", "Stairs"} <= set(bpy.data.collections["Scuttle Environment"].objects.keys())
    assert "Cube" not in bpy.data.objects


def test_bake_opened_blend_in_place(empty, tmp_path):
    _, collection = build_scene("flat")
    armature = import_rig("huntsman")
    goal = bpy.data.objects.new("Target", None)
    goal.location = (0.4, 0.1, 0.0)
    bpy.context.scene.collection.objects.link(goal)
    path = str(tmp_path / "mine.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path, check_existing=False)
    result = run_cli("bake", "--armature", "huntsman", "--goal", "Target", "--frames", "1-60",
                     "--environment", collection.name, blend=path)
    assert result.returncode == 0, result.stderr[-3000:]
    bpy.ops.wm.open_mainfile(filepath=path)
    take = bpy.data.objects["huntsman"].animation_data.action
    assert take.name == "Take 1 · huntsman · seed 1"
    assert json.loads(take["scuttle_steering"])["goal_object"] == "Target"
    del armature


def test_heading_and_start(empty, tmp_path):
    out = str(tmp_path / "h.blend")
    result = run_cli("bake", "--rig", "huntsman", "--scene", "flat", "--frames", "1-2",
                     "--start", "0.2,-0.3,0.05", "--heading", "90", "--speed", "0",
                     "--out", out)
    assert result.returncode == 0, result.stderr[-3000:]
    bpy.ops.wm.open_mainfile(filepath=out)
    arm = bpy.data.objects["huntsman"]
    bpy.context.scene.frame_set(1)
    root = arm.pose.bones["cephalothorax"]
    world = arm.matrix_world @ root.matrix
    head = world.translation
    assert abs(head.x - 0.2) < 0.01 and abs(head.y + 0.3) < 0.01 and head.z < 0.02
    # the cephalothorax bone points backwards (rigs/README.md): facing +Y, it points to -Y
    backwards = world.to_3x3().col[1]
    assert backwards.normalized().dot((0, -1, 0)) > 0.95


def test_import_and_export_commands(tmp_path):
    blend = str(tmp_path / "rig.blend")
    result = run_cli("import-skeleton", rig_path("tarantula"), "--scale", "2", "--out", blend)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "imported tarantula (42 bones)" in result.stdout
    xml = str(tmp_path / "t.skeleton.xml")
    result = run_cli("export-skeleton", "--armature", "tarantula", "--out", xml, blend=blend)
    assert result.returncode == 0, result.stderr[-3000:]
    from scuttle.io import extension

    core = extension.load()
    a, b = core.Skeleton.load(rig_path("tarantula")), core.Skeleton.load(xml)
    assert list(a.names) == list(b.names)
    np.testing.assert_allclose(np.array(a.positions), np.array(b.positions), atol=1e-6)
    bad = run_cli("export-skeleton", "--armature", "nobody", "--out", xml, blend=blend)
    assert bad.returncode != 0 and len(error_lines(bad)) == 1


def test_unknown_command_is_one_line():
    result = run_cli("dance")
    assert result.returncode != 0
    lines = error_lines(result)
    assert len(lines) == 1 and "invalid choice: 'dance'" in lines[0]


def test_bake_along_a_curve_from_the_command_line(empty, tmp_path):
    _, collection = build_scene("flat")
    import_rig("huntsman")
    data = bpy.data.curves.new("Lane", "CURVE")
    data.dimensions = "3D"
    spline = data.splines.new("POLY")
    spline.points.add(1)
    spline.points[0].co = (0.0, 0.0, 0.0, 1.0)
    spline.points[1].co = (0.0, 0.3, 0.0, 1.0)
    bpy.context.scene.collection.objects.link(bpy.data.objects.new("Lane", data))
    path = str(tmp_path / "lane.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path, check_existing=False)
    out = str(tmp_path / "lane_out.blend")
    result = run_cli("bake", "--armature", "huntsman", "--path", "Lane", "--frames", "1-120",
                     "--out", out, blend=path)
    assert result.returncode == 0, result.stderr[-3000:]
    bpy.ops.wm.open_mainfile(filepath=out)
    take = bpy.data.objects["huntsman"].animation_data.action
    assert json.loads(take["scuttle_steering"])["path"] == "Lane"
    bad = run_cli("bake", "--armature", "huntsman", "--path", "Ground", "--frames", "1-10",
                  "--out", out + "2.blend", blend=path)
    assert bad.returncode != 0 and "is not a curve object" in error_lines(bad)[0]


def test_regenerate_a_take_headless(empty, tmp_path):
    first = str(tmp_path / "first.blend")
    result = run_cli("bake", "--rig", "huntsman", "--scene", "flat", "--frames", "1-40",
                     "--seed", "4", "--goal", "0.3,0.1,0", "--out", first)
    assert result.returncode == 0, result.stderr[-3000:]
    second = str(tmp_path / "second.blend")
    result = run_cli("bake", "--take", "Take 1 · huntsman · seed 4", "--out", second, blend=first)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "regenerated 'Take 1 · huntsman · seed 4' as 'Take 2 · huntsman · seed 4'" in result.stdout
    bpy.ops.wm.open_mainfile(filepath=second)
    from helpers import keyframe_arrays

    a = keyframe_arrays(bpy.data.actions["Take 1 · huntsman · seed 4"])
    b = keyframe_arrays(bpy.data.actions["Take 2 · huntsman · seed 4"])
    assert a.keys() == b.keys()
    for key in a:
        np.testing.assert_array_equal(a[key], b[key])
    bad = run_cli("bake", "--take", "Take 1 · huntsman · seed 4", "--seed", "5", blend=first)
    assert bad.returncode != 0 and "drop --seed" in error_lines(bad)[0]
