"""Scuttle's headless entry point.

    blender -b [FILE.blend] --factory-startup --python-exit-code 1 -P addon/scuttle/cli.py -- COMMAND [options]

Commands: ``bake``, ``import-skeleton``, ``export-skeleton``, ``contact-sheet`` and ``fur``
(``--help`` after a command lists its options). On success the exit code is 0; on any error one line ``scuttle: error: ...`` naming
what was wrong goes to stderr, the exit code is 2 and no output file is written.
"""

from __future__ import annotations

import argparse
import os
import sys

EXIT_ERROR = 2


class CliError(Exception):
    """An error to print as one line before exiting non-zero."""


class _Parser(argparse.ArgumentParser):
    # argparse prints usage and exits; we want one line and our exit code
    def error(self, message):
        raise CliError(f"{self.prog}: {message}")


def _script_args(argv: list[str]) -> list[str]:
    return argv[argv.index("--") + 1:] if "--" in argv else []


def _enable_addon():
    # make this checkout's add-on importable and registered, whatever Blender has installed
    addon_root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    if sys.path[:1] != [addon_root]:
        sys.path.insert(0, addon_root)
    import addon_utils
    import bpy

    loaded = sys.modules.get("scuttle")
    if loaded is not None and not os.path.realpath(loaded.__file__).startswith(
            os.path.realpath(addon_root)):
        raise CliError(f"another add-on named scuttle is already loaded from {loaded.__file__}")
    if not hasattr(bpy.types.Object, "scuttle"):
        addon_utils.enable("scuttle", default_set=False, handle_error=_raise)
    if not hasattr(bpy.types.Object, "scuttle"):
        raise CliError(f"could not enable the add-on from {addon_root}")


