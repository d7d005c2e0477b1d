"""Import and export of every shipped rig, the armature's rest frames, and the generated skin."""

import os
import shutil
import subprocess

import bpy
import numpy as np
import pytest
from mathutils import Vector

from conftest import RIGS, rig_path
from helpers import import_rig


def test_every_rig_is_shipped():
    assert {"huntsman", "tarantula", "house_spider"} <= set(RIGS)
    assert {"cockroach", "ant"} & set(RIGS), "a hexapod rig is missing"


def _core_world(core, path):
    from scuttle.io import rig

    skeleton = core.Skeleton.load(path)
    wp, wr = rig.world_frames(list(skeleton.parents), skeleton.positions, skeleton.rotations)
    return skeleton, wp, wr


@pytest.mark.parametrize("name", RIGS)
def test_import_rest_frames_match_the_file(empty, core, name):
    from scuttle.io import rig

    obj = import_rig(name)
    skeleton, wp, wr = _core_world(core, rig_path(name))
    bones = obj.data.bones
    assert [b.name for b in sorted(bones, key=lambda b: b["scuttle_index"])] == list(skeleton.names)
    k = rig.bone_axes_quat("+Y", "-Z")
    for i, bone_name in enumerate(skeleton.names):
        bone = bones[bone_name]
        parent = skeleton.parents[i]
        assert (bone.parent.name if bone.parent else None) == (
            skeleton.names[parent] if parent >= 0 else None)
        # rest matrix = the OGRE bone's frame in Z-up space = core frame * K
        expect = rig.quat_to_matrix(rig.quat_mul(wr[i], k))
        got = np.array(bone.matrix_local.to_3x3())
        np.testing.assert_allclose(got, expect, atol=2e-6, err_msg=bone_name)
        np.testing.assert_allclose(tuple(bone.head_local), wp[i], atol=1e-7, err_msg=bone_name)
        assert bone.length > 0
    # chain bones point at their (only) child: bone +Y along the bone, tail on the child's head
    for bone in bones:
        if len(bone.children) == 1:
            child = bone.children[0]
            assert (bone.tail_local - child.head_local).length < 1e-6 * max(1.0, bone.length) + 1e-7


@pytest.mark.parametrize("name", RIGS)
def test_export_round_trip(empty, core, tmp_path, name):
    obj = import_rig(name)
    out = str(tmp_path / f"{name}.skeleton.xml")
    assert bpy.ops.scuttle.export_skeleton(filepath=out, armature=obj.name) == {"FINISHED"}
    a = core.Skeleton.load(rig_path(name))
    b = core.Skeleton.load(out)
    assert list(a.names) == list(b.names)
    assert list(a.parents) == list(b.parents)
    np.testing.assert_allclose(np.array(b.positions), np.array(a.positions), atol=1e-6)
    qa, qb = np.array(a.rotations), np.array(b.rotations)
    np.testing.assert_allclose(np.abs(np.sum(qa * qb, axis=1)), 1.0, atol=1e-9)


def test_export_is_accepted_by_ogre_xml_converter(empty, core, tmp_path):
    converter = shutil.which("OgreXMLConverter")
    assert converter, "OgreXMLConverter (Debian ogre-1.12-tools) is not installed"
    obj = import_rig("huntsman")
    xml = str(tmp_path / "huntsman.skeleton.xml")
    assert bpy.ops.scuttle.export_skeleton(filepath=xml, armature=obj.name) == {"FINISHED"}
    binary = str(tmp_path / "huntsman.skeleton")
    back = str(tmp_path / "back.skeleton.xml")
    for src, dst in ((xml, binary), (binary, back)):
        run = subprocess.run([converter, "-q", src, dst], capture_output=True, text=True,
                             cwd=str(tmp_path), timeout=120)
        assert run.returncode == 0 and os.path.exists(dst), run.stdout + run.stderr
    a = core.Skeleton.load(xml)
    b = core.Skeleton.load(back)
    assert sorted(a.names) == sorted(b.names)
    index = {n: i for i, n in enumerate(b.names)}
    for i, n in enumerate(a.names):
        j = index[n]
        pa, pb = a.parents[i], b.parents[j]
        assert (a.names[pa] if pa >= 0 else None) == (b.names[pb] if pb >= 0 else None)
        np.testing.assert_allclose(b.positions[j], a.positions[i], atol=1e-5)
        assert abs(abs(np.dot(a.rotations[i], b.rotations[j])) - 1) < 1e-6


