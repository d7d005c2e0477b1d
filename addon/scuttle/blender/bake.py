"""The bake: read the creature and the scene, step the core, write a new take.

Three phases, so that bad input changes nothing: ``prepare`` reads and validates everything and
builds the core's world (Blender untouched), ``simulate`` steps the core into numpy arrays, and
``write_take`` is the only part that modifies the file.
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import dataclass, field
from typing import Any, Callable

import bpy
import numpy as np

from ..io import extension, presets, rig, steering, takes
from ..io import materials as materials_mod
from ..io.report import build_report, write_report
from . import armature as arm
from . import compat, creature as creature_mod, dust as dust_mod, keyframes, props as props_mod
from . import scene as scene_mod
from .properties import attributes_to_settings

ProgressFn = Callable[[int, int], None]


class BakeError(ValueError):
    """Any problem found before or during a bake; the message names what was wrong."""


@dataclass
class BakeOptions:
    """Overrides of the settings stored on the armature (None: use the stored one)."""

    attributes: dict | None = None
    attributes_source: str = "attributes"
    environment: bpy.types.Collection | None = None
    use_environment_setting: bool = True
    steering: str | None = None          # "GOAL", "PATH", "VELOCITY", "IDLE"
    goal_object: bpy.types.Object | None = None
    goal_point: tuple | None = None
    path: bpy.types.Object | None = None
    speed: float | None = None
    arrive_radius: float | None = None
    heading: float | None = None         # degrees
    start: tuple | None = None
    frame_start: int | None = None
    frame_end: int | None = None
    fps: float | None = None
    seed: int | None = None
    substeps: int = 4


@dataclass
class Prepared:
    """Everything a bake needs, validated; the core's world already built."""

    core: Any
    armature: bpy.types.Object
    creature: creature_mod.Creature
    environment: scene_mod.Environment
    world: Any
    creature_id: int
    frame_start: int
    frame_end: int
    fps: float
    seed: int
    scale: float
    start: tuple
    heading: float
    steering: dict
    goals: np.ndarray | None
    follower: steering.PathFollower | None
    meta: dict = field(default_factory=dict)
    props: list = field(default_factory=list)  # props_mod.Prop, in the core's prop order

    @property
    def steps(self) -> int:
        """Number of simulation steps (frames after the first)."""
        return self.frame_end - self.frame_start


@dataclass
class Simulation:
    """Per-frame outputs of a bake, row 0 being the start frame."""

    frames: np.ndarray
    outputs: dict
    seconds: float
    props: dict = field(default_factory=dict)  # "position" (F, P, 3), "rotation" (F, P, 4)
    # dusty foot strikes: rows (row of the frame, creature, leg, x, y, z, speed, amount)
    strikes: np.ndarray = field(default_factory=lambda: np.zeros((0, 8)))


def _is_static(obj: bpy.types.Object) -> bool:
    # an object whose world location cannot change over time: no animation, drivers or
    # constraints on it or on any parent
    while obj is not None:
        anim = obj.animation_data
        if anim is not None and (anim.action is not None or len(anim.drivers)
                                 or len(anim.nla_tracks)):
            return False
        if len(obj.constraints):
            return False
        if obj.parent_type not in ("OBJECT",) and obj.parent is not None:
            return False
        obj = obj.parent
    return True


def sample_world_locations(context: bpy.types.Context, obj: bpy.types.Object,
                           frames: range) -> np.ndarray:
    """World location of obj at each frame; restores the current frame afterwards."""
    if _is_static(obj):
        loc = np.array(obj.matrix_world.translation, dtype=np.float64)
        return np.tile(loc, (len(frames), 1))
    scene = context.scene
    current, subframe = scene.frame_current, scene.frame_subframe
    out = np.empty((len(frames), 3))
    try:
        for i, frame in enumerate(frames):
            scene.frame_set(frame)
            out[i] = tuple(obj.matrix_world.translation)
    finally:
        scene.frame_set(current, subframe=subframe)
    return out


