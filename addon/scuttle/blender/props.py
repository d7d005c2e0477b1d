"""Props: Blender objects with rigid-body settings (or in a collection named ``Props``) become the
core's rigid bodies; their baked motion is written as keyframes next to the creature's take."""

from __future__ import annotations

from dataclasses import dataclass

import bpy
import bmesh
import mathutils
import numpy as np

from ..io import materials as materials_mod
from . import compat, keyframes

PROPS_COLLECTION = "Props"
# Blender's rigid-body collision shapes -> the core's prop shapes
SHAPES = {"BOX": "box", "SPHERE": "sphere", "CAPSULE": "capsule", "CYLINDER": "cylinder",
          "CONE": "convex", "CONVEX_HULL": "convex", "MESH": "mesh", "COMPOUND": "convex"}


class PropError(ValueError):
    """A prop that cannot be read; the message names the object."""


@dataclass
class Prop:
    """One prop as the core takes it, and the object it came from."""

    obj: bpy.types.Object
    shape: str
    size: tuple
    positions: np.ndarray | None
    triangles: np.ndarray | None
    dynamic: bool
    mass: float
    position: tuple
    rotation: tuple
    material: str | None


def is_prop(obj: bpy.types.Object) -> bool:
    """Whether obj is a prop: it has rigid-body settings or lies in a collection named Props."""
    if obj.type != "MESH":
        return False
    return obj.rigid_body is not None or any(c.name == PROPS_COLLECTION
                                             for c in obj.users_collection)


def material_name(obj: bpy.types.Object) -> str | None:
    """The object's material: its ``scuttle_material`` property, else its first material's name."""
    custom = obj.get("scuttle_material")
    if custom is not None:
        return str(custom)
    for slot in obj.material_slots:
        if slot.material is not None:
            return slot.material.name
    return None


def resolve_material(obj: bpy.types.Object, table: dict) -> materials_mod.Material | None:
    """The table entry of obj's material; an unknown ``scuttle_material`` is an error (a Blender
    material name that is not in the table means the default material)."""
    name = material_name(obj)
    found = materials_mod.lookup(table, name)
    if found is None and obj.get("scuttle_material") is not None:
        raise PropError(f"object '{obj.name}': scuttle_material '{name}' is not in the material "
                        f"table (known: {', '.join(sorted(table))})")
    return found


def _local_mesh(obj: bpy.types.Object, depsgraph, hull: bool) -> tuple[np.ndarray, np.ndarray]:
    """The evaluated mesh in the object's frame with its scale applied, or its convex hull."""
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        bm = bmesh.new()
        bm.from_mesh(mesh)
        if hull:
            result = bmesh.ops.convex_hull(bm, input=bm.verts)
            for geom in result.get("geom_interior", []) + result.get("geom_unused", []):
                if isinstance(geom, bmesh.types.BMVert) and geom.is_valid:
                    bm.verts.remove(geom)
        bmesh.ops.triangulate(bm, faces=bm.faces)
        bm.verts.index_update()
        scale = np.array(obj.matrix_world.to_scale(), dtype=np.float64)
        positions = np.array([v.co[:] for v in bm.verts], dtype=np.float64) * scale
        triangles = np.array([[v.index for v in f.verts] for f in bm.faces], dtype=np.int32)
        bm.free()
    finally:
        evaluated.to_mesh_clear()
    return np.ascontiguousarray(positions), np.ascontiguousarray(triangles.reshape(-1, 3))


def read_prop(obj: bpy.types.Object, depsgraph) -> Prop:
    """Reads one prop object; PropError naming it when it cannot be a prop."""
    if obj.parent is not None:
        raise PropError(f"prop '{obj.name}' has a parent: props must be unparented")
    rb = obj.rigid_body
    kind = rb.collision_shape if rb is not None else "CONVEX_HULL"
    shape = SHAPES.get(kind)
    if shape is None:
        raise PropError(f"prop '{obj.name}': unsupported collision shape {kind}")
    dynamic = rb.type == "ACTIVE" if rb is not None else bool(obj.get("scuttle_dynamic", True))
    mass = float(rb.mass) if rb is not None else float(obj.get("scuttle_mass", 0.1))
    if shape == "mesh" and dynamic:
        shape = "convex"  # a moving body needs a hull; a mesh stays for passive props
    scale = np.array(obj.matrix_world.to_scale(), dtype=np.float64)
    if np.any(scale <= 0):
        raise PropError(f"prop '{obj.name}': scale must be positive")
    corners = np.array([c[:] for c in obj.bound_box], dtype=np.float64) * scale
    extents = corners.max(axis=0) - corners.min(axis=0)
    size = (0.1, 0.1, 0.1)
    positions = triangles = None
    if shape == "box":
        size = tuple(float(v) for v in extents)
    elif shape == "sphere":
        size = (float(extents.max()) / 2, 0.0, 0.0)
    elif shape in ("capsule", "cylinder"):
        radius = float(max(extents[0], extents[1])) / 2
        length = float(extents[2]) - (2 * radius if shape == "capsule" else 0.0)
        size = (radius, 0.0, max(length, 0.0))
    else:
        positions, triangles = _local_mesh(obj, depsgraph, hull=shape == "convex")
        if len(triangles) < (4 if shape == "convex" else 1):
            raise PropError(f"prop '{obj.name}': its mesh has too few faces for a {shape}")
    loc, rot = _start_transform(obj)
    return Prop(obj, shape, size, positions, triangles, dynamic, mass, loc, rot,
                material_name(obj))


