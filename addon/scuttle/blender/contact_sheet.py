"""A contact sheet of a take: a few frames rendered with Cycles on the CPU (no denoising: Debian's
Blender has no OpenImageDenoise), a camera following the creature, tiled into one PNG."""

from __future__ import annotations

import math
import os
import tempfile

import bpy
import numpy as np
from mathutils import Vector

from . import armature as arm


def _material(name: str, color: tuple, roughness: float = 0.8) -> bpy.types.Material:
    mat = bpy.data.materials.get(name) or bpy.data.materials.new(name)
    mat.use_nodes = True
    bsdf = mat.node_tree.nodes.get("Principled BSDF")
    if bsdf is not None:
        bsdf.inputs["Base Color"].default_value = color
        bsdf.inputs["Roughness"].default_value = roughness
    return mat


def _dress_environment(armature: bpy.types.Object) -> None:
    # plain materials on the environment so it reads as stone and floor
    from .scene import creature_objects

    mine = creature_objects(armature)
    floor = _material("Scuttle Floor", (0.16, 0.15, 0.14, 1.0))
    stone = _material("Scuttle Stone", (0.30, 0.29, 0.27, 1.0))
    for obj in bpy.data.objects:
        if obj.type == "MESH" and obj not in mine and not obj.data.materials:
            obj.data.materials.append(stone if "stair" in obj.name.lower() else floor)


def world_and_sun(scene: bpy.types.Scene, sky: tuple, strength: float, sun_name: str,
                  energy: float, angle_deg: float, rotation_deg: tuple) -> None:
    """Gives scene a plain sky world (created if missing) and a sun named sun_name (added once)."""
    if scene.world is None:
        scene.world = bpy.data.worlds.new("Scuttle World")
    scene.world.use_nodes = True
    background = scene.world.node_tree.nodes.get("Background")
    if background is not None:
        background.inputs["Color"].default_value = sky
        background.inputs["Strength"].default_value = strength
    if sun_name not in bpy.data.objects:
        sun = bpy.data.lights.new(sun_name, "SUN")
        sun.energy = energy
        sun.angle = math.radians(angle_deg)
        obj = bpy.data.objects.new(sun_name, sun)
        obj.rotation_euler = tuple(math.radians(a) for a in rotation_deg)
        scene.collection.objects.link(obj)


def _lights(scene: bpy.types.Scene) -> None:
    world_and_sun(scene, (0.55, 0.62, 0.72, 1.0), 0.35, "Scuttle Sun", 2.5, 8.0, (40, -15, -35))


def _root_world(armature: bpy.types.Object) -> Vector:
    root = next(b for b in armature.pose.bones if b.parent is None)
    return armature.matrix_world @ root.head


def render_sheet(context: bpy.types.Context, armature: bpy.types.Object, frames: list[int],
                 out_path: str, width: int = 320, height: int = 180, samples: int = 16,
                 columns: int = 3, distance: float | None = None) -> str:
    """Renders frames of the armature's active take and tiles them into out_path (PNG)."""
    scene = context.scene
    _dress_environment(armature)
    _lights(scene)
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = samples
    scene.cycles.use_denoising = False
    if hasattr(scene.cycles, "use_preview_denoising"):
        scene.cycles.use_preview_denoising = False
    scene.cycles.max_bounces = 4
    scene.render.resolution_x, scene.render.resolution_y = width, height
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_mode = "RGBA"
    view = scene.view_settings
    transforms = [i.identifier for i in view.bl_rna.properties["view_transform"].enum_items]
    view.view_transform = "Filmic" if "Filmic" in transforms else view.view_transform
    looks = [i.identifier for i in view.bl_rna.properties["look"].enum_items]
    view.look = next((name for name in looks if name.endswith("Medium High Contrast")), "None")
    scene.render.use_stamp = True
    for flag in ("date", "time", "render_time", "memory", "camera", "lens", "scene", "filename",
                 "marker", "sequencer_strip", "hostname", "frame_range"):
        attr = "use_stamp_" + flag
        if hasattr(scene.render, attr):
            setattr(scene.render, attr, False)
    scene.render.use_stamp_frame = True
    scene.render.stamp_font_size = 11
    scene.render.stamp_note_text = ""

    cam_data = bpy.data.cameras.get("Scuttle Camera") or bpy.data.cameras.new("Scuttle Camera")
    cam_data.lens = 45
    cam_data.clip_start = 0.002
    camera = bpy.data.objects.get("Scuttle Camera") or bpy.data.objects.new("Scuttle Camera",
                                                                            cam_data)
    if camera.name not in scene.collection.objects:
        scene.collection.objects.link(camera)
    scene.camera = camera
    if distance is None:
        bones = armature.data.bones
        span = max((b.head_local.length for b in bones), default=0.05)
        distance = 4.0 * span * arm.uniform_scale(armature)

    tiles = []
    folder = tempfile.mkdtemp(prefix="scuttle_sheet_")
    for frame in frames:
        scene.frame_set(frame)
        target = _root_world(armature)
        offset = Vector((-0.25, -1.0, 0.45)).normalized() * distance
        camera.location = target + offset
        camera.rotation_euler = (target - camera.location).to_track_quat("-Z", "Y").to_euler()
        scene.render.filepath = os.path.join(folder, f"frame_{frame:05d}.png")
        bpy.ops.render.render(write_still=True)
        image = bpy.data.images.load(scene.render.filepath)
        pixels = np.empty(width * height * 4, dtype=np.float32)
        image.pixels.foreach_get(pixels)
        tiles.append(pixels.reshape(height, width, 4))
        bpy.data.images.remove(image)
    rows = math.ceil(len(tiles) / columns)
    sheet = np.ones((rows * height, columns * width, 4), dtype=np.float32)
    for i, tile in enumerate(tiles):
        r, c = divmod(i, columns)
        # image rows run bottom to top: the first tile goes in the top-left corner
        y0 = (rows - 1 - r) * height
        sheet[y0:y0 + height, c * width:(c + 1) * width] = tile
    out = bpy.data.images.new("Scuttle Contact Sheet", columns * width, rows * height, alpha=True)
    out.pixels.foreach_set(sheet.ravel())
    out.filepath_raw = out_path
    out.file_format = "PNG"
    out.save()
    for name in os.listdir(folder):
        os.remove(os.path.join(folder, name))
    os.rmdir(folder)
    return out_path
