"""Fur on a creature's skin (paper §3.1-3.3): a geometry-nodes modifier that adds shells and fins,
and two shaders that texture them.

The modifier "Scuttle Fur" runs after the skin's Armature modifier, so the fur follows every take.
Its node group "Scuttle Fur" builds, from the deformed skin:

* shells: the skin as an instance, duplicated ``Shells`` times (Duplicate Elements, so the count
  is an input and no repeat zone is needed), each copy realized and pushed out along its smooth
  normals by ``scuttle_shell * Shell Length`` where ``scuttle_shell`` = k / N for copy k = 1..N;
* fins: the chosen edges extruded (Extrude Mesh on edges) and their tips raised along the
  skin's unit vertex normals by ``Fin Length``, kept as separate strips; ``scuttle_fin`` is 0 at
  a fin's root and 1 at its tip.

Every point of the shells and fins also carries ``scuttle_root``, its place on the skin, so a
strand keeps its place from shell to shell and along a fin. The shell shader draws Voronoi strand sites
(sparse through Coverage, thick through Thickness, kinked through a noise offset that grows with
height); alpha falls and brightness rises with ``scuttle_shell``. The fin shader draws the same
strands along the fin and fades them with |cos| of the angle between the fin's normal and the view:
opaque when the fin faces the camera (at the silhouette), transparent when seen edge-on.
"""

from __future__ import annotations

import os
import tempfile
import time

import bpy
import numpy as np
from mathutils import Vector

from ..io import fur as fur_io
from . import compat

MODIFIER = "Scuttle Fur"
GEOMETRY_GROUP = "Scuttle Fur"
SHELL_SHADER = "Scuttle Fur Shell Shader"
FIN_SHADER = "Scuttle Fur Fin Shader"
TAG = "scuttle_fur"  # custom property on everything this module creates
GROUP_VERSION = 2  # bump when the node trees change: older groups are rebuilt


class FurError(ValueError):
    """Bad input for fur (no mesh, unknown preset, missing vertex group)."""


# node-tree building ----------------------------------------------------------------------------

def _socket(sockets, name: str, identifier_hint: str = ""):
    # the socket called name; among same-named sockets (typed variants) the enabled one or the
    # one whose identifier carries the hint
    found = [s for s in sockets if s.name == name]
    if identifier_hint:
        hinted = [s for s in found if s.identifier.endswith(identifier_hint)]
        if hinted:
            return hinted[0]
    enabled = [s for s in found if getattr(s, "enabled", True)]
    if not (enabled or found):
        raise KeyError(f"no socket {name}")
    return (enabled or found)[0]


class _Tree:
    """A thin builder: nodes placed in columns, links by socket name or index."""

    def __init__(self, tree: bpy.types.NodeTree):
        self.tree = tree
        self.column = 0

    def node(self, kind: str, x: float, y: float, **props) -> bpy.types.Node:
        node = self.tree.nodes.new(kind)
        node.location = (x * 220.0, y * -170.0)
        for key, value in props.items():
            setattr(node, key, value)
        return node

    def link(self, src, dst) -> None:
        self.tree.links.new(src, dst)


def _out(node, name, hint=""):
    return _socket(node.outputs, name, hint) if isinstance(name, str) else node.outputs[name]


def _in(node, name, hint=""):
    return _socket(node.inputs, name, hint) if isinstance(name, str) else node.inputs[name]


def _math(t: _Tree, op: str, a, b=None, x=0.0, y=0.0):
    # a Math node; a and b are sockets or numbers
    node = t.node("ShaderNodeMath", x, y, operation=op)
    for i, value in enumerate((a, b)):
        if value is None:
            continue
        if isinstance(value, (int, float)):
            node.inputs[i].default_value = float(value)
        else:
            t.link(value, node.inputs[i])
    return node.outputs[0]


def _new_group(name: str, kind: str) -> bpy.types.NodeTree:
    group = bpy.data.node_groups.get(name)
    if group is not None and group.get(TAG) == GROUP_VERSION and group.bl_idname == kind:
        return group
    if group is None:
        group = bpy.data.node_groups.new(name, kind)
    group.nodes.clear()
    compat.clear_group_interface(group)
    group[TAG] = GROUP_VERSION
    return group


