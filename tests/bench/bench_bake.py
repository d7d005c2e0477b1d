"""Benchmark (not a timed test): a 600-frame Scuttle bake of a huntsman climbing the stairs against
Blender's own ``bpy.ops.nla.bake`` of a rig with the same bones whose legs follow animated empties
through IK constraints, in the same Blender run. Prints a table and the ratio per frame.

    blender -b --factory-startup --python-exit-code 1 -P tests/bench/bench_bake.py [-- --frames N]
"""

import math
import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "addon"))

import addon_utils  # noqa: E402
import bpy  # noqa: E402


def _frames() -> int:
    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    return int(args[args.index("--frames") + 1]) if "--frames" in args else 600


def _fresh():
    bpy.ops.wm.read_homefile(use_empty=True)
    if not hasattr(bpy.types.Object, "scuttle"):
        addon_utils.enable("scuttle", default_set=False)


def _import(skin: bool):
    before = set(bpy.data.objects)
    assert bpy.ops.scuttle.import_skeleton(
        filepath=os.path.join(ROOT, "rigs", "huntsman.skeleton.xml"), skin=skin) == {"FINISHED"}
    return next(o for o in bpy.data.objects if o not in before and o.type == "ARMATURE")


def bench_scuttle(frames: int) -> dict:
    """The add-on's bake operator on the stairs scene: read scene, simulate, write keys."""
    from scuttle.blender import bake as bake_mod
    from scuttle.blender.scene import add_mesh_object
    from scuttle.io import scenes

    _fresh()
    geometry = scenes.stairs_scene()
    collection = bpy.data.collections.new("Environment")
    bpy.context.scene.collection.children.link(collection)
    for mesh in geometry.meshes:
        add_mesh_object(bpy.context, mesh, collection)
    armature = _import(skin=True)
    armature.scuttle.environment = collection
    scene = bpy.context.scene
    scene.render.fps, scene.render.fps_base = 60, 1.0
    goal = ",".join(f"{v:.4f}" for v in geometry.goal)
    began = time.perf_counter()
    result = bpy.ops.scuttle.bake(armature=armature.name, goal=goal, use_frame_range=True,
                                  frame_start=1, frame_end=frames, seed=7)
    wall = time.perf_counter() - began
    assert result == {"FINISHED"}
    # the phases, once more, through the module
    began = time.perf_counter()
    prepared = bake_mod.prepare(bpy.context, armature, bake_mod.BakeOptions(
        frame_start=1, frame_end=frames, steering="GOAL", goal_point=geometry.goal, seed=7))
    t_prepare = time.perf_counter() - began
    sim = bake_mod.simulate(prepared)
    began = time.perf_counter()
    bake_mod.write_take(bpy.context, prepared, sim)
    t_write = time.perf_counter() - began
    return {"wall": wall, "bones": len(armature.data.bones), "prepare": t_prepare,
            "simulate": sim.seconds, "write": t_write,
            "keys": sum(len(fc.keyframe_points) for fc in armature.animation_data.action.fcurves)}


def bench_blender_ik(frames: int) -> dict:
    """The same bones as a plain IK rig: each leg's last segment follows an animated empty through
    an IK constraint (chain to the coxa), the body bone slides forward; nla.bake with visual keying
    bakes every bone."""
    from scuttle.blender import creature
    from scuttle.io import extension

    _fresh()
    armature = _import(skin=False)
    c = creature.build(extension.load(), armature)
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 1, frames
    step = 8  # frames per stride
    root = armature.pose.bones[c.root_name]
    root.location = (0.0, 0.0, 0.0)
    root.keyframe_insert("location", frame=1)
    root.location = (0.0, 0.0, -0.9)  # the root bone points backwards: -Y of the bone is forward
    root.keyframe_insert("location", frame=frames)
    for leg, bones in enumerate(c.leg_bones):
        foot = armature.data.bones[c.names[bones[-1]]]
        target = bpy.data.objects.new(f"IK target {c.leg_names[leg]}", None)
        scene.collection.objects.link(target)
        start = armature.matrix_world @ foot.head_local
        phase = (leg % 2) * step // 2
        for f in range(1, frames + 1, step // 2):
            k = (f + phase) // step
            lifted = ((f + phase) // (step // 2)) % 2 == 1
            target.location = (start.x, start.y + 0.9 * k * step / frames, start.z + (0.004 if lifted else 0.0))
            target.keyframe_insert("location", frame=f)
        ik = armature.pose.bones[c.names[bones[-2]]].constraints.new("IK")
        ik.target = target
        ik.chain_count = len(bones) - 1
        ik.use_tail = True
    for obj in bpy.context.selected_objects:
        obj.select_set(False)
    bpy.context.view_layer.objects.active = armature
    armature.select_set(True)
    bpy.ops.object.mode_set(mode="POSE")
    for bone in armature.data.bones:
        bone.select = True
    began = time.perf_counter()
    bpy.ops.nla.bake(frame_start=1, frame_end=frames, step=1, only_selected=True,
                     visual_keying=True, clear_constraints=False, use_current_action=False,
                     bake_types={"POSE"})
    wall = time.perf_counter() - began
    bpy.ops.object.mode_set(mode="OBJECT")
    action = armature.animation_data.action
    return {"wall": wall, "bones": len(armature.data.bones),
            "keys": sum(len(fc.keyframe_points) for fc in action.fcurves)}


def main() -> int:
    frames = _frames()
    scuttle = bench_scuttle(frames)
    blender = bench_blender_ik(frames)
    per = lambda r: 1000.0 * r["wall"] / frames  # noqa: E731
    rows = [
        ("Scuttle bake (stairs: physics, gait, IK, keys)", scuttle["bones"], scuttle["wall"],
         per(scuttle), scuttle["keys"]),
        ("  prepare (rig, scene, world)", "", scuttle["prepare"], 1000 * scuttle["prepare"] / frames, ""),
        ("  simulate (core)", "", scuttle["simulate"], 1000 * scuttle["simulate"] / frames, ""),
        ("  write keyframes", "", scuttle["write"], 1000 * scuttle["write"] / frames, ""),
        ("Blender nla.bake (IK rig, 8 animated empties)", blender["bones"], blender["wall"],
         per(blender), blender["keys"]),
    ]
    print()
    print(f"bake of {frames} frames, Blender {bpy.app.version_string}")
    print(f"| {'bake':48} | {'bones':>5} | {'wall s':>8} | {'ms/frame':>9} | {'keys':>7} |")
    print(f"|{'-' * 50}|{'-' * 7}|{'-' * 10}|{'-' * 11}|{'-' * 9}|")
    for name, bones, wall, ms, keys in rows:
        print(f"| {name:48} | {bones!s:>5} | {wall:8.3f} | {ms:9.3f} | {keys!s:>7} |")
    ratio = per(blender) / per(scuttle) if per(scuttle) > 0 else math.inf
    print(f"per frame, Scuttle is {ratio:.1f}x faster than Blender's IK bake (target: >= 20x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
