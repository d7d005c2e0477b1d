"""Shared steps of the add-on's tests: scenes, rigs, bakes, measurements and file snapshots."""

import bpy
import numpy as np
from mathutils import Vector

from conftest import rig_path


def build_scene(name: str, scale: float = 1.0):
    """Adds a built-in scene's meshes and props (rigid bodies, materials named after their
    physical materials) to a new collection 'Environment', and its route curve if it has one;
    returns (geometry, collection). A scale other than 1 scales the geometry, start, goal and
    route about the origin."""
    from scuttle.blender.scene import build_geometry
    from scuttle.io import scenes

    geometry = scenes.scene(name)
    if scale != 1.0 and geometry.props:
        raise ValueError(f"scene '{name}' has props: build it at scale 1")
    if scale != 1.0:
        for mesh in geometry.meshes:
            mesh.positions = mesh.positions * scale
        geometry.start = tuple(float(v) * scale for v in geometry.start)
        geometry.goal = tuple(float(v) * scale for v in geometry.goal)
        if geometry.route is not None:
            geometry.route = geometry.route * scale
    collection = bpy.data.collections.new("Environment")
    bpy.context.scene.collection.children.link(collection)
    build_geometry(bpy.context, geometry, collection)
    return geometry, collection


def import_rig(name: str, **kwargs):
    """Imports rigs/NAME.skeleton.xml with the operator; returns the new armature object."""
    before = set(bpy.data.objects)
    result = bpy.ops.scuttle.import_skeleton(filepath=rig_path(name), **kwargs)
    assert result == {"FINISHED"}
    new = [o for o in bpy.data.objects if o not in before and o.type == "ARMATURE"]
    assert len(new) == 1
    return new[0]


def add_goal_empty(location, name="Goal"):
    """An empty to walk to."""
    goal = bpy.data.objects.new(name, None)
    goal.location = location
    bpy.context.scene.collection.objects.link(goal)
    return goal


def bake(armature, frames=(1, 600), seed=1, goal=None, fps=60, **settings):
    """Bakes with the operator (the public API): sets the armature's settings, runs
    scuttle.bake and returns the new take's action."""
    s = armature.scuttle
    for key, value in settings.items():
        setattr(s, key, value)
    scene = bpy.context.scene
    scene.render.fps, scene.render.fps_base = fps, 1.0
    for obj in bpy.context.selected_objects:
        obj.select_set(False)
    armature.select_set(True)
    bpy.context.view_layer.objects.active = armature
    kwargs = dict(armature=armature.name, use_frame_range=True, frame_start=frames[0],
                  frame_end=frames[1], seed=seed)
    if goal is not None:
        kwargs["goal"] = goal
    assert bpy.ops.scuttle.bake(**kwargs) == {"FINISHED"}
    return armature.animation_data.action


def leg_chains(armature):
    """Bone names per leg (coxa to end effector) as the core detects them."""
    from scuttle.blender import creature
    from scuttle.io import extension

    c = creature.build(extension.load(), armature)
    return [[c.names[b] for b in bones] for bones in c.leg_bones], c


def measure(armature, frames):
    """Samples the baked take as Blender evaluates it."""
    from scuttle.blender import quality, scene as scene_mod

    chains, c = leg_chains(armature)
    env = scene_mod.read_environment(bpy.context, armature, armature.scuttle.environment)
    surface = quality.Surface(env.meshes)
    return quality.sample_take(bpy.context, armature, chains, c.model.body_frame()["up"],
                               surface, range(frames[0], frames[1] + 1), root_name=c.root_name)


def keyframe_arrays(action) -> dict:
    """Every F-curve's keyframes as an (n, 2) array, keyed by (data_path, index)."""
    out = {}
    for fc in action.fcurves:
        co = np.empty(len(fc.keyframe_points) * 2, dtype=np.float32)
        fc.keyframe_points.foreach_get("co", co)
        out[(fc.data_path, fc.array_index)] = co.reshape(-1, 2)
    return out


def _props(group, depth=0):
    out = {}
    for prop in group.bl_rna.properties:
        key = prop.identifier
        if key in ("rna_type", "name") and depth and key == "rna_type":
            continue
        if key == "rna_type":
            continue
        value = getattr(group, key)
        if prop.type == "COLLECTION":
            out[key] = [_props(item, depth + 1) for item in value]
        elif prop.type == "POINTER":
            out[key] = value.name if value is not None and hasattr(value, "name") else (
                _props(value, depth + 1) if value is not None else None)
        elif hasattr(value, "__len__") and not isinstance(value, str):
            out[key] = tuple(value)
        else:
            out[key] = value
    return out