def _add_input(group, name, socket_type, default=None, lo=None, hi=None, description=""):
    socket = compat.new_group_socket(group, name, "INPUT", socket_type)
    if default is not None:
        socket.default_value = default
    if lo is not None:
        socket.min_value = lo
    if hi is not None:
        socket.max_value = hi
    if description and hasattr(socket, "description"):
        socket.description = description
    return socket


def geometry_group() -> bpy.types.NodeTree:
    """The geometry-nodes group "Scuttle Fur" (built once, rebuilt when GROUP_VERSION changes)."""
    group = bpy.data.node_groups.get(GEOMETRY_GROUP)
    if group is not None and group.get(TAG) == GROUP_VERSION:
        return group
    group = _new_group(GEOMETRY_GROUP, "GeometryNodeTree")
    compat.mark_modifier_group(group)
    _add_input(group, "Geometry", "NodeSocketGeometry")
    _add_input(group, "Shells", "NodeSocketInt", 8, 0, 64, "Number of shell layers")
    _add_input(group, "Shell Length", "NodeSocketFloat", 0.002, 0.0, 1e3,
               "Distance of the outermost shell from the skin")
    _add_input(group, "Fins", "NodeSocketBool", True, description="Extrude fins from the edges")
    _add_input(group, "Fin Length", "NodeSocketFloat", 0.003, 0.0, 1e3, "Height of the fins")
    _add_input(group, "Legs Only", "NodeSocketBool", False,
               description="Fins only on edges of faces with the Leg Material")
    _add_input(group, "Leg Material", "NodeSocketMaterial")
    _add_input(group, "Fin Mask", "NodeSocketFloat", 1.0, 0.0, 1.0,
               "Fins on edges whose two points both have a mask of 1 (use a vertex group)")
    _add_input(group, "Shell Material", "NodeSocketMaterial")
    _add_input(group, "Fin Material", "NodeSocketMaterial")
    compat.new_group_socket(group, "Geometry", "OUTPUT", "NodeSocketGeometry")

    t = _Tree(group)
    gin = t.node("NodeGroupInput", -1, 0)
    gout = t.node("NodeGroupOutput", 12, 0)
    position = t.node("GeometryNodeInputPosition", 0, 2)
    normal = t.node("GeometryNodeInputNormal", 0, 3)

    # every point remembers where it sits on the skin
    root = t.node("GeometryNodeStoreNamedAttribute", 1, 0, data_type="FLOAT_VECTOR",
                  domain="POINT")
    _in(root, "Name").default_value = fur_io.ROOT_ATTRIBUTE
    t.link(_out(gin, "Geometry"), _in(root, "Geometry"))
    t.link(_out(position, "Position"), _in(root, "Value", "_Vector"))

    # shells: N copies of the whole skin, copy k lifted by k / N of the shell length
    as_instance = t.node("GeometryNodeGeometryToInstance", 2, -2)
    t.link(_out(root, "Geometry"), _in(as_instance, "Geometry"))
    duplicate = t.node("GeometryNodeDuplicateElements", 3, -2, domain="INSTANCE")
    t.link(_out(as_instance, "Instances"), _in(duplicate, "Geometry"))
    t.link(_out(gin, "Shells"), _in(duplicate, "Amount"))
    layer = _math(t, "ADD", _out(duplicate, "Duplicate Index"), 1.0, 4, -4)
    fraction = _math(t, "DIVIDE", layer, _out(gin, "Shells"), 5, -4)
    shell_value = t.node("GeometryNodeStoreNamedAttribute", 4, -2, data_type="FLOAT",
                         domain="INSTANCE")
    _in(shell_value, "Name").default_value = fur_io.SHELL_ATTRIBUTE
    t.link(_out(duplicate, "Geometry"), _in(shell_value, "Geometry"))
    t.link(fraction, _in(shell_value, "Value", "_Float"))
    realize = t.node("GeometryNodeRealizeInstances", 5, -2)
    t.link(_out(shell_value, "Geometry"), _in(realize, "Geometry"))
    read_shell = t.node("GeometryNodeInputNamedAttribute", 5, -5, data_type="FLOAT")
    _in(read_shell, "Name").default_value = fur_io.SHELL_ATTRIBUTE
    lift = _math(t, "MULTIPLY", _out(read_shell, "Attribute", "_Float"),
                 _out(gin, "Shell Length"), 6, -5)
    offset = t.node("ShaderNodeVectorMath", 7, -5, operation="SCALE")
    t.link(_out(normal, "Normal"), offset.inputs[0])
    t.link(lift, _in(offset, "Scale"))
    lifted = t.node("GeometryNodeSetPosition", 7, -2)
    t.link(_out(realize, "Geometry"), _in(lifted, "Geometry"))
    t.link(_out(offset, "Vector"), _in(lifted, "Offset"))
    shell_mat = t.node("GeometryNodeSetMaterial", 8, -2)
    t.link(_out(lifted, "Geometry"), _in(shell_mat, "Geometry"))
    t.link(_out(gin, "Shell Material"), _in(shell_mat, "Material"))

    # fins: the chosen edges extruded along the normal, kept as separate strips
    mask_ok = _math(t, "GREATER_THAN", _out(gin, "Fin Mask"), 0.999, 2, 3)
    leg_faces = t.node("GeometryNodeMaterialSelection", 1, 5)
    t.link(_out(gin, "Leg Material"), _in(leg_faces, "Material"))
    not_legs_only = _math(t, "SUBTRACT", 1.0, _out(gin, "Legs Only"), 2, 6)
    where = _math(t, "MAXIMUM", _out(leg_faces, "Selection"), not_legs_only, 3, 5)
    chosen = _math(t, "MULTIPLY", mask_ok, where, 4, 4)
    chosen = _math(t, "MULTIPLY", chosen, _out(gin, "Fins"), 5, 4)
    # the skin's unit vertex normals, captured before extrusion (its own Offset would average
    # edge normals, shortening fins at corners); the new tip points inherit them
    along, along_in, along_out = compat.new_capture_node(group, "FLOAT_VECTOR", "POINT")
    along.location = (5 * 220.0, -170.0)
    t.link(_out(root, "Geometry"), along.inputs[0])
    t.link(_out(normal, "Normal"), along_in)
    extrude = t.node("GeometryNodeExtrudeMesh", 6, 2, mode="EDGES")
    t.link(along.outputs[0], _in(extrude, "Mesh"))
    t.link(chosen, _in(extrude, "Selection"))
    _in(extrude, "Offset Scale").default_value = 0.0
    # extrusion appends the new (tip) points after the skin's own
    size = t.node("GeometryNodeAttributeDomainSize", 5, 6, component="MESH")
    t.link(_out(gin, "Geometry"), _in(size, "Geometry"))
    index = t.node("GeometryNodeInputIndex", 6, 6)
    tip = _math(t, "GREATER_THAN", _out(index, "Index"), 0.0, 7, 6)
    bound = _math(t, "SUBTRACT", _out(size, "Point Count"), 0.5, 7, 7)
    t.link(bound, tip.node.inputs[1])
    raise_by = t.node("ShaderNodeVectorMath", 7, 4, operation="SCALE")
    t.link(along_out, raise_by.inputs[0])
    t.link(_out(gin, "Fin Length"), _in(raise_by, "Scale"))
    raised = t.node("GeometryNodeSetPosition", 7, 3)
    t.link(_out(extrude, "Mesh"), _in(raised, "Geometry"))
    t.link(tip, _in(raised, "Selection"))
    t.link(_out(raise_by, "Vector"), _in(raised, "Offset"))
    fin_value = t.node("GeometryNodeStoreNamedAttribute", 8, 2, data_type="FLOAT",
                       domain="POINT")
    _in(fin_value, "Name").default_value = fur_io.FIN_ATTRIBUTE
    t.link(_out(raised, "Geometry"), _in(fin_value, "Geometry"))
    t.link(tip, _in(fin_value, "Value", "_Float"))
    strips = t.node("GeometryNodeSeparateGeometry", 8, 2, domain="FACE")
    t.link(_out(fin_value, "Geometry"), _in(strips, "Geometry"))
    t.link(_out(extrude, "Side"), _in(strips, "Selection"))
    flat = t.node("GeometryNodeSetShadeSmooth", 9, 2)
    t.link(_out(strips, "Selection"), _in(flat, "Geometry"))
    _in(flat, "Shade Smooth").default_value = False
    fin_mat = t.node("GeometryNodeSetMaterial", 10, 2)
    t.link(_out(flat, "Geometry"), _in(fin_mat, "Geometry"))
    t.link(_out(gin, "Fin Material"), _in(fin_mat, "Material"))

    # the skin, then its shells, then its fins
    join = t.node("GeometryNodeJoinGeometry", 11, 0)
    for geometry in (_out(fin_mat, "Geometry"), _out(shell_mat, "Geometry"),
                     _out(gin, "Geometry")):
        t.link(geometry, _in(join, "Geometry"))
    t.link(_out(join, "Geometry"), _in(gout, "Geometry"))
    return group