def _islands(mesh):
    # loose parts of the mesh, as sets of vertex indices
    parent = list(range(len(mesh.vertices)))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for e in mesh.edges:
        a, b = find(e.vertices[0]), find(e.vertices[1])
        parent[a] = b
    groups = {}
    for i in range(len(mesh.vertices)):
        groups.setdefault(find(i), set()).add(i)
    return list(groups.values())


@pytest.mark.parametrize("name", RIGS)
def test_skin_is_weighted_and_follows_the_bones(empty, core, name):
    from scuttle.blender import creature

    obj = import_rig(name)
    c = creature.build(core, obj)
    skins = [o for o in bpy.data.objects if o.type == "MESH" and o.parent == obj]
    assert len(skins) == 1
    skin = skins[0]
    mods = [m for m in skin.modifiers if m.type == "ARMATURE"]
    assert mods and mods[0].object == obj
    mesh = skin.data
    groups = {g.index: g.name for g in skin.vertex_groups}
    assert set(groups.values()) <= set(obj.data.bones.keys())
    for v in mesh.vertices:
        weights = [(groups[g.group], g.weight) for g in v.groups if g.weight > 0]
        assert len(weights) == 1 and weights[0][1] == pytest.approx(1.0)
    # one separate sub-mesh per jointed leg bone, plus the body parts
    islands = _islands(mesh)
    leg_bone_names = {c.names[b] for bones in c.leg_bones for b in bones[:-1]}
    island_bones = []
    for island in islands:
        owners = {groups[g.group] for i in island for g in mesh.vertices[i].groups}
        assert len(owners) == 1, "a sub-mesh is bound to one bone"
        island_bones.append(owners.pop())
    assert leg_bone_names <= set(island_bones)
    assert sum(b in leg_bone_names for b in island_bones) == len(leg_bone_names)
    body = [b for b in island_bones if b not in leg_bone_names]
    assert len(body) >= 2, "cephalothorax + abdomen, or head, thorax and abdomen"
    # the skin follows a posed bone
    bone = c.names[c.leg_bones[0][1]]
    vid = next(i for i, v in enumerate(mesh.vertices)
               if any(groups[g.group] == bone for g in v.groups))
    depsgraph = bpy.context.evaluated_depsgraph_get()
    before = Vector(skin.evaluated_get(depsgraph).data.vertices[vid].co)
    pose_bone = obj.pose.bones[bone]
    pose_bone.rotation_quaternion = (0.9238795, 0.3826834, 0.0, 0.0)
    bpy.context.view_layer.update()
    depsgraph = bpy.context.evaluated_depsgraph_get()
    after = Vector(skin.evaluated_get(depsgraph).data.vertices[vid].co)
    expect = pose_bone.matrix @ obj.data.bones[bone].matrix_local.inverted() @ before
    assert (after - expect).length < 1e-6
    assert (after - before).length > 1e-5


def test_import_applies_the_species_preset(empty, core):
    obj = import_rig("tarantula")
    s = obj.scuttle
    assert s.species == "tarantula" and s.leg_count == 8 and s.preset_name == "tarantula"
    assert s.detection == "naming"
    assert [l.bone for l in s.legs] == [f"{side}{n}_coxa" for side in "LR" for n in range(1, 5)]


def test_import_sorts_bones_into_sets(empty, core):
    from scuttle.blender import compat

    obj = import_rig("huntsman")
    if compat.has_bone_collections():
        sets = {c.name: {b.name for b in c.bones} for c in obj.data.collections}
    else:
        sets = {}
        for pose_bone in obj.pose.bones:
            if pose_bone.bone_group is not None:
                sets.setdefault(pose_bone.bone_group.name, set()).add(pose_bone.name)
    assert "L1_femur" in sets["Legs"] and "R4_foot" in sets["Legs"]
    assert sets["Body"] == {"cephalothorax", "abdomen"}