def path_points(context: bpy.types.Context, curve: bpy.types.Object) -> np.ndarray:
    """The curve evaluated as a polyline in world space (its first spline)."""
    depsgraph = context.evaluated_depsgraph_get()
    evaluated = curve.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        count = len(mesh.vertices) if mesh is not None else 0
        if count < 2:
            raise BakeError(f"path '{curve.name}' has fewer than two points")
        co = np.empty(count * 3, dtype=np.float32)
        mesh.vertices.foreach_get("co", co)
        matrix = np.array(evaluated.matrix_world, dtype=np.float64)
        pts = co.reshape(-1, 3).astype(np.float64) @ matrix[:3, :3].T + matrix[:3, 3]
        # keep the first connected run: vertices follow the spline order
        edges = np.empty(len(mesh.edges) * 2, dtype=np.int32)
        mesh.edges.foreach_get("vertices", edges)
        edges = edges.reshape(-1, 2)
        if len(edges):
            run = [int(edges[0, 0])]
            for a, b in edges:
                if a == run[-1]:
                    run.append(int(b))
                elif len(run) > 1:
                    break
            pts = pts[run] if len(run) >= 2 else pts
    finally:
        evaluated.to_mesh_clear()
    return pts


def check_writable_blend(path: str) -> None:
    """BakeError unless a .blend can be written at path (directory exists and is writable, an
    existing file is writable)."""
    import os
    if not path.endswith(".blend"):
        raise BakeError(f"output file {path} must end in .blend")
    directory = os.path.dirname(os.path.abspath(path)) or "."
    if not os.path.isdir(directory):
        raise BakeError(f"cannot write {path}: directory {directory} does not exist")
    if os.path.exists(path):
        if os.path.isdir(path) or not os.access(path, os.W_OK):
            raise BakeError(f"cannot write {path}: the file is not writable")
    elif not os.access(directory, os.W_OK):
        raise BakeError(f"cannot write {path}: directory {directory} is not writable")


def _heading_of(armature: bpy.types.Object, forward_local: tuple, normal: np.ndarray) -> float:
    # the armature's facing as a heading in degrees about the surface normal
    rot = np.array(armature.matrix_world.to_3x3().normalized(), dtype=np.float64)
    forward = rot @ np.asarray(forward_local, dtype=np.float64)
    x0 = steering.heading_direction(normal, 0.0)
    y0 = np.cross(normal / np.linalg.norm(normal), x0)
    return math.degrees(math.atan2(float(forward @ y0), float(forward @ x0)))


def prepare(context: bpy.types.Context, armature: bpy.types.Object,
            options: BakeOptions | None = None) -> Prepared:
    """Reads and validates everything and builds the core's world; changes nothing in Blender."""
    return prepare_group(context, [(armature, options)])[0]