def _strands(t: _Tree, gin, height, x0: float, taper: float):
    # strand sites on the skin (Voronoi cells) whose place wanders sideways with height (kink);
    # returns (opacity of a strand at this point, per-strand brightness variation)
    root = t.node("ShaderNodeAttribute", x0, 3, attribute_type="GEOMETRY",
                  attribute_name=fur_io.ROOT_ATTRIBUTE)
    wander = t.node("ShaderNodeTexNoise", x0 + 1, 4, noise_dimensions="3D")
    t.link(_out(root, "Vector"), _in(wander, "Vector"))
    t.link(_out(gin, "Kink Scale"), _in(wander, "Scale"))
    _in(wander, "Detail").default_value = 1.0
    centred = t.node("ShaderNodeVectorMath", x0 + 2, 4, operation="SUBTRACT")
    t.link(_out(wander, "Color"), centred.inputs[0])
    centred.inputs[1].default_value = (0.5, 0.5, 0.5)
    reach = _math(t, "DIVIDE", _out(gin, "Kink"), _out(gin, "Density"), x0 + 2, 5)
    reach = _math(t, "MULTIPLY", reach, height, x0 + 3, 5)
    bend = t.node("ShaderNodeVectorMath", x0 + 3, 4, operation="SCALE")
    t.link(_out(centred, "Vector"), bend.inputs[0])
    t.link(reach, _in(bend, "Scale"))
    place = t.node("ShaderNodeVectorMath", x0 + 4, 3, operation="ADD")
    t.link(_out(root, "Vector"), place.inputs[0])
    t.link(_out(bend, "Vector"), place.inputs[1])
    cells = t.node("ShaderNodeTexVoronoi", x0 + 5, 3, voronoi_dimensions="3D", feature="F1")
    t.link(_out(place, "Vector"), _in(cells, "Vector"))
    t.link(_out(gin, "Density"), _in(cells, "Scale"))
    # a strand thins toward its tip
    thin = _math(t, "MULTIPLY", height, -taper, x0 + 5, 6)
    thin = _math(t, "ADD", thin, 1.0, x0 + 6, 6)
    radius = _math(t, "MULTIPLY", _out(gin, "Thickness"), 0.5, x0 + 6, 7)
    radius = _math(t, "MULTIPLY", radius, thin, x0 + 7, 6)
    inside = _math(t, "LESS_THAN", _out(cells, "Distance"), radius, x0 + 8, 3)
    channels = t.node("ShaderNodeSeparateColor", x0 + 6, 2) if hasattr(
        bpy.types, "ShaderNodeSeparateColor") else t.node("ShaderNodeSeparateRGB", x0 + 6, 2)
    t.link(_out(cells, "Color"), channels.inputs[0])
    grows = _math(t, "LESS_THAN", channels.outputs[0], _out(gin, "Coverage"), x0 + 7, 2)
    strand = _math(t, "MULTIPLY", inside, grows, x0 + 9, 3)
    variation = _math(t, "MULTIPLY", channels.outputs[1], 0.5, x0 + 7, 1)
    variation = _math(t, "ADD", variation, 0.75, x0 + 8, 1)
    return strand, variation


