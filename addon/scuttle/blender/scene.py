"""Reading the environment: meshes evaluated with their modifiers, in world space, triangulated."""

from __future__ import annotations

from dataclasses import dataclass

import bpy
import numpy as np

from ..io.scenes import MeshData

MESHLIKE = {"MESH", "CURVE", "SURFACE", "FONT", "META"}


class EnvironmentError_(ValueError):
    """The environment is empty or cannot be read."""


@dataclass
class Environment:
    """The meshes a creature walks on, and a label saying where they came from."""

    meshes: list[MeshData]
    label: str

    @property
    def triangle_count(self) -> int:
        """Total number of triangles."""
        return int(sum(len(m.triangles) for m in self.meshes))


def creature_objects(armature: bpy.types.Object) -> set:
    """The armature and every object that belongs to the creature: its children (recursively) and
    meshes deformed by it through an Armature modifier."""
    found = {armature}
    stack = [armature]
    while stack:
        obj = stack.pop()
        for child in obj.children:
            if child not in found:
                found.add(child)
                stack.append(child)
    for obj in bpy.data.objects:
        if obj.type == "MESH":
            for mod in obj.modifiers:
                if mod.type == "ARMATURE" and mod.object == armature:
                    found.add(obj)
    return found


def environment_objects(context: bpy.types.Context, armature: bpy.types.Object,
                        collection: bpy.types.Collection | None,
                        exclude: set | None = None) -> tuple[list[bpy.types.Object], str]:
    """The objects to read: a collection's (recursively) mesh-like objects, or every visible mesh
    of the view layer; never the creature's own objects nor ``exclude`` (goal markers)."""
    skip = creature_objects(armature) | (exclude or set())
    if collection is not None:
        objs = [o for o in collection.all_objects if o.type in MESHLIKE and o not in skip]
        return objs, f"collection '{collection.name}'"
    view_layer = context.view_layer
    objs = [o for o in view_layer.objects if o.type == "MESH" and o not in skip
            and o.visible_get(view_layer=view_layer)]
    return objs, "visible meshes"


def read_mesh(obj: bpy.types.Object, depsgraph: bpy.types.Depsgraph) -> MeshData | None:
    """One object's evaluated mesh, triangulated, in world space; None when it has no faces."""
    evaluated = obj.evaluated_get(depsgraph)
    try:
        mesh = evaluated.to_mesh()
    except RuntimeError:
        return None
    if mesh is None:
        return None
    try:
        mesh.calc_loop_triangles()
        vertex_count = len(mesh.vertices)
        triangle_count = len(mesh.loop_triangles)
        if vertex_count == 0 or triangle_count == 0:
            return None
        co = np.empty(vertex_count * 3, dtype=np.float32)
        mesh.vertices.foreach_get("co", co)
        tris = np.empty(triangle_count * 3, dtype=np.int32)
        mesh.loop_triangles.foreach_get("vertices", tris)
        matrix = np.array(evaluated.matrix_world, dtype=np.float64)
        local = co.reshape(-1, 3).astype(np.float64)
        world = local @ matrix[:3, :3].T + matrix[:3, 3]
        return MeshData(obj.name, np.ascontiguousarray(world), tris.reshape(-1, 3))
    finally:
        evaluated.to_mesh_clear()


def read_environment(context: bpy.types.Context, armature: bpy.types.Object,
                     collection: bpy.types.Collection | None,
                     exclude: set | None = None) -> Environment:
    """Reads the environment; EnvironmentError_ when there is no triangle to walk on."""
    objs, label = environment_objects(context, armature, collection, exclude)
    depsgraph = context.evaluated_depsgraph_get()
    meshes = []
    for obj in objs:
        mesh = read_mesh(obj, depsgraph)
        if mesh is not None:
            meshes.append(mesh)
    if not meshes:
        what = (f"{label} has no mesh with faces" if collection is not None else
                "there is no visible mesh with faces besides the creature")
        raise EnvironmentError_(f"environment is empty: {what}")
    return Environment(meshes, label)


def add_mesh_object(context: bpy.types.Context, mesh: MeshData,
                    collection: bpy.types.Collection) -> bpy.types.Object:
    """Creates a mesh object from world-space triangles (used for the built-in scenes)."""
    data = bpy.data.meshes.new(mesh.name)
    data.from_pydata(mesh.positions.tolist(), [], mesh.triangles.tolist())
    data.update(calc_edges=True)
    obj = bpy.data.objects.new(mesh.name, data)
    collection.objects.link(obj)
    return obj