def _read_inputs(context: bpy.types.Context, core, armature: bpy.types.Object,
                 options: BakeOptions) -> dict:
    # one creature's settings, checked: frames, seed, creature, steering inputs
    if armature is None or armature.type != "ARMATURE":
        raise BakeError("select the creature's armature (the active object is "
                        + (f"'{armature.name}', a {armature.type.lower()})" if armature else "none)"))
    if armature.mode == "EDIT":
        raise BakeError(f"armature '{armature.name}' is in edit mode: leave it to bake")
    settings = armature.scuttle
    scene = context.scene

    # frames and time step
    start = options.frame_start if options.frame_start is not None else (
        scene.frame_start if settings.use_scene_range else settings.frame_start)
    end = options.frame_end if options.frame_end is not None else (
        scene.frame_end if settings.use_scene_range else settings.frame_end)
    try:
        steering.check_frame_range(int(start), int(end))
    except ValueError as exc:
        raise BakeError(str(exc)) from None
    fps = options.fps if options.fps is not None else scene.render.fps / scene.render.fps_base
    if not (fps > 0 and math.isfinite(fps)):
        raise BakeError(f"fps must be > 0, got {fps}")
    seed = int(options.seed if options.seed is not None else settings.seed)
    if seed < 0:
        raise BakeError(f"seed must be >= 0, got {seed}")

    # creature
    try:
        scale = arm.uniform_scale(armature)
        creature = creature_mod.build(core, armature, options.attributes, options.attributes_source)
    except (creature_mod.CreatureError, ValueError) as exc:
        raise BakeError(str(exc)) from None

    # steering inputs, checked before the scene is read
    mode = options.steering or settings.steering
    goal_object = options.goal_object
    goal_point = options.goal_point
    if mode == "GOAL" and goal_object is None and goal_point is None:
        goal_object = settings.goal_object
        if goal_object is None:
            goal_point = tuple(settings.goal_point)
    if mode == "GOAL" and goal_object is not None and goal_object == armature:
        raise BakeError(f"goal object '{goal_object.name}' is the creature itself")
    if mode == "GOAL" and goal_point is not None:
        goal_point = tuple(float(v) for v in goal_point)
        if len(goal_point) != 3 or not all(math.isfinite(v) for v in goal_point):
            raise BakeError(f"goal {goal_point} is not a finite X,Y,Z point")
    curve = options.path if options.path is not None else settings.path
    if mode == "PATH" and (curve is None or curve.type != "CURVE"):
        raise BakeError("path steering needs a curve object" +
                        (f" ('{curve.name}' is a {curve.type.lower()})" if curve is not None else ""))
    speed = float(options.speed if options.speed is not None else settings.speed)
    if speed < 0 or not math.isfinite(speed):
        raise BakeError(f"speed must be >= 0, got {speed}")
    mean_leg = float(np.mean(creature.leg_lengths)) * scale
    arrive = float(options.arrive_radius if options.arrive_radius is not None
                   else settings.arrive_radius)
    if arrive <= 0:
        arrive = mean_leg / 3.0

    return dict(start=start, end=end, fps=fps, seed=seed, scale=scale, creature=creature,
                mode=mode, goal_object=goal_object, goal_point=goal_point, curve=curve,
                speed=speed, mean_leg=mean_leg, arrive=arrive, settings=settings)