def _surface(t: _Tree, gin, height, variation, alpha, x0: float, gout) -> None:
    # colour brightens from root to tip; the strand's alpha mixes it with transparency
    gain = _math(t, "SUBTRACT", _out(gin, "Tip Brightness"), _out(gin, "Root Brightness"), x0, 0)
    gain = _math(t, "MULTIPLY", gain, height, x0 + 1, 0)
    gain = _math(t, "ADD", gain, _out(gin, "Root Brightness"), x0 + 2, 0)
    gain = _math(t, "MULTIPLY", gain, variation, x0 + 3, 0)
    tint = t.node("ShaderNodeVectorMath", x0 + 4, 0, operation="SCALE")
    t.link(_out(gin, "Color"), tint.inputs[0])
    t.link(gain, _in(tint, "Scale"))
    bsdf = t.node("ShaderNodeBsdfPrincipled", x0 + 5, 0)
    t.link(_out(tint, "Vector"), _in(bsdf, "Base Color"))
    t.link(_out(gin, "Roughness"), _in(bsdf, "Roughness"))
    clear = t.node("ShaderNodeBsdfTransparent", x0 + 5, -2)
    mix = t.node("ShaderNodeMixShader", x0 + 6, 0)
    t.link(alpha, mix.inputs[0])
    t.link(_out(clear, "BSDF"), mix.inputs[1])
    t.link(_out(bsdf, "BSDF"), mix.inputs[2])
    t.link(mix.outputs[0], _in(gout, "Shader"))