def _raise(exc):
    raise CliError(f"enabling the add-on failed: {exc}")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="scuttle", description="Scuttle headless commands")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser)

    bake = sub.add_parser("bake", help="bake a walk onto a creature and save the .blend")
    bake.add_argument("--rig", action="append", help="PATH.skeleton.xml (or a rig name from "
                      "rigs/) to import first; repeat it for several creatures")
    bake.add_argument("--armature", action="append", help="name of the creature's armature in "
                      "the .blend; repeat it for several creatures (baked together, after the "
                      "--rig ones)")
    bake.add_argument("--preset", help="attributes preset: NAME (presets/ or your folder) or PATH")
    bake.add_argument("--scene", help="built-in scene when no .blend is opened: flat, stairs, "
                      "stairs_down, wall, box_room, table, pole, torus_knot, rubble, pile, glass, sand")
    bake.add_argument("--environment", help="collection whose meshes are walked on")
    bake.add_argument("--start", action="append", help="X,Y,Z near which the creature starts "
                      "standing (with several creatures: once for all or once for each, in order)")
    bake.add_argument("--heading", type=float, action="append", help="start heading in degrees "
                      "about the surface normal, counter-clockwise from world +X (per creature "
                      "like --start)")
    bake.add_argument("--goal", action="append", help="X,Y,Z point or OBJECT name to walk to "
                      "(per creature like --start)")
    bake.add_argument("--path", help="curve object to follow")
    bake.add_argument("--speed", type=float, help="speed in m/s (0: the creature's MaxSpeed)")
    bake.add_argument("--arrive-radius", type=float, help="stop within this distance of the goal")
    bake.add_argument("--frames", help="frame range A-B (default: the scene's)")
    bake.add_argument("--fps", type=float, help="frames per second (default: the scene's)")
    bake.add_argument("--seed", type=int, action="append", help="random seed (default: the "
                      "armature's, 1; per creature like --start)")
    bake.add_argument("--scale", type=float, help="creature scale (the armature's uniform scale)")
    bake.add_argument("--substeps", type=int, default=4, help="physics substeps per frame")
    bake.add_argument("--out", help="PATH.blend to save (default: the opened .blend)")
    bake.add_argument("--report", help="PATH.json: per frame and leg, state, target and contact")
    bake.add_argument("--take", help="regenerate this earlier take (action name) exactly from the "
                      "attributes, seed, steering and frames stored on it")

    imp = sub.add_parser("import-skeleton", help="import a .skeleton.xml as armature + skin")
    imp.add_argument("rig", nargs="?", help="PATH.skeleton.xml")
    imp.add_argument("--rig", dest="rig_option", help="PATH.skeleton.xml (same as the argument)")
    imp.add_argument("--scale", type=float, default=1.0, help="creature scale")
    imp.add_argument("--no-skin", action="store_true", help="do not generate a skin mesh")
    imp.add_argument("--preset", help="preset to apply (default: the rig's base name, if any)")
    imp.add_argument("--up", default="+Y", help="the file's up axis (default +Y)")
    imp.add_argument("--forward", default="-Z", help="the file's forward axis (default -Z)")
    imp.add_argument("--out", help="PATH.blend to save (default: the opened .blend)")

    exp = sub.add_parser("export-skeleton", help="export an armature as .skeleton.xml")
    exp.add_argument("--armature", help="armature object (default: the only one)")
    exp.add_argument("--rig", help="import this rig first (for conversions)")
    exp.add_argument("--up", default="+Y", help="the file's up axis (default +Y)")
    exp.add_argument("--forward", default="-Z", help="the file's forward axis (default -Z)")
    exp.add_argument("--out", required=True, help="PATH.skeleton.xml to write")

    sheet = sub.add_parser("contact-sheet", help="render frames of a take into one PNG (Cycles)")
    sheet.add_argument("--armature", help="armature object (default: the only one)")
    sheet.add_argument("--frames", help="comma-separated frames (default: six spread over the "
                       "scene's range)")
    sheet.add_argument("--size", default="320x180", help="size of one frame, WxH")
    sheet.add_argument("--samples", type=int, default=16, help="Cycles samples per frame")
    sheet.add_argument("--columns", type=int, default=3, help="frames per row")
    sheet.add_argument("--out", required=True, help="PATH.png to write")

    fur = sub.add_parser("fur", help="grow fur (shells and fins) on a creature's skin")
    fur.add_argument("--rig", help="PATH.skeleton.xml (or a rig name from rigs/) to import first")
    fur.add_argument("--armature", help="armature whose skin gets fur (default: the only one)")
    fur.add_argument("--object", help="mesh object to put fur on (instead of an armature's skin)")
    fur.add_argument("--preset", default="tarantula",
                     help="fur preset: tarantula, huntsman or house_spider (default tarantula)")
    fur.add_argument("--fin-group", default="", help="fins only on edges in this vertex group")
    fur.add_argument("--remove", action="store_true", help="remove the fur instead")
    fur.add_argument("--out", help="PATH.blend to save (default: the opened .blend)")
    fur.add_argument("--render", help="PATH.png: fins only and fins with shells side by side")
    fur.add_argument("--size", default="320x240", help="size of one render, WxH")
    fur.add_argument("--samples", type=int, default=16, help="Cycles samples")
    return parser


# helpers ---------------------------------------------------------------------------------------

def _run_operator(op, what: str, **kwargs) -> None:
    # an operator that reported an error raises RuntimeError("Error: <message>")
    try:
        result = op(**kwargs)
    except RuntimeError as exc:
        text = str(exc).strip()
        for prefix in ("Error: ", "error: "):
            if text.startswith(prefix):
                text = text[len(prefix):]
        raise CliError(text.splitlines()[0] if text else f"{what} failed") from None
    if "FINISHED" not in result:
        raise CliError(f"{what} was cancelled")


def _check_out_blend(path: str | None) -> str | None:
    import bpy

    from scuttle.blender.bake import BakeError, check_writable_blend

    target = path or bpy.data.filepath or None
    if target is None:
        return None
    try:
        check_writable_blend(target)
    except BakeError as exc:
        raise CliError(str(exc)) from None
    return os.path.abspath(target)


def _check_out_file(path: str, what: str) -> str:
    directory = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(directory):
        raise CliError(f"cannot write {what} {path}: directory {directory} does not exist")
    if os.path.isdir(path):
        raise CliError(f"cannot write {what} {path}: it is a directory")
    if os.path.exists(path) and not os.access(path, os.W_OK):
        raise CliError(f"cannot write {what} {path}: the file is not writable")
    if not os.path.exists(path) and not os.access(directory, os.W_OK):
        raise CliError(f"cannot write {what} {path}: directory {directory} is not writable")
    return os.path.abspath(path)


