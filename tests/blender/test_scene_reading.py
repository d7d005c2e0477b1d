"""The environment: a collection or every visible mesh but the creature, evaluated with modifiers,
in world space, triangulated."""

import bpy
import numpy as np
import pytest
from mathutils import Euler

from helpers import import_rig


def _plane(name, size=1.0):
    mesh = bpy.data.meshes.new(name)
    h = size / 2
    mesh.from_pydata([(-h, -h, 0), (h, -h, 0), (h, h, 0), (-h, h, 0)], [], [(0, 1, 2, 3)])
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def test_modifiers_and_world_space(empty):
    from scuttle.blender import scene as scene_mod

    armature = import_rig("huntsman")
    floor = _plane("Floor")
    array = floor.modifiers.new("Array", "ARRAY")
    array.count = 3
    floor.location = (1.0, 2.0, 0.5)
    floor.rotation_euler = Euler((0.2, 0.0, 0.7))
    hidden = _plane("Hidden")
    hidden.hide_set(True)
    bpy.context.view_layer.update()
    env = scene_mod.read_environment(bpy.context, armature, None)
    names = [m.name for m in env.meshes]
    assert names == ["Floor"], "only visible meshes that are not the creature (or its skin)"
    mesh = env.meshes[0]
    assert len(mesh.triangles) == 3 * 2, "evaluated with the Array modifier, triangulated"
    evaluated = floor.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh()
    local = np.array([tuple(v.co) for v in evaluated.vertices])
    m = np.array(floor.matrix_world)
    np.testing.assert_allclose(mesh.positions, local @ m[:3, :3].T + m[:3, 3], atol=1e-6)
    floor.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh_clear()


def test_collection_environment(empty):
    from scuttle.blender import scene as scene_mod

    armature = import_rig("huntsman")
    _plane("Outside")
    rocks = bpy.data.collections.new("Rocks")
    bpy.context.scene.collection.children.link(rocks)
    inner = bpy.data.collections.new("Pebbles")
    rocks.children.link(inner)
    pebble = _plane("Pebble", 0.2)
    bpy.context.scene.collection.objects.unlink(pebble)
    inner.objects.link(pebble)
    env = scene_mod.read_environment(bpy.context, armature, rocks)
    assert [m.name for m in env.meshes] == ["Pebble"] and env.label == "collection 'Rocks'"
    with pytest.raises(scene_mod.EnvironmentError_, match="collection 'Pebbles' has no mesh"):
        pebble.data.clear_geometry()
        scene_mod.read_environment(bpy.context, armature, inner)