def _shader_inputs(group, fins: bool) -> None:
    _add_input(group, "Color", "NodeSocketColor", (0.06, 0.04, 0.03, 1.0))
    _add_input(group, "Root Brightness", "NodeSocketFloat", 0.4, 0.0, 10.0,
               "RGB multiplier at the skin")
    _add_input(group, "Tip Brightness", "NodeSocketFloat", 1.6, 0.0, 10.0,
               "RGB multiplier at the tips (the outermost shell, a fin's edge)")
    _add_input(group, "Density", "NodeSocketFloat", 2000.0, 0.0, 1e6,
               "Strand sites per unit length")
    _add_input(group, "Thickness", "NodeSocketFloat", 0.7, 0.0, 4.0,
               "Strand width as a fraction of the spacing (thick coat: high)")
    _add_input(group, "Coverage", "NodeSocketFloat", 0.9, 0.0, 1.0,
               "Fraction of sites with a strand (sparse coat: low)")
    _add_input(group, "Kink", "NodeSocketFloat", 0.3, 0.0, 10.0,
               "Sideways wander of a strand at its tip, in strand spacings")
    _add_input(group, "Kink Scale", "NodeSocketFloat", 900.0, 0.0, 1e6,
               "How quickly the wander changes along the skin (per unit length)")
    if fins:
        _add_input(group, "Fade", "NodeSocketFloat", 1.0, 0.0, 16.0,
                   "Exponent of the fade from facing the view (opaque) to edge-on (clear)")
    else:
        _add_input(group, "Alpha Falloff", "NodeSocketFloat", 0.75, 0.0, 1.0,
                   "Opacity lost from the innermost to the outermost shell")
    _add_input(group, "Roughness", "NodeSocketFloat", 0.6, 0.0, 1.0)
    compat.new_group_socket(group, "Shader", "OUTPUT", "NodeSocketShader")


def shell_shader() -> bpy.types.NodeTree:
    """The shader group for shells: strands whose alpha falls and brightness rises outward."""
    group = bpy.data.node_groups.get(SHELL_SHADER)
    if group is not None and group.get(TAG) == GROUP_VERSION:
        return group
    group = _new_group(SHELL_SHADER, "ShaderNodeTree")
    _shader_inputs(group, fins=False)
    t = _Tree(group)
    gin = t.node("NodeGroupInput", -1, 0)
    gout = t.node("NodeGroupOutput", 18, 0)
    shell = t.node("ShaderNodeAttribute", 0, 0, attribute_type="GEOMETRY",
                   attribute_name=fur_io.SHELL_ATTRIBUTE)
    height = _out(shell, "Fac")
    strand, variation = _strands(t, gin, height, 1, taper=0.5)
    fade = _math(t, "MULTIPLY", height, _out(gin, "Alpha Falloff"), 10, 4)
    fade = _math(t, "SUBTRACT", 1.0, fade, 11, 4)
    alpha = _math(t, "MULTIPLY", strand, fade, 12, 4)
    _surface(t, gin, height, variation, alpha, 11, gout)
    return group


def fin_shader() -> bpy.types.NodeTree:
    """The shader group for fins: strands faded by the angle between the fin and the view."""
    group = bpy.data.node_groups.get(FIN_SHADER)
    if group is not None and group.get(TAG) == GROUP_VERSION:
        return group
    group = _new_group(FIN_SHADER, "ShaderNodeTree")
    _shader_inputs(group, fins=True)
    t = _Tree(group)
    gin = t.node("NodeGroupInput", -1, 0)
    gout = t.node("NodeGroupOutput", 18, 0)
    fin = t.node("ShaderNodeAttribute", 0, 0, attribute_type="GEOMETRY",
                 attribute_name=fur_io.FIN_ATTRIBUTE)
    height = _out(fin, "Fac")
    strand, variation = _strands(t, gin, height, 1, taper=0.6)
    # |cos| of the angle between the fin's normal and the direction to the viewer
    geometry = t.node("ShaderNodeNewGeometry", 9, 6)
    cosine = t.node("ShaderNodeVectorMath", 10, 6, operation="DOT_PRODUCT")
    t.link(_out(geometry, "Normal"), cosine.inputs[0])
    t.link(_out(geometry, "Incoming"), cosine.inputs[1])
    facing = _math(t, "ABSOLUTE", _out(cosine, "Value"), None, 11, 6)
    facing = _math(t, "POWER", facing, _out(gin, "Fade"), 12, 6)
    alpha = _math(t, "MULTIPLY", strand, facing, 13, 4)
    _surface(t, gin, height, variation, alpha, 11, gout)
    return group