def _save_blend(path: str) -> None:
    import bpy

    try:
        bpy.ops.wm.save_as_mainfile(filepath=path, check_existing=False, compress=True)
    except RuntimeError as exc:
        raise CliError(f"cannot write {path}: {str(exc).strip().splitlines()[0]}") from None


def _clear_startup_scene() -> None:
    # a fresh (factory) file: drop the default cube, light and camera
    import bpy

    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)


def _build_scene(name: str):
    import bpy

    from scuttle.blender.scene import build_geometry
    from scuttle.io import scenes

    try:
        geometry = scenes.scene(name)
    except ValueError as exc:
        raise CliError(str(exc)) from None
    collection = bpy.data.collections.new("Scuttle Environment")
    bpy.context.scene.collection.children.link(collection)
    _, route = build_geometry(bpy.context, geometry, collection)
    bpy.context.scene["scuttle_scene"] = name
    return geometry, collection, route


def _import_rig(rig: str, scale: float = 1.0, skin: bool = True, up: str = "+Y",
                forward: str = "-Z"):
    import bpy

    from scuttle.io import presets

    try:
        path = presets.find_rig(rig)
    except presets.PresetError as exc:
        raise CliError(str(exc)) from None
    before = set(bpy.data.objects)
    _run_operator(bpy.ops.scuttle.import_skeleton, f"importing {path}", filepath=path,
                  scale=scale, skin=skin, up_axis=up.upper(), forward_axis=forward.upper())
    new = [o for o in bpy.data.objects if o not in before and o.type == "ARMATURE"]
    if not new:
        raise CliError(f"importing {path} made no armature")
    return new[0]


def _find_armature(name: str | None):
    import bpy

    if name:
        obj = bpy.data.objects.get(name)
        if obj is None:
            raise CliError(f"no object named '{name}' (armatures: "
                           f"{', '.join(o.name for o in bpy.data.objects if o.type == 'ARMATURE') or 'none'})")
        if obj.type != "ARMATURE":
            raise CliError(f"object '{name}' is a {obj.type.lower()}, not an armature")
        return obj
    found = [o for o in bpy.data.objects if o.type == "ARMATURE"]
    if len(found) != 1:
        raise CliError(f"{'no armature' if not found else 'several armatures'} in the file: "
                       "give --armature NAME or --rig PATH")
    return found[0]


def _check_axis(text: str, option: str) -> str:
    value = text.upper()
    if value in ("X", "Y", "Z"):
        value = "+" + value
    if value not in ("+X", "+Y", "+Z", "-X", "-Y", "-Z"):
        raise CliError(f"{option} '{text}' is not an axis (+X, -Y, ...)")
    return value


# commands --------------------------------------------------------------------------------------

def _per_creature(values: list | None, count: int, option: str) -> list:
    # a repeatable option: absent, once for every creature, or once for each in order
    if not values:
        return [None] * count
    if len(values) == 1:
        return values * count
    if len(values) != count:
        raise CliError(f"{option} is given {len(values)} times for {count} creatures: give it "
                       "once for all or once for each")
    return list(values)


