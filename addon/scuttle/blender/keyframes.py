"""Writing baked poses as keyframes with bulk calls (keyframe_points.add + foreach_set).

Never ``keyframe_insert`` per key: one F-curve of F keys costs one ``add`` and two ``foreach_set``
calls, whatever F is.
"""

from __future__ import annotations

import bpy
import numpy as np

from ..io import rig
from . import compat

_INTERPOLATION = {}


def _interpolation_value(name: str) -> int:
    if name not in _INTERPOLATION:
        items = bpy.types.Keyframe.bl_rna.properties["interpolation"].enum_items
        _INTERPOLATION[name] = items[name].value
    return _INTERPOLATION[name]


def write_fcurve(fcurves, data_path: str, index: int, group: str, frames: np.ndarray,
                 values: np.ndarray, interpolation: str = "LINEAR") -> bpy.types.FCurve:
    """Creates one F-curve keyed at every frame with values, in bulk."""
    count = len(frames)
    if len(values) != count:
        raise ValueError(f"{data_path}[{index}]: {len(values)} values for {count} frames")
    fcurve = compat.new_fcurve(fcurves, data_path, index, group)
    points = fcurve.keyframe_points
    points.add(count)
    co = np.empty((count, 2), dtype=np.float32)
    co[:, 0] = frames
    co[:, 1] = values
    points.foreach_set("co", co.ravel())
    points.foreach_set("interpolation", np.full(count, _interpolation_value(interpolation), np.int32))
    fcurve.update()
    return fcurve


def root_basis(object_matrix: np.ndarray, rest_matrix: np.ndarray, positions: np.ndarray,
               rotations: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pose-bone location (F, 3) and rotation (F, 4) of a root bone whose world transform must be
    (positions, rotations), for an armature object matrix (4x4, uniform scale) and the bone's rest
    matrix in armature space (4x4)."""
    obj = np.asarray(object_matrix, dtype=np.float64)
    rest = np.asarray(rest_matrix, dtype=np.float64)
    scale = float(np.cbrt(abs(np.linalg.det(obj[:3, :3]))))
    obj_rot = obj[:3, :3] / scale
    rest_rot = rest[:3, :3]
    rest_rot = rest_rot / np.linalg.norm(rest_rot, axis=0)
    local = (np.asarray(positions, dtype=np.float64) - obj[:3, 3]) @ obj_rot / scale
    location = (local - rest[:3, 3]) @ rest_rot
    to_rest = rig.matrix_to_quat(rest_rot.T @ obj_rot.T)
    rotation = rig.quat_mul(np.broadcast_to(to_rest, np.shape(rotations)), rotations)
    return location, rig.quat_normalize(rotation)


def write_pose_channels(action: bpy.types.Action, id_data: bpy.types.ID, frames: np.ndarray,
                        root_name: str, root_location: np.ndarray,
                        rotations: dict[str, np.ndarray]) -> int:
    """Keys the root bone's location and every listed bone's rotation_quaternion; returns the
    number of F-curves written. Quaternions are made sign-continuous so they interpolate."""
    fcurves = compat.action_fcurves(action, id_data)
    frames = np.asarray(frames, dtype=np.float64)
    written = 0
    path = f'pose.bones["{bpy.utils.escape_identifier(root_name)}"]'
    for axis in range(3):
        write_fcurve(fcurves, path + ".location", axis, root_name, frames, root_location[:, axis])
        written += 1
    for name, quats in rotations.items():
        path = f'pose.bones["{bpy.utils.escape_identifier(name)}"].rotation_quaternion'
        continuous = rig.make_hemisphere_continuous(quats, axis=0)
        for component in range(4):
            write_fcurve(fcurves, path, component, name, frames, continuous[:, component])
            written += 1
    return written
