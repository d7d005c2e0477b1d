"""Shared steps of the add-on's tests: scenes, rigs, bakes, measurements and file snapshots."""

import bpy
import numpy as np

from conftest import rig_path


def build_scene(name: str):
    """Adds a built-in scene's meshes to a new collection 'Environment'; returns (geometry,
    collection)."""
    from scuttle.blender.scene import add_mesh_object
    from scuttle.io import scenes

    geometry = scenes.scene(name)
    collection = bpy.data.collections.new("Environment")
    bpy.context.scene.collection.children.link(collection)
    for mesh in geometry.meshes:
        add_mesh_object(bpy.context, mesh, collection)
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
