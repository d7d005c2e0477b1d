"""Dust: the dusty foot strikes of a bake (paper §7.1: dust kicked up from a sandy material, its
magnitude linked to the impact speed) as an animated point cloud.

A bake writes one mesh object ``Scuttle Dust · <take>`` with one vertex per puff, at the strike,
and the baked values as point attributes: ``dust_frame`` (the frame it was kicked up),
``dust_speed`` (the foot's impact speed, m/s), ``dust_amount`` (the material's dust times the
speed), ``dust_creature`` and ``dust_leg``. The "Scuttle Dust" geometry-nodes group drives it by
the scene frame: a puff exists from its frame for ``Lifetime`` frames, its radius growing to
``Size`` x cube root of its amount, stored as the ``dust_radius`` attribute on the vertices it
keeps and given to the points it adds for rendering.
"""

from __future__ import annotations

import bpy
import numpy as np

from . import compat

GROUP = "Scuttle Dust"
MODIFIER = "Scuttle Dust"
LIFETIME = 30.0  # frames
SIZE = 0.002     # metres of radius per cube root of dust amount
ATTRIBUTES = ("dust_frame", "dust_speed", "dust_amount", "dust_creature", "dust_leg")


def _value_socket(sockets, kind: str = "VALUE"):
    # the enabled socket of a type among a node's typed alternatives (3.x multi-type nodes)
    for socket in sockets:
        if socket.type == kind and getattr(socket, "enabled", True):
            return socket
    raise LookupError(f"no {kind} socket")


def _math(tree, operation: str, a, b=None):
    node = tree.nodes.new("ShaderNodeMath")
    node.operation = operation
    for index, value in enumerate((a, b)):
        if value is None:
            continue
        if isinstance(value, (int, float)):
            node.inputs[index].default_value = float(value)
        else:
            tree.links.new(value, node.inputs[index])
    return node.outputs[0]


def _attribute(tree, name: str):
    node = tree.nodes.new("GeometryNodeInputNamedAttribute")
    node.data_type = "FLOAT"
    node.inputs["Name"].default_value = name
    return _value_socket(node.outputs)


def dust_group() -> bpy.types.NodeTree:
    """The "Scuttle Dust" geometry-nodes group (built once per file)."""
    group = bpy.data.node_groups.get(GROUP)
    if group is not None:
        return group
    group = bpy.data.node_groups.new(GROUP, "GeometryNodeTree")
    compat.new_group_socket(group, "Geometry", "INPUT", "NodeSocketGeometry")
    life_socket = compat.new_group_socket(group, "Lifetime", "INPUT", "NodeSocketFloat")
    size_socket = compat.new_group_socket(group, "Size", "INPUT", "NodeSocketFloat")
    for socket, value in ((life_socket, LIFETIME), (size_socket, SIZE)):
        socket.default_value = value
        socket.min_value = 1e-6
    compat.new_group_socket(group, "Geometry", "OUTPUT", "NodeSocketGeometry")
    compat.mark_modifier_group(group)
    tree = group
    inputs = tree.nodes.new("NodeGroupInput")
    outputs = tree.nodes.new("NodeGroupOutput")
    time = tree.nodes.new("GeometryNodeInputSceneTime")
    age = _math(tree, "SUBTRACT", time.outputs["Frame"], _attribute(tree, "dust_frame"))
    life = inputs.outputs["Lifetime"]
    # a puff is gone before its frame and after its lifetime
    gone = _math(tree, "MAXIMUM", _math(tree, "LESS_THAN", age, 0.0),
                 _math(tree, "GREATER_THAN", _math(tree, "SUBTRACT", age, life), -0.5))
    delete = tree.nodes.new("GeometryNodeDeleteGeometry")
    delete.domain = "POINT"
    tree.links.new(inputs.outputs["Geometry"], delete.inputs["Geometry"])
    tree.links.new(gone, delete.inputs["Selection"])
    # radius: Size * cbrt(amount) * sqrt((age + 1) / lifetime)
    grow = _math(tree, "SQRT", _math(tree, "MINIMUM", _math(
        tree, "DIVIDE", _math(tree, "ADD", age, 1.0), life), 1.0))
    full = _math(tree, "POWER", _math(tree, "MAXIMUM", _attribute(tree, "dust_amount"), 0.0),
                 1.0 / 3.0)
    radius = _math(tree, "MULTIPLY", _math(tree, "MULTIPLY", full, grow),
                   inputs.outputs["Size"])
    store = tree.nodes.new("GeometryNodeStoreNamedAttribute")
    store.data_type = "FLOAT"
    store.domain = "POINT"
    store.inputs["Name"].default_value = "dust_radius"
    tree.links.new(delete.outputs["Geometry"], store.inputs["Geometry"])
    tree.links.new(radius, _value_socket(store.inputs))
    points = tree.nodes.new("GeometryNodeMeshToPoints")
    points.mode = "VERTICES"
    tree.links.new(store.outputs["Geometry"], points.inputs["Mesh"])
    tree.links.new(_attribute(tree, "dust_radius"), points.inputs["Radius"])
    join = tree.nodes.new("GeometryNodeJoinGeometry")
    tree.links.new(points.outputs["Points"], join.inputs[0])
    tree.links.new(store.outputs["Geometry"], join.inputs[0])
    tree.links.new(join.outputs["Geometry"], outputs.inputs[0])
    return group