# viewport colours of the physical materials the built-in scenes use
MATERIAL_COLOURS = {"glass": (0.6, 0.8, 0.9, 0.3), "wood": (0.55, 0.35, 0.18, 1.0),
                    "stone": (0.4, 0.4, 0.42, 1.0), "sand": (0.86, 0.76, 0.5, 1.0)}
# the scene's prop shapes -> Blender's rigid-body collision shapes
COLLISION_SHAPES = {"box": "BOX", "sphere": "SPHERE", "cylinder": "CYLINDER",
                    "capsule": "CAPSULE", "convex": "CONVEX_HULL"}


def physical_material(name: str) -> bpy.types.Material:
    """The Blender material named after a physical material (the bake maps it by its name),
    created on first use."""
    found = bpy.data.materials.get(name)
    if found is None:
        found = bpy.data.materials.new(name)
        found.diffuse_color = MATERIAL_COLOURS.get(name.lower(), (0.8, 0.8, 0.8, 1.0))
    return found


def add_prop_object(context: bpy.types.Context, prop,
                    collection: bpy.types.Collection) -> bpy.types.Object:
    """Creates a rigid-body object for a scene prop (io.scenes.PropData): its mesh in its own
    frame, its pose, collision shape, mass and the Blender material named after its material."""
    local = prop.local_mesh()
    data = bpy.data.meshes.new(prop.name)
    data.from_pydata(local.positions.tolist(), [], local.triangles.tolist())
    data.update(calc_edges=True)
    obj = bpy.data.objects.new(prop.name, data)
    collection.objects.link(obj)
    obj.rotation_mode = "QUATERNION"
    obj.location = prop.position
    obj.rotation_quaternion = prop.rotation
    if prop.material:
        data.materials.append(physical_material(prop.material))
    if prop.label:
        obj["scuttle_label"] = prop.label
    view_layer = context.view_layer
    previous = view_layer.objects.active
    view_layer.objects.active = obj
    try:
        with context.temp_override(object=obj, active_object=obj, selected_objects=[obj]):
            bpy.ops.rigidbody.object_add(type="ACTIVE" if prop.dynamic else "PASSIVE")
    finally:
        view_layer.objects.active = previous
    obj.rigid_body.collision_shape = COLLISION_SHAPES[prop.shape]
    obj.rigid_body.mass = prop.mass
    return obj


def add_route_object(context: bpy.types.Context, name: str,
                     points: np.ndarray) -> bpy.types.Object:
    """A poly curve through points (N, 3), linked to the scene's own collection (outside any
    environment collection, so it is a route to follow, not a surface)."""
    curve = bpy.data.curves.new(name, "CURVE")
    curve.dimensions = "3D"
    spline = curve.splines.new("POLY")
    spline.points.add(len(points) - 1)
    coords = np.hstack([np.asarray(points, dtype=np.float64), np.ones((len(points), 1))])
    spline.points.foreach_set("co", coords.astype(np.float32).ravel())
    obj = bpy.data.objects.new(name, curve)
    context.scene.collection.objects.link(obj)
    return obj


def build_geometry(context: bpy.types.Context, geometry,
                   collection: bpy.types.Collection) -> tuple[list[bpy.types.Object],
                                                               bpy.types.Object | None]:
    """Creates a built-in scene (io.scenes.SceneGeometry) in collection, which must be linked
    to the scene: a mesh object per static mesh and a rigid-body object per prop, each with the
    Blender material named after its physical material, and the scene's route as a curve
    ('<scene> route') where it has one. Returns (the surface objects, the route or None)."""
    objects = []
    for mesh in geometry.meshes:
        obj = add_mesh_object(context, mesh, collection)
        if mesh.material:
            obj.data.materials.append(physical_material(mesh.material))
        objects.append(obj)
    for prop in geometry.props:
        objects.append(add_prop_object(context, prop, collection))
    route = None
    if geometry.route is not None:
        route = add_route_object(context, f"{geometry.name} route", geometry.route)
    context.view_layer.update()
    return objects, route