def prepare_group(context: bpy.types.Context, group: list) -> list[Prepared]:
    """Prepares several creatures, [(armature, options or None), ...], in one core world (they
    meet each other and the props); they must share the frame range, fps, substeps and
    environment. Changes nothing in Blender."""
    try:
        core = extension.load()
    except extension.ExtensionMissing as exc:
        raise BakeError(str(exc)) from None
    if not group:
        raise BakeError("no creature to bake: select armatures with Scuttle settings")
    group = [(a, o or BakeOptions()) for a, o in group]
    names = [a.name if a is not None else None for a, _ in group]
    if len(set(names)) != len(names):
        raise BakeError(f"armature '{names[0]}' is given twice")
    inputs = [_read_inputs(context, core, a, o) for a, o in group]
    first = inputs[0]
    for (armature, options), i in zip(group[1:], inputs[1:]):
        for key, what in (("start", "first frame"), ("end", "last frame"), ("fps", "fps")):
            if i[key] != first[key]:
                raise BakeError(f"armature '{armature.name}': its {what} {i[key]} differs from "
                                f"'{group[0][0].name}''s {first[key]}: creatures baked together "
                                "share the frame range and fps")
        if options.substeps != group[0][1].substeps:
            raise BakeError(f"armature '{armature.name}': substeps differ within the group")
        collection = options.environment if not options.use_environment_setting else (
            options.environment or armature.scuttle.environment)
        first_options = group[0][1]
        first_collection = first_options.environment if not first_options.use_environment_setting \
            else (first_options.environment or group[0][0].scuttle.environment)
        if collection != first_collection:
            raise BakeError(f"armature '{armature.name}': its environment differs from "
                            f"'{group[0][0].name}''s: creatures baked together share one")
    # environment: shared; no creature's objects, goals or paths are part of it
    armature, options = group[0]
    settings = armature.scuttle
    collection = options.environment if not options.use_environment_setting else (
        options.environment or settings.environment)
    exclude = {o for i in inputs for o in (i["goal_object"], i["curve"]) if o is not None}
    for other, _ in group[1:]:
        exclude |= scene_mod.creature_objects(other)
    candidates, _ = scene_mod.environment_objects(context, armature, collection, exclude)
    prop_objects = [o for o in candidates if props_mod.is_prop(o)]
    try:
        env = scene_mod.read_environment(context, armature, collection,
                                         exclude | set(prop_objects))
    except scene_mod.EnvironmentError_ as exc:
        raise BakeError(str(exc)) from None
    try:
        table = materials_mod.table()
    except materials_mod.MaterialError as exc:
        raise BakeError(str(exc)) from None
    depsgraph = context.evaluated_depsgraph_get()
    try:
        props = [props_mod.read_prop(o, depsgraph) for o in prop_objects]
    except props_mod.PropError as exc:
        raise BakeError(str(exc)) from None

    # the core's world: meshes and props with their materials (from the material table)
    world = core.World(substeps=int(options.substeps), max_creatures=max(4, len(group)),
                       max_props=max(1, len(props)))
    material_ids: dict[str, int] = {}

    def material_id(obj: bpy.types.Object) -> int:
        found = props_mod.resolve_material(obj, table)
        if found is None or found.name == "default":
            return 0
        if found.name not in material_ids:
            material_ids[found.name] = world.add_material(found.name, **found.kwargs())
        return material_ids[found.name]

    try:
        for index, mesh in enumerate(env.meshes):
            world.add_mesh(np.ascontiguousarray(mesh.positions, np.float64),
                           np.ascontiguousarray(mesh.triangles, np.int32))
            obj = bpy.data.objects.get(mesh.name)
            if obj is not None:
                mid = material_id(obj)
                if mid:
                    world.set_mesh_material(index, mid)
        props_mod.add_to_world(world, props, material_id)
        world.commit()
    except props_mod.PropError as exc:
        raise BakeError(str(exc)) from None
    except core.ScuttleError as exc:
        raise BakeError(f"environment ({env.label}): {exc}") from None

    prepared = []
    for (armature, options), i in zip(group, inputs):
        settings, creature, scale, seed = i["settings"], i["creature"], i["scale"], i["seed"]
        start, end, fps, mode = i["start"], i["end"], i["fps"], i["mode"]
        goal_object, goal_point, curve = i["goal_object"], i["goal_point"], i["curve"]
        speed, mean_leg, arrive = i["speed"], i["mean_leg"], i["arrive"]
        start_point = options.start if options.start is not None else tuple(
            armature.matrix_world.translation)
        near = world.nearest_surface(tuple(float(v) for v in start_point), 1.0e6)
        if near is None:
            raise BakeError(f"no surface near the start point {tuple(round(v, 4) for v in start_point)}")
        normal = np.asarray(near[1], dtype=np.float64)
        if options.heading is not None:
            heading = float(options.heading)
        elif settings.use_heading:
            heading = math.degrees(settings.heading)
        else:
            heading = _heading_of(armature, creature.model.body_frame()["forward"], normal)
        try:
            cid = world.add_creature(creature.model, position=tuple(float(v) for v in start_point),
                                     heading=heading, scale=scale, seed=seed)
        except core.ScuttleError as exc:
            raise BakeError(f"placing '{armature.name}': {exc}") from None

        frames = range(int(start) + 1, int(end) + 1)
        goals = None
        follower = None
        steer: dict[str, Any] = {"mode": mode}
        try:
            if mode == "GOAL":
                if goal_object is not None:
                    samples = sample_world_locations(context, goal_object, frames)
                    steer.update(goal_object=goal_object.name, speed=speed, arrive_radius=arrive)
                    if np.all(samples == samples[:1]):
                        steer["goal"] = [float(v) for v in samples[0]]
                    else:
                        goals = np.ascontiguousarray(samples, np.float64)
                    world.set_steering(cid, mode="goal", goal=tuple(samples[0]), speed=speed,
                                       arrive_radius=arrive)
                else:
                    steer.update(goal=list(goal_point), speed=speed, arrive_radius=arrive)
                    world.set_steering(cid, mode="goal", goal=goal_point, speed=speed,
                                       arrive_radius=arrive)
            elif mode == "PATH":
                pts = path_points(context, curve)
                try:
                    follower = steering.PathFollower(pts, lookahead=max(2.0 * mean_leg, 4.0 * arrive))
                except ValueError as exc:
                    raise BakeError(f"path '{curve.name}': {exc}") from None
                steer.update(path=curve.name, speed=speed, arrive_radius=arrive)
                first = follower.goal(np.asarray(start_point, dtype=np.float64))
                world.set_steering(cid, mode="goal", goal=tuple(first), speed=speed,
                                   arrive_radius=arrive if follower.at_end() else 0.0)
            elif mode == "VELOCITY":
                cruise = speed if speed > 0 else float(creature.data.get("MaxSpeed", 0.0))
                direction = steering.heading_direction(tuple(normal), heading)
                velocity = tuple(float(v) for v in direction * cruise)
                steer.update(velocity=list(velocity), heading=heading, speed=cruise)
                world.set_steering(cid, mode="velocity", velocity=velocity)
            elif mode == "IDLE":
                world.set_steering(cid, mode="idle")
            else:
                raise BakeError(f"unknown steering mode '{mode}'")
        except core.ScuttleError as exc:
            raise BakeError(f"steering of '{armature.name}': {exc}") from None

        meta = {
            "armature": armature.name, "species": creature.data.get("species", "creature"),
            "seed": seed, "fps": fps, "frame_start": int(start), "frame_end": int(end),
            "scale": scale, "start": [float(v) for v in start_point], "heading": heading,
            "environment": env.label, "triangles": env.triangle_count, "steering": steer,
            "environment_collection": collection.name if collection is not None else None,
            "leg_detection": creature.model.leg_detection, "substeps": int(options.substeps),
            "scuttle_version": core.__version__,
        }
        meta["props"] = [p.obj.name for p in props]
        meta["creatures"] = names
        prepared.append(Prepared(core, armature, creature, env, world, cid, int(start), int(end),
                                 fps, seed, scale, tuple(float(v) for v in start_point), heading,
                                 steer, goals, follower, meta, props))
    return prepared


