"""The generated low-poly skin as a Blender mesh, weighted to the bones and deformed by the
armature (Armature modifier, parented to the armature object)."""

from __future__ import annotations

import bpy
import numpy as np

from ..io.skin import PART_NAMES, build_skin
from . import armature as arm

_COLORS = {"Body": (0.075, 0.045, 0.025, 1.0), "Legs": (0.11, 0.07, 0.04, 1.0)}


def _material(name: str) -> bpy.types.Material:
    full = f"Scuttle {name}"
    mat = bpy.data.materials.get(full)
    if mat is None:
        mat = bpy.data.materials.new(full)
        mat.use_nodes = True
        bsdf = mat.node_tree.nodes.get("Principled BSDF")
        if bsdf is not None:
            bsdf.inputs["Base Color"].default_value = _COLORS[name]
            bsdf.inputs["Roughness"].default_value = 0.55
        mat.diffuse_color = _COLORS[name]
    return mat


def create_skin(context: bpy.types.Context, armature_object: bpy.types.Object,
                leg_bones: list[list[int]], body_forward: tuple, body_up: tuple,
                collection: bpy.types.Collection | None = None) -> bpy.types.Object:
    """Builds the skin for the armature's rest pose and binds it; returns the mesh object."""
    data = armature_object.data
    names, parents, wp, wr = arm.world_rest_arrays(data)
    lengths = np.array([data.bones[n].length for n in names])
    skin = build_skin(names, parents, wp, wr, lengths, leg_bones, np.asarray(body_forward),
                      np.asarray(body_up))
    verts, polys, vertex_bone, polygon_part = skin.as_arrays()
    mesh = bpy.data.meshes.new(armature_object.name + " Skin")
    mesh.from_pydata(verts.tolist(), [], [list(p) for p in polys])
    mesh.update(calc_edges=True)
    for part_name in PART_NAMES:
        mesh.materials.append(_material(part_name))
    mesh.polygons.foreach_set("material_index", polygon_part.astype(np.int32))
    mesh.polygons.foreach_set("use_smooth", np.ones(len(polys), dtype=bool))
    obj = bpy.data.objects.new(armature_object.name + " Skin", mesh)
    (collection or armature_object.users_collection[0]).objects.link(obj)
    # one vertex group per bone that owns vertices, rigid weights
    for bone in np.unique(vertex_bone):
        group = obj.vertex_groups.new(name=names[int(bone)])
        group.add(np.flatnonzero(vertex_bone == bone).tolist(), 1.0, "REPLACE")
    obj.parent = armature_object
    obj.parent_type = "OBJECT"
    obj.matrix_parent_inverse.identity()
    modifier = obj.modifiers.new("Armature", "ARMATURE")
    modifier.object = armature_object
    modifier.use_vertex_groups = True
    obj["scuttle_skin"] = True
    return obj
