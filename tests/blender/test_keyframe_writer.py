"""The keyframe writer against synthetic arrays: bulk F-curves, root motion through an object
transform, per-bone rotations, and quaternion sign continuity."""

import bpy
import numpy as np
import pytest
from mathutils import Quaternion

from scuttle.blender import armature as arm, keyframes
from scuttle.io import rig


def _armature(context):
    names = ["body", "a", "b", "c"]
    parents = [-1, 0, 1, 2]
    positions = np.array([[0, 0, 0.01], [0.01, 0, 0], [0, 0, 0.02], [0, 0, 0.02]], float)
    rng = np.random.default_rng(11)
    rotations = rig.quat_normalize(rng.normal(size=(4, 4)))
    obj = arm.create_armature(context, "synthetic", names, parents, positions, rotations)
    obj.location = (0.3, -0.2, 0.1)
    obj.rotation_mode = "QUATERNION"
    obj.rotation_quaternion = Quaternion((0, 0, 1), 0.7)
    obj.scale = (1.5, 1.5, 1.5)
    context.view_layer.update()
    return obj, names


def test_root_motion_and_rotations_evaluate_as_written(empty):
    obj, names = _armature(bpy.context)
    frames = np.arange(1, 41, dtype=float)
    rng = np.random.default_rng(2)
    root_pos = np.cumsum(rng.normal(scale=0.01, size=(40, 3)), axis=0)
    root_rot = rig.quat_normalize(np.array([1, 0, 0, 0]) + np.cumsum(
        rng.normal(scale=0.05, size=(40, 4)), axis=0))
    child = {n: rig.quat_normalize(np.array([1, 0, 0, 0]) + rng.normal(scale=0.2, size=(40, 4)))
             for n in names[1:]}
    rest = np.array(obj.data.bones["body"].matrix_local)
    loc, rot = keyframes.root_basis(np.array(obj.matrix_world), rest, root_pos, root_rot)
    action = bpy.data.actions.new("synthetic take")
    written = keyframes.write_pose_channels(action, obj, frames, "body", loc,
                                            {"body": rot, **child})
    assert written == 3 + 4 * len(names)
    for fc in action.fcurves:
        assert len(fc.keyframe_points) == 40
        assert {k.interpolation for k in fc.keyframe_points} == {"LINEAR"}
    for p in obj.pose.bones:
        p.rotation_mode = "QUATERNION"
    obj.animation_data_create().action = action
    scale = obj.matrix_world.to_scale()[0]
    for f in (1, 17, 40):
        bpy.context.scene.frame_set(f)
        world = obj.matrix_world @ obj.pose.bones["body"].matrix
        t, q, s = world.decompose()
        np.testing.assert_allclose(tuple(t), root_pos[f - 1], atol=1e-6)
        assert abs(abs(q.dot(Quaternion(tuple(root_rot[f - 1])))) - 1) < 1e-6
        assert s[0] == pytest.approx(scale, rel=1e-6)
        for n in names[1:]:
            pb = obj.pose.bones[n]
            parent = pb.parent
            expect = (parent.matrix @ (parent.bone.matrix_local.inverted() @ pb.bone.matrix_local)
                      @ Quaternion(tuple(child[n][f - 1])).to_matrix().to_4x4())
            np.testing.assert_allclose(np.array(pb.matrix), np.array(expect), atol=1e-5)


def test_quaternion_signs_are_made_continuous(empty):
    obj, names = _armature(bpy.context)
    q = np.tile(rig.quat_normalize(np.array([[0.3, 0.5, -0.2, 0.7]])), (10, 1))
    q[1::2] *= -1.0
    action = bpy.data.actions.new("signs")
    keyframes.write_pose_channels(action, obj, np.arange(10.0), "body", np.zeros((10, 3)),
                                  {"a": q})
    w = [fc for fc in action.fcurves if fc.data_path.endswith('["a"].rotation_quaternion')
         and fc.array_index == 0][0]
    values = [k.co[1] for k in w.keyframe_points]
    assert np.allclose(values, values[0])


def test_bulk_writer_handles_long_takes_quickly(empty):
    import time

    obj, names = _armature(bpy.context)
    frames = np.arange(1, 3001, dtype=float)
    q = rig.quat_normalize(np.random.default_rng(0).normal(size=(3000, 4)))
    action = bpy.data.actions.new("long")
    began = time.perf_counter()
    keyframes.write_pose_channels(action, obj, frames, "body", np.zeros((3000, 3)),
                                  {n: q for n in names})
    seconds = time.perf_counter() - began
    assert sum(len(fc.keyframe_points) for fc in action.fcurves) == 3000 * (3 + 16)
    assert seconds < 2.0, f"writing 57k keys took {seconds:.2f} s"