def snapshot() -> dict:
    """A description of everything a bad bake could have changed in the file."""
    data = {"counts": {k: len(getattr(bpy.data, k)) for k in
                       ("objects", "actions", "armatures", "meshes", "collections", "materials")}}
    objects = {}
    for obj in bpy.data.objects:
        anim = obj.animation_data
        entry = {
            "type": obj.type, "matrix": tuple(tuple(r) for r in obj.matrix_world),
            "parent": obj.parent.name if obj.parent else None,
            "action": anim.action.name if anim and anim.action else None,
            "tracks": [(t.name, t.mute, [s.name for s in t.strips]) for t in anim.nla_tracks]
            if anim else [],
            "props": {k: str(obj[k]) for k in obj.keys() if k != "scuttle"},
        }
        if obj.type == "ARMATURE":
            entry["settings"] = _props(obj.scuttle)
            entry["bones"] = [(b.name, tuple(tuple(r) for r in b.matrix_local),
                               b.parent.name if b.parent else None) for b in obj.data.bones]
            entry["pose"] = [(p.name, p.rotation_mode, tuple(p.rotation_quaternion),
                              tuple(p.location)) for p in obj.pose.bones]
        objects[obj.name] = entry
    data["objects"] = objects
    data["actions"] = {a.name: {k: v.tolist() for k, v in keyframe_arrays(a).items()} | {
        "_props": {k: str(a[k]) for k in a.keys()}, "_fake": a.use_fake_user}
        for a in bpy.data.actions}
    scene = bpy.context.scene
    data["scene"] = (scene.frame_current, scene.frame_start, scene.frame_end, scene.render.fps)
    return data