def write_dust(context: bpy.types.Context, take_name: str, number: int, armature_name: str,
               frame_start: int, strikes: np.ndarray,
               collection: bpy.types.Collection | None = None) -> bpy.types.Object | None:
    """Writes the dust of a take: strikes is (N, 8) rows (row after the first frame, creature,
    leg, x, y, z, speed, amount) as simulate_group collects them. None when there is no dust."""
    strikes = np.asarray(strikes, dtype=np.float64).reshape(-1, 8)
    strikes = strikes[strikes[:, 7] > 0]
    if not len(strikes):
        return None
    name = f"Scuttle Dust · {take_name}"
    mesh = bpy.data.meshes.new(name)
    mesh.vertices.add(len(strikes))
    mesh.vertices.foreach_set("co", strikes[:, 3:6].astype(np.float32).ravel())
    values = {"dust_frame": frame_start + strikes[:, 0], "dust_creature": strikes[:, 1],
              "dust_leg": strikes[:, 2], "dust_speed": strikes[:, 6],
              "dust_amount": strikes[:, 7]}
    for key in ATTRIBUTES:
        attribute = mesh.attributes.new(key, "FLOAT", "POINT")
        attribute.data.foreach_set("value", values[key].astype(np.float32))
    mesh.update()
    obj = bpy.data.objects.new(name, mesh)
    (collection or context.scene.collection).objects.link(obj)
    obj["scuttle_take"] = number
    obj["scuttle_dust_of"] = armature_name
    modifier = obj.modifiers.new(MODIFIER, "NODES")
    modifier.node_group = dust_group()
    return obj


def dust_objects(take_name: str | None = None) -> list[bpy.types.Object]:
    """The dust objects of every take (or of one take), by name."""
    prefix = "Scuttle Dust · " + (take_name or "")
    return sorted((o for o in bpy.data.objects if o.name.startswith(prefix)
                   and o.get("scuttle_dust_of") is not None), key=lambda o: o.name)


def evaluated_puffs(context: bpy.types.Context, obj: bpy.types.Object,
                    frame: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The puffs alive at frame as Blender evaluates the dust object: positions (N, 3), radii
    (N,) and the frames they were kicked up (N,)."""
    context.scene.frame_set(frame)
    depsgraph = context.evaluated_depsgraph_get()
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        count = len(mesh.vertices)
        co = np.empty(count * 3, dtype=np.float32)
        mesh.vertices.foreach_get("co", co)
        radii = np.empty(count, dtype=np.float32)
        births = np.empty(count, dtype=np.float32)
        if count:
            mesh.attributes["dust_radius"].data.foreach_get("value", radii)
            mesh.attributes["dust_frame"].data.foreach_get("value", births)
    finally:
        evaluated.to_mesh_clear()
    matrix = np.array(obj.matrix_world, dtype=np.float64)
    points = co.reshape(-1, 3).astype(np.float64) @ matrix[:3, :3].T + matrix[:3, 3]
    return points, radii.astype(np.float64), births.astype(np.float64)