def cmd_bake(args) -> int:
    import bpy

    from scuttle.blender import bake as bake_mod
    from scuttle.io import presets, steering

    # validate everything that needs no scene first
    out = _check_out_blend(args.out)
    report = _check_out_file(args.report, "report") if args.report else None
    frames = None
    if args.frames is not None:
        try:
            frames = steering.parse_frames(args.frames)
        except ValueError as exc:
            raise CliError(str(exc)) from None
    if args.fps is not None and not args.fps > 0:
        raise CliError(f"--fps must be > 0, got {args.fps}")
    if args.scale is not None and not args.scale > 0:
        raise CliError(f"--scale must be > 0, got {args.scale}")
    for seed in args.seed or []:
        if seed < 0:
            raise CliError(f"--seed must be >= 0, got {seed}")
    if args.speed is not None and not args.speed >= 0:
        raise CliError(f"--speed must be >= 0, got {args.speed}")
    starts = []
    for text in args.start or []:
        try:
            starts.append(steering.parse_vector(text, "--start"))
        except ValueError as exc:
            raise CliError(str(exc)) from None
    attributes = None
    if args.preset:
        from scuttle.blender.operators import user_preset_dir
        try:
            attributes = presets.load(presets.find(args.preset, user_preset_dir()))
        except presets.PresetError as exc:
            raise CliError(str(exc)) from None
    if args.take:
        return _bake_take(args, out, report)
    if args.goal and args.path:
        raise CliError("give either --goal or --path, not both")
    if args.scene and bpy.data.filepath:
        raise CliError(f"--scene builds a scene in an empty file, but {bpy.data.filepath} is open")
    if not args.scene and not bpy.data.filepath:
        raise CliError("nothing to walk on: open a .blend or give --scene NAME (flat, stairs, ...)")
    rigs, names = args.rig or [], args.armature or []
    count = max(1, len(rigs) + len(names))
    starts = _per_creature(starts, count, "--start")
    headings = _per_creature(args.heading, count, "--heading")
    goals = _per_creature(args.goal, count, "--goal")
    seeds = _per_creature(args.seed, count, "--seed")
    if count > 1 and args.scene and None in starts:
        raise CliError("several creatures in a built-in scene need a --start each")

    # the scene and the creatures
    geometry = route = None
    collection = None
    if args.scene:
        _clear_startup_scene()
        geometry, collection, route = _build_scene(args.scene)
    if args.environment:
        collection = bpy.data.collections.get(args.environment)
        if collection is None:
            raise CliError(f"no collection named '{args.environment}'")
    armatures = [_import_rig(rig, scale=args.scale or 1.0) for rig in rigs]
    if names or not rigs:
        for name in names or [None]:
            armature = _find_armature(name)
            if armature in armatures:
                raise CliError(f"armature '{armature.name}' is given twice")
            if args.scale is not None:
                armature.scale = (args.scale,) * 3
            armatures.append(armature)
        bpy.context.view_layer.update()
    if args.fps is not None:
        scene = bpy.context.scene
        if float(args.fps).is_integer():
            scene.render.fps, scene.render.fps_base = int(args.fps), 1.0
        else:
            scene.render.fps, scene.render.fps_base = round(args.fps), round(args.fps) / args.fps

    group = []
    for index, armature in enumerate(armatures):
        options = bake_mod.BakeOptions(attributes=attributes,
                                       attributes_source=f"preset {args.preset}" if args.preset
                                       else "", environment=collection, start=starts[index],
                                       heading=headings[index], seed=seeds[index], fps=args.fps,
                                       speed=args.speed, arrive_radius=args.arrive_radius,
                                       substeps=args.substeps)
        if frames is not None:
            options.frame_start, options.frame_end = frames
        goal = goals[index]
        if args.path:
            curve = bpy.data.objects.get(args.path)
            if curve is None or curve.type != "CURVE":
                raise CliError(f"--path '{args.path}' is not a curve object in the file")
            options.steering, options.path = "PATH", curve
        elif goal:
            options.steering = "GOAL"
            if steering.looks_like_vector(goal):
                try:
                    options.goal_point = steering.parse_vector(goal, "--goal")
                except ValueError as exc:
                    raise CliError(str(exc)) from None
            else:
                options.goal_object = bpy.data.objects.get(goal)
                if options.goal_object is None:
                    raise CliError(f"--goal '{goal}' is neither an object in the file nor an "
                                   "X,Y,Z point")
        elif args.speed is not None or headings[index] is not None:
            options.steering = "VELOCITY"
        elif route is not None:
            options.steering, options.path = "PATH", route
        elif geometry is not None:
            options.steering, options.goal_point = "GOAL", geometry.goal
        if geometry is not None and starts[index] is None and not rigs:
            options.start = geometry.start
            if headings[index] is None:
                options.heading = geometry.heading
        group.append((armature, options))

    try:
        prepared = bake_mod.prepare_group(bpy.context, group)
        label = armatures[0].name if len(armatures) == 1 else f"{len(armatures)} creatures"
        progress = bake_mod.console_progress(f"scuttle: baking {label}")
        sims = bake_mod.simulate_group(prepared, progress)
        actions = bake_mod.write_takes(bpy.context, prepared, sims)
    except bake_mod.BakeError as exc:
        raise CliError(str(exc)) from None
    bpy.context.scene.frame_start = prepared[0].frame_start
    bpy.context.scene.frame_end = prepared[0].frame_end
    bpy.context.scene.frame_set(prepared[0].frame_start)
    if out is not None:
        _save_blend(out)
    if report is not None:
        try:
            bake_mod.write_report_file(report, prepared[0], sims[0], actions[0].name)
        except bake_mod.BakeError as exc:
            raise CliError(str(exc)) from None
    per_frame = 1000.0 * sims[0].seconds / max(prepared[0].steps, 1)
    where = f" -> {out}" if out else " (not saved: no --out and no .blend opened)"
    baked = ", ".join(f"'{a.name}'" for a in actions)
    print(f"scuttle: baked {baked}: frames {prepared[0].frame_start}-{prepared[0].frame_end}, "
          f"{per_frame:.3f} ms per frame{where}", flush=True)
    return 0


