"""Measuring a baked take as Blender evaluates it: bone positions from the evaluated pose at
every frame (``frame_set`` + pose bone matrices), the surface from the environment's triangles
(``mathutils.bvhtree``). Nothing here reads the core's output."""

from __future__ import annotations

from dataclasses import dataclass

import bpy
import numpy as np
from mathutils import Vector
from mathutils.bvhtree import BVHTree

from ..io import metrics
from . import armature as arm


def bvh_of(meshes) -> BVHTree:
    """One BVH over the triangles of all meshes (objects with positions and triangles)."""
    verts, tris, base = [], [], 0
    for mesh in meshes:
        verts.extend(map(tuple, mesh.positions.tolist()))
        tris.extend(tuple(int(i) + base for i in t) for t in mesh.triangles.tolist())
        base += len(mesh.positions)
    return BVHTree.FromPolygons(verts, tris, all_triangles=True)


class Surface:
    """Queries on the environment's triangles: nearest point, height over it, depth under it."""

    def __init__(self, meshes):
        self.tree = bvh_of(meshes)

    def inside(self, p: Vector) -> bool:
        """True when p is under the surface: a ray straight up leaves through a face's front."""
        hit = self.tree.ray_cast(p, Vector((0.0, 0.0, 1.0)))
        return hit[0] is not None and hit[1].z > 0.0

    def signed_distance(self, p: Vector) -> tuple[float, Vector]:
        """Distance to the nearest surface point, negative under the surface; and its normal."""
        loc, normal, _, dist = self.tree.find_nearest(p)
        if loc is None:
            return float("inf"), Vector((0.0, 0.0, 1.0))
        return (-dist if self.inside(p) else dist), normal

    def height_below(self, p: Vector) -> float:
        """Vertical distance down to the first surface under p (inf when there is none)."""
        hit = self.tree.ray_cast(p + Vector((0.0, 0.0, 1e-6)), Vector((0.0, 0.0, -1.0)))
        return float("inf") if hit[0] is None else float(p.z - hit[0].z)


@dataclass
class TakeSamples:
    """Per-frame samples of a take: feet (F, L, 3), their signed heights and surface normals,
    depths of points along every leg (F, L, K), the root's world position (F, 3), its up axis
    (F, 3), its height over the surface below (F,), its signed distance to the nearest surface
    (F,), and the rest leg lengths in world units."""

    frames: list
    feet: np.ndarray
    foot_heights: np.ndarray
    foot_normals: np.ndarray
    leg_depths: np.ndarray
    root: np.ndarray
    root_up: np.ndarray
    root_height: np.ndarray
    root_clearance: np.ndarray
    leg_lengths: np.ndarray

    def quality(self, tolerance_fraction: float = 0.01) -> metrics.WalkQuality:
        """The walk's metrics (io.metrics.walk_quality)."""
        return metrics.walk_quality(self.feet, self.foot_heights, self.foot_normals,
                                    self.leg_depths, self.leg_lengths, tolerance_fraction)


def sample_take(context: bpy.types.Context, armature_object: bpy.types.Object,
                leg_chains: list[list[str]], body_up_local: tuple, surface: Surface,
                frames, points_per_segment: int = 4, root_name: str | None = None) -> TakeSamples:
    """Evaluates the armature at each frame and samples its legs against the surface.

    ``leg_chains`` are bone names from coxa to end effector per leg; the foot is the end
    effector's head; leg points are spread along every segment between consecutive joints.
    ``body_up_local`` is the creature's up in the armature's rest space.
    """
    scene = context.scene
    frames = list(frames)
    legs = len(leg_chains)
    seg_count = max(len(c) - 1 for c in leg_chains)
    k = seg_count * points_per_segment + 1
    feet = np.zeros((len(frames), legs, 3))
    heights = np.zeros((len(frames), legs))
    normals = np.zeros((len(frames), legs, 3))
    depths = np.zeros((len(frames), legs, k))
    root = np.zeros((len(frames), 3))
    root_up = np.zeros((len(frames), 3))
    root_height = np.zeros(len(frames))
    root_clearance = np.zeros(len(frames))
    if root_name is not None:
        root_bone = armature_object.pose.bones[root_name]
    else:
        root_bone = armature_object.pose.bones[0]
        while root_bone.parent is not None:
            root_bone = root_bone.parent
    rest_rot = root_bone.bone.matrix_local.to_3x3().normalized()
    up_in_bone = rest_rot.inverted() @ Vector(body_up_local)
    scale = arm.uniform_scale(armature_object)
    lengths = []
    for chain in leg_chains:
        heads = [armature_object.data.bones[n].head_local for n in chain]
        lengths.append(sum((b - a).length for a, b in zip(heads[:-1], heads[1:])) * scale)
    current = scene.frame_current
    try:
        for fi, frame in enumerate(frames):
            scene.frame_set(frame)
            mw = armature_object.matrix_world
            pose = armature_object.pose.bones
            for li, chain in enumerate(leg_chains):
                joints = [mw @ pose[n].head for n in chain]
                foot = joints[-1]
                feet[fi, li] = tuple(foot)
                d, n = surface.signed_distance(foot)
                heights[fi, li] = d
                normals[fi, li] = tuple(n)
                col = 0
                for a, b in zip(joints[:-1], joints[1:]):
                    for s in range(points_per_segment):
                        p = a.lerp(b, s / points_per_segment)
                        dist, _ = surface.signed_distance(p)
                        depths[fi, li, col] = max(-dist, 0.0)
                        col += 1
                dist, _ = surface.signed_distance(foot)
                depths[fi, li, -1] = max(-dist, 0.0)
            head = mw @ root_bone.head
            root[fi] = tuple(head)
            up = (mw.to_3x3().normalized() @ root_bone.matrix.to_3x3().normalized() @ up_in_bone)
            root_up[fi] = tuple(up.normalized())
            root_height[fi] = surface.height_below(head)
            root_clearance[fi] = surface.signed_distance(head)[0]
    finally:
        scene.frame_set(current)
    return TakeSamples(frames, feet, heights, normals, depths, root, root_up, root_height,
                       root_clearance, np.array(lengths))
