"""Small helpers for the Blender API calls that changed after 3.4 (tested on 3.4; 4.x paths follow
the 4.0 - 4.4 release notes): bone collections, node-group interface sockets, action slots."""

from __future__ import annotations

import bpy

VERSION = bpy.app.version


def has_bone_collections() -> bool:
    """Blender 4.0 replaced bone groups and layers with bone collections."""
    return VERSION >= (4, 0, 0)


def assign_bone_set(armature_object: bpy.types.Object, name: str, bone_names: list[str],
                    color_set: str = "THEME01") -> None:
    """Puts bones into a named set: a bone collection (4.x) or a pose bone group (3.x)."""
    if has_bone_collections():
        arm = armature_object.data
        collection = arm.collections.get(name) or arm.collections.new(name)
        for bone_name in bone_names:
            bone = arm.bones.get(bone_name)
            if bone is not None:
                collection.assign(bone)
        return
    pose = armature_object.pose
    group = pose.bone_groups.get(name) or pose.bone_groups.new(name=name)
    group.color_set = color_set
    for bone_name in bone_names:
        pose_bone = pose.bones.get(bone_name)
        if pose_bone is not None:
            pose_bone.bone_group = group


def new_group_socket(group: bpy.types.NodeTree, name: str, in_out: str,
                     socket_type: str) -> bpy.types.NodeSocket:
    """Adds an input ('INPUT') or output ('OUTPUT') socket to a node group's interface."""
    if VERSION >= (4, 0, 0):
        return group.interface.new_socket(name=name, in_out=in_out, socket_type=socket_type)
    sockets = group.inputs if in_out == "INPUT" else group.outputs
    return sockets.new(socket_type, name)


def has_action_slots() -> bool:
    """Blender 4.4 introduced slotted (layered) actions."""
    return VERSION >= (4, 4, 0)


def assign_action(id_data: bpy.types.ID, action: bpy.types.Action) -> None:
    """Makes action the active action of id_data (with a slot for it on 4.4+)."""
    anim = id_data.animation_data or id_data.animation_data_create()
    anim.action = action
    if has_action_slots() and getattr(anim, "action_slot", None) is None:
        slots = action.slots
        slot = slots[0] if len(slots) else slots.new(id_type=id_data.id_type, name=id_data.name)
        anim.action_slot = slot


def action_fcurves(action: bpy.types.Action, id_data: bpy.types.ID | None = None):
    """The F-curve collection to add channels to: ``action.fcurves`` up to 4.x's legacy API, the
    channelbag of the action's slot for id_data on 5.0 where ``action.fcurves`` is gone."""
    if hasattr(action, "fcurves"):
        return action.fcurves
    slot = action.slots[0] if len(action.slots) else action.slots.new(
        id_type=id_data.id_type, name=id_data.name)
    layer = action.layers[0] if len(action.layers) else action.layers.new("Layer")
    strip = layer.strips[0] if len(layer.strips) else layer.strips.new(type="KEYFRAME")
    return strip.channelbag(slot, ensure=True).fcurves


def new_fcurve(fcurves, data_path: str, index: int, group: str) -> bpy.types.FCurve:
    """Creates an F-curve in a group (the group argument moved in 5.0 channelbags)."""
    try:
        return fcurves.new(data_path, index=index, action_group=group)
    except TypeError:
        return fcurves.new(data_path, index=index, group_name=group)


def push_to_nla(id_data: bpy.types.ID, action: bpy.types.Action, track_name: str,
                start: float, mute: bool = True) -> bpy.types.NlaStrip:
    """Keeps action as a strip on its own (muted) NLA track so it survives and can be switched
    back to; the action also gets a fake user."""
    anim = id_data.animation_data or id_data.animation_data_create()
    track = anim.nla_tracks.new()
    track.name = track_name
    strip = track.strips.new(action.name, int(start), action)
    track.mute = mute
    action.use_fake_user = True
    return strip


def ensure_object_mode(context: bpy.types.Context) -> None:
    """Leaves edit/pose mode so data edits take effect."""
    if context.object is not None and context.object.mode != "OBJECT":
        bpy.ops.object.mode_set(mode="OBJECT")


def group_sockets(group: bpy.types.NodeTree, in_out: str) -> list:
    """The interface sockets of a node group, inputs ('INPUT') or outputs ('OUTPUT'), in order."""
    if VERSION >= (4, 0, 0):
        return [item for item in group.interface.items_tree
                if item.item_type == "SOCKET" and item.in_out == in_out]
    return list(group.inputs if in_out == "INPUT" else group.outputs)


def clear_group_interface(group: bpy.types.NodeTree) -> None:
    """Removes every input and output socket from a node group's interface."""
    if VERSION >= (4, 0, 0):
        group.interface.clear()
        return
    group.inputs.clear()
    group.outputs.clear()


def modifier_input_keys(group: bpy.types.NodeTree) -> dict:
    """Maps each input name of a geometry-nodes group to the key its value has on a Nodes
    modifier (``Input_2`` in 3.x, ``Socket_2`` in 4.x: the socket's identifier)."""
    return {s.name: s.identifier for s in group_sockets(group, "INPUT")}


def mark_modifier_group(group: bpy.types.NodeTree) -> None:
    """Marks a geometry-nodes group as usable by a Nodes modifier (4.x has a flag for it)."""
    if VERSION >= (4, 0, 0) and hasattr(group, "is_modifier"):
        group.is_modifier = True


def new_capture_node(tree: bpy.types.NodeTree, data_type: str, domain: str):
    """A Capture Attribute node for one value; returns (node, value input, captured output).
    4.2 made the node capture a list of items instead of one typed value."""
    node = tree.nodes.new("GeometryNodeCaptureAttribute")
    node.domain = domain
    if hasattr(node, "capture_items"):
        node.capture_items.clear()
        item_type = {"FLOAT_VECTOR": "VECTOR", "FLOAT_COLOR": "RGBA"}.get(data_type, data_type)
        node.capture_items.new(item_type, "Value")
    else:
        node.data_type = data_type
    return node, node.inputs[1], node.outputs[1]


def use_dithered_transparency(material: bpy.types.Material) -> None:
    """EEVEE: dithered (hashed) transparency and shadows; 4.2 renamed the blend settings."""
    if hasattr(material, "surface_render_method"):
        material.surface_render_method = "DITHERED"
    if hasattr(material, "blend_method"):
        material.blend_method = "HASHED"
    if hasattr(material, "shadow_method"):
        material.shadow_method = "HASHED"
    material.use_backface_culling = False