def options_from_take(action: bpy.types.Action) -> BakeOptions:
    """The options that regenerate a take exactly: its attributes, seed, steering, frame range,
    fps, start, heading, environment and substeps, as stored on its action by write_take."""
    if "scuttle_attributes" not in action or "scuttle_settings" not in action:
        raise BakeError(f"action '{action.name}' is not a Scuttle take")
    try:
        data = json.loads(action["scuttle_attributes"])
        steer = json.loads(action["scuttle_steering"])
        settings = json.loads(action["scuttle_settings"])
    except (KeyError, ValueError) as exc:
        raise BakeError(f"take '{action.name}': stored settings are unreadable ({exc})") from None
    options = BakeOptions(attributes=data, attributes_source=f"take '{action.name}'",
                          seed=int(action["scuttle_seed"]), fps=float(settings["fps"]),
                          frame_start=int(settings["frame_start"]),
                          frame_end=int(settings["frame_end"]),
                          start=tuple(settings["start"]), heading=float(settings["heading"]),
                          substeps=int(settings.get("substeps", 4)),
                          use_environment_setting=False)
    name = settings.get("environment_collection")
    if name:
        options.environment = bpy.data.collections.get(name)
        if options.environment is None:
            raise BakeError(f"take '{action.name}': environment collection '{name}' is gone")
    mode = steer.get("mode", "IDLE")
    options.steering = mode
    options.speed = float(steer.get("speed", 0.0))
    if "arrive_radius" in steer:
        options.arrive_radius = float(steer["arrive_radius"])
    if mode == "GOAL":
        if "goal_object" in steer:
            options.goal_object = bpy.data.objects.get(steer["goal_object"])
            if options.goal_object is None:
                raise BakeError(f"take '{action.name}': goal object '{steer['goal_object']}' "
                                "is gone")
        else:
            options.goal_point = tuple(steer["goal"])
    elif mode == "PATH":
        options.path = bpy.data.objects.get(steer["path"])
        if options.path is None:
            raise BakeError(f"take '{action.name}': path '{steer['path']}' is gone")
    elif mode == "VELOCITY":
        options.speed = float(steer.get("speed", 0.0))
    return options