def _material(name: str, group: bpy.types.NodeTree, values: dict) -> bpy.types.Material:
    mat = bpy.data.materials.get(name)
    if mat is None:
        mat = bpy.data.materials.new(name)
    mat[TAG] = True
    mat.use_nodes = True
    tree = mat.node_tree
    node = tree.nodes.get("Scuttle Fur")
    if node is None or node.bl_idname != "ShaderNodeGroup" or node.node_tree is not group:
        tree.nodes.clear()
        node = tree.nodes.new("ShaderNodeGroup")
        node.name = "Scuttle Fur"
        node.node_tree = group
        out = tree.nodes.new("ShaderNodeOutputMaterial")
        out.location = (300, 0)
        tree.links.new(node.outputs["Shader"], out.inputs["Surface"])
    for key, value in values.items():
        node.inputs[key].default_value = value
    # EEVEE: dithered transparency, both sides, transparent shadows
    compat.use_dithered_transparency(mat)
    mat.diffuse_color = tuple(values["Color"])
    return mat


def materials(preset: fur_io.FurPreset) -> tuple[bpy.types.Material, bpy.types.Material]:
    """The shell and fin materials of a preset ("Scuttle Fur Shell · NAME", "... Fin · NAME"),
    created or reset to the preset's values."""
    color = tuple(preset.color) + (1.0,)
    common = {"Color": color, "Root Brightness": preset.root_brightness,
              "Tip Brightness": preset.tip_brightness, "Kink": preset.kink,
              "Kink Scale": preset.kink_scale, "Roughness": 0.6}
    shell = _material(f"Scuttle Fur Shell · {preset.name}", shell_shader(), common | {
        "Density": preset.density, "Thickness": preset.thickness, "Coverage": preset.coverage,
        "Alpha Falloff": preset.alpha_falloff})
    fin = _material(f"Scuttle Fur Fin · {preset.name}", fin_shader(), common | {
        "Density": preset.fin_density, "Thickness": preset.thickness,
        "Coverage": preset.fin_coverage, "Fade": preset.fin_fade})
    return shell, fin


# the modifier -----------------------------------------------------------------------------------

def resolve_skins(context: bpy.types.Context, name: str = "") -> list[bpy.types.Object]:
    """The meshes to put fur on: the named (or active) mesh, or the skin meshes of the named (or
    active) armature. FurError when there is none."""
    if name:
        obj = bpy.data.objects.get(name)
        if obj is None:
            raise FurError(f"no object named '{name}'")
    else:
        obj = context.active_object
        if obj is None:
            raise FurError("no active object: select the creature's skin mesh or its armature")
    if obj.type == "MESH":
        return [obj]
    if obj.type == "ARMATURE":
        skins = [c for c in obj.children if c.type == "MESH" and c.get("scuttle_skin")]
        skins = skins or [c for c in obj.children if c.type == "MESH"]
        if not skins:
            raise FurError(f"armature '{obj.name}' has no skin mesh (import the rig with Skin on, "
                           "or select a mesh)")
        return skins
    raise FurError(f"'{obj.name}' is a {obj.type.lower()}, not a mesh or an armature")


def fur_modifier(obj: bpy.types.Object):
    """The object's Scuttle Fur modifier, or None."""
    for mod in obj.modifiers:
        if mod.type == "NODES" and mod.node_group is not None and (
                mod.node_group.name == GEOMETRY_GROUP or mod.name == MODIFIER):
            return mod
    return None


def set_input(obj: bpy.types.Object, name: str, value) -> None:
    """Sets one input of the object's fur modifier by its interface name."""
    mod = fur_modifier(obj)
    key = compat.modifier_input_keys(mod.node_group)[name]
    mod[key] = value
    obj.update_tag()