def _start_transform(obj: bpy.types.Object) -> tuple[tuple, tuple]:
    """World location and rotation (w, x, y, z) of an unparented prop as its own transform fields
    hold them, so that a take's first keys, written from these, read back bit for bit and a take
    baked again over an earlier one starts where it did; from its world matrix where constraints
    or delta transforms also move it."""
    plain = (not len(obj.constraints) and tuple(obj.delta_location) == (0.0, 0.0, 0.0)
             and tuple(obj.delta_rotation_euler) == (0.0, 0.0, 0.0)
             and tuple(obj.delta_rotation_quaternion) == (1.0, 0.0, 0.0, 0.0))
    if not plain:
        loc, rot, _ = obj.matrix_world.decompose()
        return tuple(loc), tuple(rot)
    if obj.rotation_mode == "QUATERNION":
        rot = tuple(obj.rotation_quaternion)
    elif obj.rotation_mode == "AXIS_ANGLE":
        angle, *axis = obj.rotation_axis_angle
        rot = tuple(mathutils.Quaternion(axis, angle))
    else:
        rot = tuple(obj.rotation_euler.to_quaternion())
    return tuple(obj.location), rot


def add_to_world(world, props: list[Prop], material_id) -> None:
    """Adds the props to the core's world (before commit); material_id maps an object to an id."""
    for prop in props:
        kwargs = dict(shape=prop.shape, size=prop.size, dynamic=prop.dynamic, mass=prop.mass,
                      position=prop.position, rotation=prop.rotation,
                      material=material_id(prop.obj))
        if prop.positions is not None:
            kwargs.update(positions=prop.positions, triangles=prop.triangles)
        try:
            world.add_prop(**kwargs)
        except Exception as exc:  # the core's message names the problem; add the object
            raise PropError(f"prop '{prop.obj.name}': {exc}") from None


def write_takes(props: list[Prop], take_name: str, number: int, armature_name: str,
                frames: np.ndarray, positions: np.ndarray, rotations: np.ndarray) -> list:
    """Keys every dynamic prop's location and rotation in an action named after the take; an
    action the prop already had is kept on a muted NLA track. Returns the new actions."""
    written = []
    for index, prop in enumerate(props):
        if not prop.dynamic:
            continue
        obj = prop.obj
        anim = obj.animation_data or obj.animation_data_create()
        previous = anim.action
        action = bpy.data.actions.new(f"{take_name} · {obj.name}")
        action.id_root = "OBJECT"
        fcurves = compat.action_fcurves(action, obj)
        # the first frame is the prop's start exactly as it was read, not the core's copy of it
        location = np.array(positions[:, index], dtype=np.float64)
        rotation = np.array(rotations[:, index], dtype=np.float64)
        location[0], rotation[0] = prop.position, prop.rotation
        for axis in range(3):
            keyframes.write_fcurve(fcurves, "location", axis, "Object Transforms", frames,
                                   location[:, axis])
        from ..io import rig
        quats = rig.make_hemisphere_continuous(rotation, axis=0)
        for c in range(4):
            keyframes.write_fcurve(fcurves, "rotation_quaternion", c, "Object Transforms",
                                   frames, quats[:, c])
        action.use_fake_user = True
        action["scuttle_take"] = number
        action["scuttle_prop_of"] = armature_name
        kept = {s.action for t in anim.nla_tracks for s in t.strips}
        if previous is not None and previous not in kept:
            compat.push_to_nla(obj, previous, previous.name, previous.frame_range[0])
        obj.rotation_mode = "QUATERNION"
        # Blender's own rigid-body solver would override the keys: the baked motion drives it
        if obj.rigid_body is not None:
            obj.rigid_body.kinematic = True
        compat.assign_action(obj, action)
        written.append(action)
    return written