def _read_row(world, cid: int, outputs: dict, row: int) -> None:
    state = world.read(cid)
    for key, array in outputs.items():
        array[row] = np.asarray(state[key], dtype=array.dtype).reshape(array.shape[1:])


def _steer_along_path(prepared: Prepared) -> None:
    # carrot ahead on the path; only the path's end is arrived at (slowing down, stopping)
    position = np.asarray(prepared.world.body_state(prepared.creature_id)["position"])
    goal = prepared.follower.goal(position)
    arrive = prepared.steering["arrive_radius"] if prepared.follower.at_end() else 0.0
    prepared.world.set_steering(prepared.creature_id, mode="goal", goal=tuple(goal),
                                speed=prepared.steering["speed"], arrive_radius=arrive)


def simulate(prepared: Prepared, progress: ProgressFn | None = None, chunk: int = 24) -> Simulation:
    """Steps the core over the frame range in chunks, filling per-frame arrays."""
    return simulate_group([prepared], progress, chunk)[0]


def simulate_group(group: list[Prepared], progress: ProgressFn | None = None,
                   chunk: int = 24) -> list[Simulation]:
    """Steps the shared world of prepare_group once for all its creatures; one Simulation per
    creature (the props' motion is in every one)."""
    first = group[0]
    core, world = first.core, first.world
    count = first.steps + 1
    outputs = []
    for prepared in group:
        model = prepared.creature.model
        bones, legs = model.bone_count, model.leg_count
        outputs.append({
            "root_position": np.zeros((count, 3)), "root_rotation": np.zeros((count, 4)),
            "bone_rotations": np.zeros((count, bones, 4)),
            "leg_states": np.zeros((count, legs), dtype=np.int32),
            "leg_flags": np.zeros((count, legs), dtype=np.int32),
            "targets": np.zeros((count, legs, 3)), "contacts": np.zeros((count, legs, 3)),
        })
    prop_count = len(first.props)
    props = {"position": np.zeros((count, prop_count, 3)),
             "rotation": np.zeros((count, prop_count, 4))} if prop_count else {}
    for i in range(prop_count):
        props["position"][0, i], props["rotation"][0, i] = world.read_prop(i)
    began = time.perf_counter()
    for prepared, out in zip(group, outputs):
        _read_row(world, prepared.creature_id, out, 0)
    dt = 1.0 / first.fps
    if any(p.follower is not None for p in group):
        chunk = min(chunk, 6)
    # a foot strikes at most once a frame; twice that is room to spare
    legs_total = sum(p.creature.model.leg_count for p in group)
    strike_rows = []
    done = 0
    while done < first.steps:
        n = min(chunk, first.steps - done)
        goals = None
        views = [None] * world.creature_count
        for prepared, out in zip(group, outputs):
            views[prepared.creature_id] = {k: v[1 + done:1 + done + n] for k, v in out.items()}
            if prepared.goals is not None:
                goals = goals or [None] * world.creature_count
                goals[prepared.creature_id] = np.ascontiguousarray(
                    prepared.goals[done:done + n])
            if prepared.follower is not None:
                _steer_along_path(prepared)
        try:
            prop_views = ({k: v[1 + done:1 + done + n] for k, v in props.items()}
                          if prop_count else None)
            strikes = np.zeros((2 * n * legs_total + 16, 8))
            rows = world.run(n, dt, views, goals, props=prop_views, strikes=strikes)
            strikes = strikes[:rows].copy()
            strikes[:, 0] += 1 + done  # the chunk's frame -> the row of the whole take
            strike_rows.append(strikes)
        except core.ScuttleError as exc:
            raise BakeError(f"simulation failed at frame {first.frame_start + done + 1}: "
                            f"{exc}") from None
        done += n
        if progress is not None:
            progress(done, first.steps)
    seconds = time.perf_counter() - began
    frames = np.arange(first.frame_start, first.frame_end + 1, dtype=np.float64)
    sims = []
    for prepared, out in zip(group, outputs):
        for key in ("root_position", "root_rotation", "bone_rotations"):
            if not np.all(np.isfinite(out[key])):
                bad = int(np.argmax(~np.isfinite(out[key]).reshape(count, -1).all(axis=1)))
                raise BakeError(f"simulation of '{prepared.armature.name}' produced a non-finite "
                                f"{key} at frame {first.frame_start + bad}")
        sims.append(Simulation(frames, out, seconds, props,
                               np.concatenate(strike_rows) if strike_rows else np.zeros((0, 8))))
    return sims