def get_input(obj: bpy.types.Object, name: str):
    """One input of the object's fur modifier by its interface name."""
    mod = fur_modifier(obj)
    return mod[compat.modifier_input_keys(mod.node_group)[name]]


def check(obj: bpy.types.Object, preset_name: str, fin_group: str = "") -> fur_io.FurPreset:
    """Validates everything add_fur needs before it changes anything; returns the preset."""
    try:
        preset = fur_io.validate(fur_io.find(preset_name))
    except fur_io.FurError as exc:
        raise FurError(str(exc)) from None
    if obj.type != "MESH":
        raise FurError(f"'{obj.name}' is a {obj.type.lower()}, not a mesh")
    if not len(obj.data.polygons):
        raise FurError(f"mesh '{obj.name}' has no faces to grow fur on")
    if fin_group and obj.vertex_groups.get(fin_group) is None:
        raise FurError(f"mesh '{obj.name}' has no vertex group '{fin_group}'")
    return preset


def leg_material(obj: bpy.types.Object):
    """The material of the skin's legs ("Scuttle Legs", as the generated skin has), or None."""
    return next((m for m in obj.data.materials if m is not None and m.name == "Scuttle Legs"),
                None)


def add_fur(obj: bpy.types.Object, preset_name: str, fin_group: str = ""):
    """Puts the preset's fur on obj (a mesh), or resets the fur it has to the preset: one
    modifier, after the Armature modifier. fin_group, when given, is a vertex group: fins grow
    only on edges with both points in it. Returns the modifier."""
    preset = check(obj, preset_name, fin_group)
    group = geometry_group()
    shell_mat, fin_mat = materials(preset)
    mod = fur_modifier(obj)
    if mod is None:
        mod = obj.modifiers.new(MODIFIER, "NODES")
        mod.node_group = group
    elif mod.node_group is not group:
        mod.node_group = group
    keys = compat.modifier_input_keys(group)
    legs = leg_material(obj)
    values = {"Shells": preset.shells, "Shell Length": preset.shell_length,
              "Fins": preset.fins, "Fin Length": preset.fin_length,
              "Legs Only": preset.fin_edges == "LEGS" and legs is not None, "Leg Material": legs,
              "Shell Material": shell_mat, "Fin Material": fin_mat, "Fin Mask": 1.0}
    for name, value in values.items():
        mod[keys[name]] = value
    mask = keys["Fin Mask"]
    mod[mask + "_use_attribute"] = 1 if fin_group else 0
    mod[mask + "_attribute_name"] = fin_group
    # after the armature, so the fur follows the pose
    armature_at = max((i for i, m in enumerate(obj.modifiers) if m.type == "ARMATURE"),
                      default=-1)
    index = list(obj.modifiers).index(mod)
    if index < armature_at:
        _move_modifier(obj, mod, armature_at)
    obj[TAG] = preset.name
    obj.update_tag()
    return mod


def _move_modifier(obj, mod, index: int) -> None:
    if hasattr(obj.modifiers, "move"):
        obj.modifiers.move(list(obj.modifiers).index(mod), index)
        return
    with bpy.context.temp_override(object=obj, active_object=obj):
        bpy.ops.object.modifier_move_to_index(modifier=mod.name, index=index)


def remove_fur(obj: bpy.types.Object) -> bool:
    """Removes the fur modifier and the groups and materials it added that nothing else uses;
    returns whether there was fur."""
    mod = fur_modifier(obj)
    if mod is None:
        return False
    used = []
    group = mod.node_group
    for key in compat.modifier_input_keys(group).values():
        value = mod.get(key)
        if isinstance(value, bpy.types.Material):
            used.append(value)
    obj.modifiers.remove(mod)
    if TAG in obj:
        del obj[TAG]
    if group is not None and group.get(TAG) is not None and group.users == 0:
        bpy.data.node_groups.remove(group)
    for mat in used:
        if mat.get(TAG) and mat.users == 0:
            bpy.data.materials.remove(mat)
    for name in (SHELL_SHADER, FIN_SHADER):
        shader = bpy.data.node_groups.get(name)
        if shader is not None and shader.get(TAG) is not None and shader.users == 0:
            bpy.data.node_groups.remove(shader)
    obj.update_tag()
    return True


# the picture ------------------------------------------------------------------------------------

