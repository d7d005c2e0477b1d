"""Armatures <-> the core's skeleton arrays.

Each Blender bone's rest matrix (``bone.matrix_local``) is the OGRE bone's world frame as the
file has it (its +Y along the bone, towards its child), expressed in the armature's Z-up space.
The core keeps the same bone in its own conjugated frame (the bone along local +Z for OGRE
files), so the two differ by one fixed local rotation K (``rig.bone_axes_quat``):
``blender_rest = core_rest * K``, and a pose bone's ``rotation_quaternion`` is the core's local
rotation relative to rest conjugated by K (``K^-1 q K``), i.e. the rotation relative to rest in
the file's own bone axes.
"""

from __future__ import annotations

import bpy
import numpy as np
from mathutils import Matrix, Quaternion, Vector

from ..io import rig

INDEX_KEY = "scuttle_index"
OGRE_ID_KEY = "ogre_id"
UP_KEY = "scuttle_file_up"
FORWARD_KEY = "scuttle_file_forward"


def bone_axes(armature: bpy.types.Armature) -> np.ndarray:
    """K for this armature: from the axes its rig was imported with (OGRE's by default)."""
    return rig.bone_axes_quat(str(armature.get(UP_KEY, "+Y")), str(armature.get(FORWARD_KEY, "-Z")))


def create_armature(context: bpy.types.Context, name: str, names: list[str], parents: list[int],
                    positions: np.ndarray, rotations: np.ndarray, ids: list[int] | None = None,
                    collection: bpy.types.Collection | None = None, up: str = "+Y",
                    forward: str = "-Z") -> bpy.types.Object:
    """A new armature object whose bones have the given parent-local rest frames (core frame,
    as Skeleton.load returns them for a file with these up/forward axes)."""
    wp, core_wr = rig.world_frames(parents, positions, rotations)
    k = rig.bone_axes_quat(up, forward)
    wr = rig.quat_normalize(rig.quat_mul(core_wr, np.broadcast_to(k, core_wr.shape)))
    lengths = rig.bone_lengths(parents, wp, wr)
    data = bpy.data.armatures.new(name)
    data[UP_KEY] = up
    data[FORWARD_KEY] = forward
    data.display_type = "OCTAHEDRAL"
    obj = bpy.data.objects.new(name, data)
    (collection or context.scene.collection).objects.link(obj)
    obj.show_in_front = True
    previous_active = context.view_layer.objects.active
    previous_mode = previous_active.mode if previous_active is not None else "OBJECT"
    if previous_mode != "OBJECT":
        bpy.ops.object.mode_set(mode="OBJECT")
    context.view_layer.objects.active = obj
    bpy.ops.object.mode_set(mode="EDIT")
    try:
        edit_bones = []
        for i, bone_name in enumerate(names):
            eb = data.edit_bones.new(bone_name)
            eb.head = (0.0, 0.0, 0.0)
            eb.tail = (0.0, float(lengths[i]), 0.0)
            eb.roll = 0.0
            matrix = Quaternion(tuple(wr[i])).to_matrix().to_4x4()
            matrix.translation = Vector(tuple(wp[i]))
            eb.matrix = matrix
            eb.use_connect = False
            eb.use_deform = True
            edit_bones.append(eb)
        for i, parent in enumerate(parents):
            if parent >= 0:
                edit_bones[i].parent = edit_bones[parent]
    finally:
        bpy.ops.object.mode_set(mode="OBJECT")
    for i, bone_name in enumerate(names):
        bone = data.bones[bone_name]
        bone[INDEX_KEY] = i
        if ids is not None:
            bone[OGRE_ID_KEY] = int(ids[i])
        pose_bone = obj.pose.bones[bone_name]
        pose_bone.rotation_mode = "QUATERNION"
    return obj


def bone_order(armature: bpy.types.Armature) -> list[str]:
    """Bone names in skeleton order: by the stored import index, new bones after, by name."""
    bones = list(armature.bones)
    indexed = [b for b in bones if INDEX_KEY in b]
    rest = [b for b in bones if INDEX_KEY not in b]
    indexed.sort(key=lambda b: int(b[INDEX_KEY]))
    order = [b.name for b in indexed] + [b.name for b in rest]
    # parents must be expressible by index; any order works for the core
    return order


def rest_arrays(armature: bpy.types.Armature) -> tuple[list[str], list[int], np.ndarray, np.ndarray, list[int]]:
    """The armature's rest pose as skeleton arrays: names, parents, parent-local positions (n, 3),
    rotations (n, 4) wxyz, and OGRE ids (the stored ones where present)."""
    names = bone_order(armature)
    index = {n: i for i, n in enumerate(names)}
    parents = []
    world_pos = np.zeros((len(names), 3))
    world_rot = np.zeros((len(names), 4))
    ids = []
    used_ids = {int(b[OGRE_ID_KEY]) for b in armature.bones if OGRE_ID_KEY in b}
    next_id = (max(used_ids) + 1) if used_ids else 0
    for i, name in enumerate(names):
        bone = armature.bones[name]
        parents.append(index[bone.parent.name] if bone.parent is not None else -1)
        m = bone.matrix_local
        world_pos[i] = tuple(m.translation)
        rot = m.to_3x3().normalized().to_quaternion()
        world_rot[i] = (rot.w, rot.x, rot.y, rot.z)
    # Blender rest = core rest * K
    world_rot = rig.quat_normalize(rig.quat_mul(world_rot, np.broadcast_to(
        rig.quat_conj(bone_axes(armature)), world_rot.shape)))
    for i, name in enumerate(names):
        bone = armature.bones[name]
        if OGRE_ID_KEY in bone:
            ids.append(int(bone[OGRE_ID_KEY]))
        else:
            ids.append(next_id)
            next_id += 1
    positions, rotations = rig.local_frames(parents, world_pos, world_rot)
    return names, parents, positions, rotations, ids


def skeleton_from_armature(core, armature: bpy.types.Armature):
    """The core's Skeleton built from the armature's rest pose (Skeleton.from_arrays)."""
    names, parents, positions, rotations, _ = rest_arrays(armature)
    if not names:
        raise ValueError(f"armature '{armature.name}' has no bones")
    return core.Skeleton.from_arrays(names, parents, np.ascontiguousarray(positions, np.float64),
                                     np.ascontiguousarray(rotations, np.float64))


def world_rest_arrays(armature: bpy.types.Armature) -> tuple[list[str], list[int], np.ndarray, np.ndarray]:
    """Names, parents, and armature-space rest positions and Blender bone rotations (wxyz, +Y
    along the bone) of every bone."""
    names, parents, positions, rotations, _ = rest_arrays(armature)
    wp, wr = rig.world_frames(parents, positions, rotations)
    k = bone_axes(armature)
    return names, parents, wp, rig.quat_normalize(rig.quat_mul(wr, np.broadcast_to(k, wr.shape)))


def uniform_scale(obj: bpy.types.Object) -> float:
    """The object's world scale, which must be uniform for a creature."""
    scale = obj.matrix_world.to_scale()
    s = max(abs(scale.x), abs(scale.y), abs(scale.z))
    if s <= 0 or min(abs(scale.x), abs(scale.y), abs(scale.z)) < s * 0.999:
        raise ValueError(f"armature '{obj.name}' has a non-uniform scale "
                         f"({scale.x:.4g}, {scale.y:.4g}, {scale.z:.4g}); apply it or make it uniform")
    return s


def matrix_to_numpy(m: Matrix) -> np.ndarray:
    """A mathutils matrix as a float64 numpy array."""
    return np.array([list(row) for row in m], dtype=np.float64)