def _bake_take(args, out, report) -> int:
    # regenerate a take: everything comes from the action, only outputs from the command line
    import bpy

    from scuttle.blender import bake as bake_mod

    others = [o for o in ("rig", "preset", "scene", "environment", "start", "heading", "goal",
                          "path", "speed", "arrive_radius", "frames", "fps", "seed", "scale")
              if getattr(args, o) is not None]
    if others:
        raise CliError(f"--take regenerates a take as it was; drop --{others[0].replace('_', '-')}")
    action = bpy.data.actions.get(args.take)
    if action is None:
        raise CliError(f"no action named '{args.take}' in the file")
    if args.armature and len(args.armature) > 1:
        raise CliError("--take regenerates one creature's take: give one --armature")
    armature = _find_armature(args.armature[0] if args.armature else
                              action.get("scuttle_armature"))
    try:
        options = bake_mod.options_from_take(action)
        prepared = bake_mod.prepare(bpy.context, armature, options)
        sim = bake_mod.simulate(prepared, bake_mod.console_progress(f"scuttle: baking {armature.name}"))
        new = bake_mod.write_take(bpy.context, prepared, sim)
    except bake_mod.BakeError as exc:
        raise CliError(str(exc)) from None
    if out is not None:
        _save_blend(out)
    if report is not None:
        try:
            bake_mod.write_report_file(report, prepared, sim, new.name)
        except bake_mod.BakeError as exc:
            raise CliError(str(exc)) from None
    print(f"scuttle: regenerated '{action.name}' as '{new.name}'" + (f" -> {out}" if out else ""),
          flush=True)
    return 0


def cmd_import(args) -> int:
    import bpy

    rig = args.rig or args.rig_option
    if not rig:
        raise CliError("import-skeleton: give the rig file (PATH.skeleton.xml)")
    out = _check_out_blend(args.out)
    up = _check_axis(args.up, "--up")
    forward = _check_axis(args.forward, "--forward")
    if not args.scale > 0:
        raise CliError(f"--scale must be > 0, got {args.scale}")
    if not bpy.data.filepath:
        _clear_startup_scene()
    armature = _import_rig(rig, scale=args.scale, skin=not args.no_skin, up=up, forward=forward)
    if args.preset:
        _run_operator(bpy.ops.scuttle.apply_preset, f"applying preset {args.preset}",
                      preset=args.preset, armature=armature.name)
    if out is not None:
        _save_blend(out)
    print(f"scuttle: imported {armature.name} ({len(armature.data.bones)} bones)"
          + (f" -> {out}" if out else ""), flush=True)
    return 0


def cmd_export(args) -> int:
    import bpy

    out = _check_out_file(args.out, "skeleton")
    up = _check_axis(args.up, "--up")
    forward = _check_axis(args.forward, "--forward")
    if args.rig:
        if not bpy.data.filepath:
            _clear_startup_scene()
        armature = _import_rig(args.rig, skin=False, up=up, forward=forward)
    else:
        armature = _find_armature(args.armature)
    _run_operator(bpy.ops.scuttle.export_skeleton, f"exporting {armature.name}", filepath=out,
                  armature=armature.name, up_axis=up, forward_axis=forward)
    print(f"scuttle: exported {armature.name} -> {out}", flush=True)
    return 0


