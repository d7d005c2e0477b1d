"""Props in a bake: a rigid-body cube falls and lands, its motion is keyed in an action named
after the take, its own animation is kept, a passive prop is not keyed, and a bad material
name fails the bake with one line naming the object and changes nothing."""

import bpy
import numpy as np
import pytest

from helpers import bake, build_scene, import_rig, keyframe_arrays, snapshot


def _cube(name, location, size, active=True, mass=0.2):
    mesh = bpy.data.meshes.new(name)
    h = size / 2
    verts = [(x, y, z) for x in (-h, h) for y in (-h, h) for z in (-h, h)]
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    mesh.from_pydata(verts, [], faces)
    obj = bpy.data.objects.new(name, mesh)
    obj.location = location
    bpy.context.scene.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    bpy.ops.rigidbody.object_add(type="ACTIVE" if active else "PASSIVE")
    obj.rigid_body.collision_shape = "BOX"
    obj.rigid_body.mass = mass
    return obj


@pytest.fixture
def scene_with_props():
    bpy.ops.wm.read_homefile(use_empty=True)
    _, collection = build_scene("flat")
    armature = import_rig("huntsman")
    falling = _cube("Falling", (0.6, 0.0, 0.3), 0.1)
    resting = _cube("Block", (-0.6, 0.0, 0.05), 0.1, active=False)
    # the falling cube already has an animation of its own
    falling.keyframe_insert("location", frame=1)
    own = falling.animation_data.action
    for obj in (falling, resting):
        collection.objects.link(obj)
        bpy.context.scene.collection.objects.unlink(obj)
    return armature, collection, falling, resting, own


def test_falling_prop_is_keyed_with_the_take(scene_with_props):
    armature, collection, falling, resting, own = scene_with_props
    take = bake(armature, (1, 90), seed=2, environment=collection, steering="IDLE")
    action = falling.animation_data.action
    assert action is not None and action.name == f"{take.name} · Falling"
    assert action["scuttle_take"] == take["scuttle_take"]
    keys = keyframe_arrays(action)
    z = keys[("location", 2)][:, 1]
    assert len(z) == 90
    assert z[0] == pytest.approx(0.3) and z[5] < 0.3 and abs(z[-1] - 0.05) < 2e-3, (z[0], z[-1])
    assert np.allclose(keys[("location", 0)][:, 1], 0.6, atol=1e-3)
    # the cube's own animation survives on an NLA track; the passive block gets no take
    kept = [s.action for t in falling.animation_data.nla_tracks for s in t.strips]
    assert own in kept
    assert resting.animation_data is None or resting.animation_data.action is None
    # Blender's own solver no longer moves the baked cube
    assert falling.rigid_body.kinematic


def test_unknown_material_fails_naming_the_object(scene_with_props):
    armature, collection, falling, _, _ = scene_with_props
    falling["scuttle_material"] = "unobtainium"
    armature.scuttle.environment = collection
    before = snapshot()
    with pytest.raises(RuntimeError) as info:
        bpy.ops.scuttle.bake(armature=armature.name, use_frame_range=True, frame_start=1,
                             frame_end=10, seed=1)
    message = str(info.value)
    assert "'Falling'" in message and "unobtainium" in message, message
    assert snapshot() == before