class SolidSurface:
    """Signed distances to an environment's triangles, for points in the open or inside a solid.

    The sign comes from the faces nearest to the point (all faces at the nearest distance). A
    point is inside when it lies straight behind one of them (coincident faces, such as a box's
    floor on the ground's plane, face opposite ways and one of them has it behind); where the
    nearest point is on an edge or a corner, when it lies behind the mean normal of the faces
    that share it (a point right above a step's edge is in front of the tread, though level with
    the riser's plane)."""

    def __init__(self, meshes):
        from scuttle.blender.quality import bvh_of

        self.tree = bvh_of(meshes)

    def query(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Signed distance (N,) of points (N, 3), negative inside, and the normal (N, 3) of the
        nearest feature (a face's, or the mean of the faces at an edge or a corner)."""
        dist, normals, _ = self.query_faces(points)
        return dist, normals

    def query_faces(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """As query, and also whether each point lies straight in front of or behind a face
        (N,), rather than nearest to an edge or a corner."""
        find, near = self.tree.find_nearest, self.tree.find_nearest_range
        dist = np.empty(len(points))
        normals = np.empty((len(points), 3))
        on_face = np.zeros(len(points), dtype=bool)
        for i, p in enumerate(points.tolist()):
            v = Vector(p)
            loc, n, _, d = find(v)
            if loc is None:
                dist[i], normals[i] = np.inf, (0.0, 0.0, 1.0)
                continue
            total = Vector((0.0, 0.0, 0.0))
            straight = behind = False
            # ties within the single-precision rounding of the tree's coordinates
            tie = 1e-5 * d + 1e-6 * (1.0 + max(abs(p[0]), abs(p[1]), abs(p[2])))
            for co, fn, _, _ in near(v, d + tie):
                along = (v - co).dot(fn)
                if abs(along) >= 0.999 * d:
                    # straight in front of or behind this face
                    if not straight:
                        straight, n = True, fn
                    behind = behind or along < 0.0
                total += fn
            if not straight and total.length > 1e-9:
                n = total.normalized()
                behind = (v - loc).dot(n) < 0.0
            dist[i] = -d if behind else d
            normals[i] = n
            on_face[i] = straight
        return dist, normals, on_face


def pose_matrices(armature, frames) -> np.ndarray:
    """Every pose bone's armature-space matrix at each frame as Blender evaluates the take
    (frame_set, then one foreach_get per frame): (F, B, 4, 4), row-major."""
    scene = bpy.context.scene
    bones = armature.pose.bones
    buf = np.empty(len(bones) * 16, dtype=np.float32)
    out = np.empty((len(frames), len(bones), 4, 4))
    current = scene.frame_current
    try:
        for i, frame in enumerate(frames):
            scene.frame_set(frame)
            bones.foreach_get("matrix", buf)
            # Blender flattens matrices column by column
            out[i] = buf.reshape(-1, 4, 4).transpose(0, 2, 1)
    finally:
        scene.frame_set(current)
    return out


def measure_scenario(armature, frames, points_per_segment: int = 4) -> dict:
    """Samples a baked take for the scenario metrics (io.metrics.scenario_checks): legs, body
    and root against the environment's triangles, and every bone's rotation relative to its
    parent, all from the keyframes as Blender evaluates them."""
    from scuttle.blender import armature as arm, scene as scene_mod

    chains, c = leg_chains(armature)
    env = scene_mod.read_environment(bpy.context, armature, armature.scuttle.environment)
    surface = SolidSurface(env.meshes)
    frames = list(frames)
    names = [b.name for b in armature.pose.bones]
    index = {n: i for i, n in enumerate(names)}
    pose = pose_matrices(armature, frames)
    world = np.array(armature.matrix_world, dtype=np.float64)
    heads = pose[:, :, :3, 3] @ world[:3, :3].T + world[:3, 3]
    lengths_local = np.array([armature.data.bones[n].length for n in names])
    tails_arm = pose[:, :, :3, 3] + pose[:, :, :3, 1] / np.maximum(
        np.linalg.norm(pose[:, :, :3, 1], axis=-1, keepdims=True), 1e-12) * lengths_local[:, None]
    tails = tails_arm @ world[:3, :3].T + world[:3, 3]
    count, legs = len(frames), len(chains)

    # points along every leg: points_per_segment between consecutive joints, then the foot
    leg_idx = [[index[n] for n in chain] for chain in chains]
    segs = max(len(ch) - 1 for ch in leg_idx)
    k = segs * points_per_segment + 1
    leg_points = np.empty((count, legs, k, 3))
    for li, ch in enumerate(leg_idx):
        joints = heads[:, ch]
        col = 0
        for a in range(len(ch) - 1):
            for s in range(points_per_segment):
                t = s / points_per_segment
                leg_points[:, li, col] = joints[:, a] * (1 - t) + joints[:, a + 1] * t
                col += 1
        leg_points[:, li, col:] = joints[:, -1:, :]
    leg_bones = {i for ch in leg_idx for i in ch}
    body_idx = [i for i in range(len(names)) if i not in leg_bones]
    body_points = np.concatenate([heads[:, body_idx], tails[:, body_idx]], axis=1)
    root_i = index[c.root_name]
    root = heads[:, root_i]

    flat = np.concatenate([leg_points.reshape(count, -1, 3), body_points, root[:, None]], axis=1)
    dist, normals, on_face = surface.query_faces(flat.reshape(-1, 3))
    dist = dist.reshape(count, flat.shape[1])
    on_face = on_face.reshape(count, flat.shape[1])
    normals = normals.reshape(count, flat.shape[1], 3)
    nl = legs * k
    leg_dist = dist[:, :nl].reshape(count, legs, k)
    leg_normals = normals[:, :nl].reshape(count, legs, k, 3)

    # the body's up axis: the creature's up in the armature's rest space, carried by the root
    rest_rot = np.array(armature.data.bones[c.root_name].matrix_local.to_3x3().normalized())
    up_bone = rest_rot.T @ np.asarray(c.model.body_frame()["up"], dtype=np.float64)
    rot = pose[:, root_i, :3, :3]
    rot = rot / np.linalg.norm(rot, axis=-2, keepdims=True)
    up = (rot @ up_bone) @ world[:3, :3].T
    up /= np.linalg.norm(up, axis=1, keepdims=True)

    # rotations: every bone relative to its parent, the root relative to the armature
    parents = [names.index(b.parent.name) if b.parent else -1 for b in armature.pose.bones]
    r = pose[:, :, :3, :3]
    r = r / np.maximum(np.linalg.norm(r, axis=-2, keepdims=True), 1e-12)
    rel = r.copy()
    for i, p in enumerate(parents):
        if p >= 0:
            rel[:, i] = np.einsum("fji,fjk->fik", r[:, p], r[:, i])

    scale = arm.uniform_scale(armature)
    lengths = []
    for ch in chains:
        hs = [armature.data.bones[n].head_local for n in ch]
        lengths.append(sum((b - a).length for a, b in zip(hs[:-1], hs[1:])) * scale)
    return {
        "frames": frames, "feet": leg_points[:, :, -1], "foot_heights": leg_dist[:, :, -1],
        "foot_normals": leg_normals[:, :, -1], "leg_depths": np.maximum(-leg_dist, 0.0),
        "body_depths": np.maximum(-dist[:, nl:-1], 0.0), "root": root,
        "root_distance": dist[:, -1], "root_normal": normals[:, -1],
        "root_on_face": on_face[:, -1], "root_up": up,
        "rotations": rel, "bone_names": names, "leg_lengths": np.array(lengths),
    }