def _render_setup(scene, width: int, height: int, samples: int) -> None:
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = samples
    scene.cycles.use_denoising = False  # Debian's Blender has no OpenImageDenoise
    if hasattr(scene.cycles, "use_preview_denoising"):
        scene.cycles.use_preview_denoising = False
    if hasattr(scene.cycles, "use_adaptive_sampling"):
        scene.cycles.use_adaptive_sampling = False
    scene.cycles.max_bounces = 4
    scene.cycles.transparent_max_bounces = 64  # every shell and fin a ray crosses
    scene.render.film_transparent = True
    scene.render.resolution_x, scene.render.resolution_y = width, height
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_mode = "RGBA"
    scene.render.use_stamp = False


def render_pixels(scene, path: str) -> np.ndarray:
    """Renders the scene's camera to path and returns its RGBA pixels (rows bottom to top)."""
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True)
    image = bpy.data.images.load(path)
    pixels = np.empty(image.size[0] * image.size[1] * 4, dtype=np.float32)
    image.pixels.foreach_get(pixels)
    shape = (image.size[1], image.size[0], 4)
    bpy.data.images.remove(image)
    return pixels.reshape(shape)


def render_comparison(context: bpy.types.Context, obj: bpy.types.Object, out_path: str,
                      width: int = 320, height: int = 240, samples: int = 16) -> dict:
    """Renders obj's fur twice, fins only (left) and fins with shells (right), like the paper's
    Fig. 1, with Cycles on the CPU, into one PNG. Returns timings and the mean alpha of each half
    (how much of the frame the creature covers)."""
    scene = context.scene
    _render_setup(scene, width, height, samples)
    from .contact_sheet import world_and_sun

    world_and_sun(scene, (0.6, 0.62, 0.66, 1.0), 0.6, "Scuttle Fur Key", 3.0, 10.0, (45, 10, -30))
    # a camera in front of, above and to the left of the creature
    corners = [obj.matrix_world @ Vector(c) for c in obj.bound_box]
    centre = sum(corners, Vector()) / 8.0
    size = max((c - centre).length for c in corners)
    cam_data = bpy.data.cameras.get("Scuttle Fur Camera") or bpy.data.cameras.new(
        "Scuttle Fur Camera")
    cam_data.lens = 50
    cam_data.clip_start = size * 0.01
    camera = bpy.data.objects.get("Scuttle Fur Camera") or bpy.data.objects.new(
        "Scuttle Fur Camera", cam_data)
    if camera.name not in scene.collection.objects:
        scene.collection.objects.link(camera)
    scene.camera = camera
    camera.location = centre + Vector((-0.45, 0.75, 0.5)).normalized() * size * 2.35
    camera.rotation_euler = (centre - camera.location).to_track_quat("-Z", "Y").to_euler()

    shells = get_input(obj, "Shells")
    fins = get_input(obj, "Fins")
    folder = tempfile.mkdtemp(prefix="scuttle_fur_")
    tiles, seconds, coverage = [], [], []
    try:
        for with_shells in (False, True):
            set_input(obj, "Shells", shells if with_shells else 0)
            set_input(obj, "Fins", True)
            start = time.perf_counter()
            pixels = render_pixels(scene, os.path.join(folder, f"fur_{int(with_shells)}.png"))
            seconds.append(time.perf_counter() - start)
            coverage.append(float(pixels[..., 3].mean()))
            tiles.append(pixels)
    finally:
        set_input(obj, "Shells", shells)
        set_input(obj, "Fins", fins)
        for name in os.listdir(folder):
            os.remove(os.path.join(folder, name))
        os.rmdir(folder)
    # side by side over a plain backdrop
    sheet = np.concatenate(tiles, axis=1)
    backdrop = np.array([0.62, 0.64, 0.68], dtype=np.float32)
    alpha = sheet[..., 3:4]
    sheet[..., :3] = sheet[..., :3] * alpha + backdrop * (1.0 - alpha)
    sheet[..., 3] = 1.0
    sheet[:, width - 1:width + 1, :3] = 1.0
    image = bpy.data.images.new("Scuttle Fur", 2 * width, height, alpha=True)
    image.pixels.foreach_set(sheet.ravel())
    image.filepath_raw = out_path
    image.file_format = "PNG"
    image.save()
    bpy.data.images.remove(image)
    return {"seconds": seconds, "coverage": coverage, "path": out_path}