def take_actions(armature: bpy.types.Object) -> list[bpy.types.Action]:
    """The takes baked for this armature, oldest first."""
    found = [a for a in bpy.data.actions if a.get("scuttle_armature") == armature.name]
    found.sort(key=lambda a: int(a.get("scuttle_take", 0)))
    return found


def next_take_number(armature: bpy.types.Object) -> int:
    """One more than the highest take number baked for this armature (1 for the first)."""
    numbers = [int(a.get("scuttle_take", 0)) for a in take_actions(armature)]
    names = [a.name for a in bpy.data.actions if a.get("scuttle_armature") == armature.name]
    return max([takes.next_take_number(names)] + [n + 1 for n in numbers])


def write_take(context: bpy.types.Context, prepared: Prepared, sim: Simulation,
               write_props: bool = True) -> bpy.types.Action:
    """Writes a new action ``Take N · species · seed S`` and makes it the armature's active one.

    An action the armature already had (a take or the animator's own) is kept: it gets a fake
    user and a muted NLA track of its own, so nothing is lost.
    """
    armature = prepared.armature
    creature = prepared.creature
    species = str(creature.data.get("species") or "creature")
    number = next_take_number(armature)
    number, name = takes.unique_take_name(number, species, prepared.seed,
                                          [a.name for a in bpy.data.actions])

    # core frames -> Blender bone frames (rest * K), then the root's world transform -> its
    # pose-bone basis in armature space
    k = arm.bone_axes(armature.data)
    k_inv = rig.quat_conj(k)
    root_world = rig.quat_mul(sim.outputs["root_rotation"], np.broadcast_to(k, (len(sim.frames), 4)))
    rest = armature.data.bones[creature.root_name].matrix_local
    obj_matrix = np.array(armature.matrix_world, dtype=np.float64)
    root_loc, root_rot = keyframes.root_basis(obj_matrix, np.array(rest, dtype=np.float64),
                                              sim.outputs["root_position"], root_world)
    rotations = {}
    for index, bone_name in enumerate(creature.names):
        if bone_name == creature.root_name:
            rotations[bone_name] = root_rot
        else:
            q = sim.outputs["bone_rotations"][:, index]
            q = rig.quat_mul(rig.quat_mul(np.broadcast_to(k_inv, q.shape), q),
                             np.broadcast_to(k, q.shape))
            rotations[bone_name] = rig.quat_normalize(q)

    anim = armature.animation_data or armature.animation_data_create()
    previous = anim.action
    action = bpy.data.actions.new(name)
    action.id_root = "OBJECT"
    keyframes.write_pose_channels(action, armature, sim.frames, creature.root_name, root_loc,
                                  rotations)
    action.use_fake_user = True
    action["scuttle_take"] = number
    action["scuttle_armature"] = armature.name
    action["scuttle_species"] = species
    action["scuttle_seed"] = prepared.seed
    action["scuttle_attributes"] = presets.dumps(creature.data)
    action["scuttle_steering"] = json.dumps(prepared.steering, sort_keys=True)
    action["scuttle_settings"] = json.dumps(
        {k: prepared.meta[k] for k in ("fps", "frame_start", "frame_end", "scale", "start",
                                       "heading", "environment", "environment_collection",
                                       "substeps", "leg_detection", "scuttle_version")},
        sort_keys=True)
    action["scuttle_leg_mapping"] = json.dumps(
        {n: creature.names[b[0]] for n, b in zip(creature.leg_names, creature.leg_bones)},
        sort_keys=True)

    kept = {s.action for t in anim.nla_tracks for s in t.strips}
    if previous is not None and previous not in kept:
        compat.push_to_nla(armature, previous, previous.name, previous.frame_range[0])
    for pose_bone in armature.pose.bones:
        if pose_bone.name in rotations:
            pose_bone.rotation_mode = "QUATERNION"
    compat.assign_action(armature, action)
    # the props' motion: one action per moved prop, named after the take
    if write_props and prepared.props and sim.props:
        props_mod.write_takes(prepared.props, name, number, armature.name, sim.frames,
                              sim.props["position"], sim.props["rotation"])
    # the dust kicked up on dusty materials: one animated point cloud per bake
    if write_props and len(sim.strikes):
        dust_mod.write_dust(context, name, number, armature.name, prepared.frame_start,
                            sim.strikes)
    # keep the settings in step with what was baked
    attributes_to_settings(creature.data, armature.scuttle)
    creature_mod.store_mapping(armature, creature)
    return action