def cmd_sheet(args) -> int:
    import bpy

    from scuttle.blender.contact_sheet import render_sheet

    out = _check_out_file(args.out, "image")
    if not out.endswith(".png"):
        raise CliError(f"contact sheet {args.out} must end in .png")
    try:
        width, height = (int(v) for v in args.size.lower().split("x"))
    except ValueError:
        raise CliError(f"--size '{args.size}' is not WxH") from None
    if width < 16 or height < 16 or args.samples < 1 or args.columns < 1:
        raise CliError("--size must be at least 16x16, --samples and --columns at least 1")
    armature = _find_armature(args.armature)
    scene = bpy.context.scene
    if args.frames:
        try:
            frames = [int(f) for f in args.frames.split(",")]
        except ValueError:
            raise CliError(f"--frames '{args.frames}' is not a list of frame numbers") from None
    else:
        import numpy as np

        frames = [round(v) for v in np.linspace(scene.frame_start, scene.frame_end, 6)]
    render_sheet(bpy.context, armature, frames, out, width, height, args.samples, args.columns)
    print(f"scuttle: contact sheet of frames {', '.join(map(str, frames))} -> {out}", flush=True)
    return 0


def cmd_fur(args) -> int:
    import bpy

    from scuttle.io import fur as fur_io

    # validate everything that needs no scene first
    try:
        preset = fur_io.validate(fur_io.find(args.preset))
    except fur_io.FurError as exc:
        raise CliError(str(exc)) from None
    out = _check_out_blend(args.out)
    render = None
    if args.render:
        render = _check_out_file(args.render, "image")
        if not render.endswith(".png"):
            raise CliError(f"fur render {args.render} must end in .png")
        try:
            width, height = (int(v) for v in args.size.lower().split("x"))
        except ValueError:
            raise CliError(f"--size '{args.size}' is not WxH") from None
        if width < 16 or height < 16 or args.samples < 1:
            raise CliError("--size must be at least 16x16 and --samples at least 1")
    given = [o for o in ("rig", "armature", "object") if getattr(args, o)]
    if len(given) > 1:
        raise CliError(f"give one of --rig, --armature or --object, not --{given[0]} and "
                       f"--{given[1]}")
    if not args.rig and not bpy.data.filepath:
        raise CliError("nothing to put fur on: open a .blend or give --rig")
    if args.object:
        target = bpy.data.objects.get(args.object)
        if target is None:
            raise CliError(f"no object named '{args.object}'")
    elif args.rig:
        if not bpy.data.filepath:
            _clear_startup_scene()
        target = _import_rig(args.rig)
    else:
        target = _find_armature(args.armature)
    if args.remove:
        _run_operator(bpy.ops.scuttle.remove_fur, f"removing fur from {target.name}",
                      object=target.name)
    else:
        _run_operator(bpy.ops.scuttle.add_fur, f"adding fur to {target.name}",
                      preset=preset.name, object=target.name, fin_group=args.fin_group)
    if out is not None:
        _save_blend(out)
    what = ("removed fur from" if args.remove
            else f"fur {preset.name} ({fur_io.describe(preset)}) on")
    print(f"scuttle: {what} {target.name}" + (f" -> {out}" if out else ""), flush=True)
    if render is not None and not args.remove:
        from scuttle.blender import fur as fur_mod

        skins = fur_mod.resolve_skins(bpy.context, target.name)
        result = fur_mod.render_comparison(bpy.context, skins[0], render, width, height,
                                           args.samples)
        print(f"scuttle: fur render (fins only | fins and shells) -> {render}: "
              f"{result['seconds'][0]:.1f} s + {result['seconds'][1]:.1f} s, coverage "
              f"{result['coverage'][0]:.3f} | {result['coverage'][1]:.3f}", flush=True)
    return 0


def main(argv: list[str]) -> int:
    """Runs one command; returns the process exit code."""
    parser = _parser()
    try:
        args = parser.parse_args(_script_args(argv))
        if args.command is None:
            raise CliError("give a command: bake, import-skeleton, export-skeleton, "
                           "contact-sheet or fur")
        _enable_addon()
        return {"bake": cmd_bake, "import-skeleton": cmd_import, "export-skeleton": cmd_export,
                "contact-sheet": cmd_sheet, "fur": cmd_fur}[args.command](args)
    except CliError as exc:
        print(f"scuttle: error: {exc}", file=sys.stderr, flush=True)
        return EXIT_ERROR
    except Exception as exc:  # an internal error: still one line (the traceback on request)
        if os.environ.get("SCUTTLE_DEBUG"):
            import traceback

            traceback.print_exc()
        print(f"scuttle: error: internal error: {type(exc).__name__}: {exc}", file=sys.stderr,
              flush=True)
        return EXIT_ERROR


if __name__ == "__main__":
    code = main(sys.argv)
    if code:
        sys.exit(code)
