"""Every bad input of the issue gets its own clear error and leaves the file unchanged, through
the operator and through the headless entry point."""

import hashlib
import os

import bpy
import pytest

from conftest import error_lines, run_cli
from helpers import build_scene, import_rig, snapshot


def _bake_fails(armature, expect, **kwargs):
    before = snapshot()
    args = dict(armature=armature.name, goal="0.5,0,0", use_frame_range=True, frame_start=1,
                frame_end=30)
    args.update(kwargs.pop("override", {}))
    args.update(kwargs)
    with pytest.raises(RuntimeError) as info:
        bpy.ops.scuttle.bake(**args)
    message = str(info.value)
    for text in expect:
        assert text in message, message
    assert snapshot() == before, "a failed bake changed the file"
    return message


@pytest.fixture
def walker(empty):
    _, collection = build_scene("flat")
    armature = import_rig("huntsman")
    armature.scuttle.environment = collection
    return armature


def _spine(context):
    from scuttle.blender import armature as arm
    import numpy as np

    return arm.create_armature(context, "Spine", ["pelvis", "spine", "neck"], [-1, 0, 1],
                               np.array([[0, 0, 0.1], [0, 0, 0.1], [0, 0, 0.1]]),
                               np.tile([1.0, 0, 0, 0], (3, 1)))


def test_armature_without_legs(empty):
    build_scene("flat")
    spine = _spine(bpy.context)
    message = _bake_fails(spine, ["no detectable legs", "Spine", "3 bones", "pelvis"])
    assert "found 0 legs" in message


def test_leg_without_end_effector(walker):
    bpy.context.view_layer.objects.active = walker
    bpy.ops.object.mode_set(mode="EDIT")
    bones = walker.data.edit_bones
    spur = bones.new("L1_spur")
    spur.head = bones["L1_metatarsus"].head
    spur.tail = bones["L1_metatarsus"].head + bones["L1_metatarsus"].vector * 0.5
    spur.parent = bones["L1_metatarsus"]
    bpy.ops.object.mode_set(mode="OBJECT")
    _bake_fails(walker, ["L1_coxa", "no end effector"])


def test_preset_for_another_number_of_legs(walker):
    message = _bake_fails(walker, ["6 legs", "8 legs"], preset="cockroach")
    assert "cockroach" in message


def test_empty_environment(walker):
    hollow = bpy.data.collections.new("Hollow")
    bpy.context.scene.collection.children.link(hollow)
    walker.scuttle.environment = hollow
    _bake_fails(walker, ["environment is empty", "Hollow"])


def test_no_visible_mesh_at_all(empty):
    armature = import_rig("huntsman")
    _bake_fails(armature, ["environment is empty", "no visible mesh"])


def test_goal_neither_object_nor_point(walker):
    _bake_fails(walker, ["goal 'Nowhere' is neither an object nor an X,Y,Z point"],
                goal="Nowhere")
    _bake_fails(walker, ["goal '1,2,x' is not X,Y,Z"], goal="1,2,x")


def test_zero_length_frame_range(walker):
    _bake_fails(walker, ["frame range 10-10 has zero length"], frame_start=10, frame_end=10)


def test_bad_armature_choice(walker):
    _bake_fails(walker, ["'Ground' is a mesh, not an armature"], override={"armature": "Ground"})


# the same through the command line ----------------------------------------------------------

def _sha(path):
    with open(path, "rb") as handle:
        return hashlib.sha256(handle.read()).hexdigest()


@pytest.fixture
def saved_blend(walker, tmp_path):
    _spine(bpy.context)
    hollow = bpy.data.collections.new("Hollow")
    bpy.context.scene.collection.children.link(hollow)
    path = str(tmp_path / "scene.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path, check_existing=False)
    return path


def _cli_fails(saved, tmp_path, args, expect):
    out = str(tmp_path / "out.blend")
    digest = _sha(saved)
    result = run_cli("bake", *args, *(["--out", out] if "--out" not in args else []),
                     blend=saved)
    lines = error_lines(result)
    assert result.returncode != 0, result.stdout[-2000:]
    assert len(lines) == 1, result.stderr
    for text in expect:
        assert text in lines[0], lines[0]
    assert not os.path.exists(out), "no output file on error"
    assert _sha(saved) == digest, "the opened .blend is unchanged"
    return lines[0]


CLI_CASES = [
    (["--armature", "Spine"], ["no detectable legs", "Spine"]),
    (["--armature", "huntsman", "--preset", "cockroach"], ["6 legs", "8 legs"]),
    (["--armature", "huntsman", "--environment", "Hollow"], ["environment is empty"]),
    (["--armature", "huntsman", "--environment", "Nothing"], ["no collection named 'Nothing'"]),
    (["--armature", "huntsman", "--goal", "Nowhere"], ["neither an object", "Nowhere"]),
    (["--armature", "huntsman", "--frames", "5-5"], ["zero length"]),
    (["--armature", "huntsman", "--preset", "no_such_species"], ["no preset named"]),
    (["--armature", "Nobody"], ["no object named 'Nobody'"]),
]


@pytest.mark.parametrize("args,expect", CLI_CASES, ids=[c[0][-1] for c in CLI_CASES])
def test_cli_bad_input(saved_blend, tmp_path, args, expect):
    _cli_fails(saved_blend, tmp_path, args, expect)


def test_cli_unwritable_blend(saved_blend, tmp_path):
    missing = str(tmp_path / "no" / "such" / "dir" / "x.blend")
    line = _cli_fails(saved_blend, tmp_path, ["--armature", "huntsman", "--out", missing],
                      ["cannot write", missing])
    assert "does not exist" in line
    folder = tmp_path / "taken.blend"
    folder.mkdir()
    _cli_fails(saved_blend, tmp_path, ["--armature", "huntsman", "--out", str(folder)],
               ["cannot write", "taken.blend"])
    _cli_fails(saved_blend, tmp_path, ["--armature", "huntsman", "--out",
                                       str(tmp_path / "x.txt")], ["must end in .blend"])


def test_cli_errors_without_a_blend(tmp_path):
    out = str(tmp_path / "o.blend")
    for args, text in ((["--rig", "huntsman", "--scene", "moon"], "unknown scene 'moon'"),
                       (["--rig", str(tmp_path / "none.skeleton.xml"), "--scene", "flat"],
                        "does not exist"),
                       (["--rig", "huntsman"], "open a .blend or give --scene"),
                       (["--rig", "huntsman", "--scene", "flat", "--goal", "1,2"],
                        "neither an object")):
        result = run_cli("bake", *args, "--out", out)
        lines = error_lines(result)
        assert result.returncode != 0 and len(lines) == 1 and text in lines[0], result.stderr
        assert not os.path.exists(out)