def write_takes(context: bpy.types.Context, group: list[Prepared],
                sims: list[Simulation]) -> list[bpy.types.Action]:
    """Writes one take per creature of a group bake (each named after its own species and seed);
    the props' motion is keyed once, named after the first creature's take."""
    return [write_take(context, prepared, sim, write_props=index == 0)
            for index, (prepared, sim) in enumerate(zip(group, sims))]


def report_dict(prepared: Prepared, sim: Simulation, action_name: str | None) -> dict:
    """The bake report (per frame and leg: state, target node, contact point)."""
    meta = dict(prepared.meta)
    meta["take"] = action_name
    meta["simulation_seconds"] = round(sim.seconds, 4)
    meta["leg_lengths"] = [round(v * prepared.scale, 6) for v in prepared.creature.leg_lengths]
    return build_report(meta, [int(f) for f in sim.frames], prepared.creature.leg_names,
                        sim.outputs)


def write_report_file(path: str, prepared: Prepared, sim: Simulation, action_name: str | None) -> None:
    """Writes the report JSON; BakeError when the path is not writable."""
    try:
        write_report(path, report_dict(prepared, sim, action_name))
    except OSError as exc:
        raise BakeError(f"cannot write report {path}: {exc.strerror}") from None


def console_progress(label: str) -> ProgressFn:
    """A progress line for background mode (one line, rewritten in place on a terminal)."""
    tty = sys.stdout.isatty()
    last = [-1]

    def show(done: int, total: int) -> None:
        percent = int(100 * done / max(total, 1))
        if tty:
            sys.stdout.write(f"\r{label}: frame {done}/{total} ({percent}%)")
            if done >= total:
                sys.stdout.write("\n")
            sys.stdout.flush()
        elif percent // 10 != last[0] // 10 or done >= total:
            print(f"{label}: frame {done}/{total} ({percent}%)", flush=True)
        last[0] = percent

    return show


def window_progress(context: bpy.types.Context) -> tuple[ProgressFn, Callable[[], None]]:
    """A progress callback driving the window manager's progress cursor, and its end function."""
    wm = context.window_manager
    wm.progress_begin(0, 100)

    def show(done: int, total: int) -> None:
        wm.progress_update(int(100 * done / max(total, 1)))

    return show, wm.progress_end
