"""Scuttle's operators, the public API for scripts and tests: import/export of OGRE skeletons,
bake, presets and leg detection. Each validates its input before touching the file, reports
errors with ``self.report`` and supports undo. Heavy modules are imported inside ``execute``."""

import dataclasses
import os

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty
from bpy_extras.io_utils import ExportHelper, ImportHelper

AXIS_ITEMS = [(a, a, f"File axis {a}") for a in ("+X", "+Y", "+Z", "-X", "-Y", "-Z")]


def user_preset_dir() -> str:
    """The user's own preset folder (``scripts/presets/scuttle`` in Blender's user resources)."""
    return bpy.utils.user_resource("SCRIPTS", path=os.path.join("presets", "scuttle"), create=False)


def _resolve_armature(context: bpy.types.Context, name: str):
    # the named armature object, else the active object
    if name:
        obj = bpy.data.objects.get(name)
        if obj is None:
            raise ValueError(f"no object named '{name}'")
    else:
        obj = context.active_object
        if obj is None:
            raise ValueError("no active object: select the creature's armature")
    if obj.type != "ARMATURE":
        raise ValueError(f"'{obj.name}' is a {obj.type.lower()}, not an armature")
    return obj


def has_settings(obj: bpy.types.Object) -> bool:
    """Whether obj is an armature with Scuttle settings: imported by Scuttle or with a leg
    mapping."""
    return (obj is not None and obj.type == "ARMATURE"
            and ("scuttle_rig" in obj or len(obj.scuttle.legs) > 0))


def _resolve_group(context: bpy.types.Context, names: str, name: str) -> list:
    # the armatures named (comma-separated), else the named or active one, else (when several
    # are selected) every selected armature with Scuttle settings, in name order
    if names.strip():
        return [_resolve_armature(context, n.strip()) for n in names.split(",") if n.strip()]
    if not name:
        selected = sorted((o for o in context.selected_objects if has_settings(o)),
                          key=lambda o: o.name)
        if len(selected) > 1:
            return selected
    return [_resolve_armature(context, name)]


def _fail(op: bpy.types.Operator, message: str) -> set:
    op.report({"ERROR"}, message)
    return {"CANCELLED"}


class SCUTTLE_OT_import_skeleton(bpy.types.Operator, ImportHelper):
    """Import an OGRE skeleton (.skeleton.xml) as an armature with a generated low-poly skin"""

    bl_idname = "scuttle.import_skeleton"
    bl_label = "Import OGRE Skeleton"
    bl_options = {"REGISTER", "UNDO", "PRESET"}

    filename_ext = ".xml"
    filter_glob: StringProperty(default="*.skeleton.xml;*.xml", options={"HIDDEN"})
    up_axis: EnumProperty(name="Up", items=AXIS_ITEMS, default="+Y",
                          description="The file's up axis (OGRE: +Y); it becomes Blender's +Z")
    forward_axis: EnumProperty(name="Forward", items=AXIS_ITEMS, default="-Z",
                               description="The file's forward axis (OGRE: -Z); it becomes "
                               "Blender's +Y")
    scale: FloatProperty(name="Creature Scale", default=1.0, min=1e-4, soft_min=0.1, soft_max=10,
                         description="Uniform scale of the armature object (the creature's size "
                         "relative to the rig file, in metres)")
    skin: BoolProperty(name="Skin", default=True,
                       description="Generate a low-poly skin mesh weighted to the bones")
    use_preset: BoolProperty(name="Species Preset", default=True,
                             description="Apply the preset with the rig's base name (huntsman for "
                             "huntsman.skeleton.xml) when there is one")

    def execute(self, context):
        from ..io import extension, presets
        from . import armature as arm, creature as creature_mod, skin as skin_mod
        from .properties import attributes_to_settings

        path = self.filepath
        if not os.path.isfile(path):
            return _fail(self, f"rig file {path} does not exist")
        try:
            core = extension.load()
        except extension.ExtensionMissing as exc:
            return _fail(self, str(exc))
        try:
            skeleton = core.Skeleton.load(path, up=self.up_axis, forward=self.forward_axis)
        except core.ScuttleError as exc:
            return _fail(self, str(exc))
        if skeleton.bone_count == 0:
            return _fail(self, f"{path}: the skeleton has no bones")
        species = presets.species_of_rig(path)
        preset_data = None
        if self.use_preset:
            try:
                preset_data = presets.load(presets.find(species, user_preset_dir()))
            except presets.PresetError:
                preset_data = None

        # everything read: now build the armature
        if context.active_object is not None and context.active_object.mode != "OBJECT":
            bpy.ops.object.mode_set(mode="OBJECT")
        obj = arm.create_armature(context, species, list(skeleton.names), list(skeleton.parents),
                                  skeleton.positions, skeleton.rotations, list(skeleton.ids),
                                  context.collection, up=self.up_axis, forward=self.forward_axis)
        obj.scale = (self.scale,) * 3
        obj["scuttle_rig"] = os.path.abspath(path)
        try:
            creature, reason = creature_mod.build_detected(
                core, obj, preset_data, f"preset {species}" if preset_data else "attributes")
            if reason:
                preset_data = None
                self.report({"WARNING"}, f"preset {species} not used: {reason}")
        except (creature_mod.CreatureError, core.ScuttleError) as exc:
            creature = None
            self.report({"WARNING"}, f"imported without leg mapping: {exc}")
        if creature is not None:
            attributes_to_settings(creature.data, obj.scuttle, keep_mapping=False)
            obj.scuttle.preset_name = species if preset_data else ""
            creature_mod.store_mapping(obj, creature)
            from . import compat

            leg_bones = {creature.names[b] for bones in creature.leg_bones for b in bones}
            compat.assign_bone_set(obj, "Legs", sorted(leg_bones), "THEME04")
            compat.assign_bone_set(obj, "Body", [n for n in creature.names
                                                 if n not in leg_bones], "THEME09")
        if self.skin:
            if creature is not None:
                frame = creature.model.body_frame()
                legs = creature.leg_bones
                forward, up = frame["forward"], frame["up"]
            else:
                legs, forward, up = [], (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)
            skin_mod.create_skin(context, obj, legs, forward, up)
        for other in context.selected_objects:
            other.select_set(False)
        obj.select_set(True)
        context.view_layer.objects.active = obj
        legs = f", {len(creature.leg_names)} legs ({creature.model.leg_detection})" if creature else ""
        self.report({"INFO"}, f"imported {species}: {skeleton.bone_count} bones{legs}")
        return {"FINISHED"}


class SCUTTLE_OT_export_skeleton(bpy.types.Operator, ExportHelper):
    """Export the active armature's rest pose as an OGRE skeleton (.skeleton.xml)"""

    bl_idname = "scuttle.export_skeleton"
    bl_label = "Export OGRE Skeleton"
    bl_options = {"REGISTER", "UNDO"}

    filename_ext = ".skeleton.xml"
    filter_glob: StringProperty(default="*.skeleton.xml", options={"HIDDEN"})
    armature: StringProperty(name="Armature", description="Armature object to export (empty: "
                             "the active object)")
    up_axis: EnumProperty(name="Up", items=AXIS_ITEMS, default="+Y",
                          description="The file's up axis (OGRE: +Y)")
    forward_axis: EnumProperty(name="Forward", items=AXIS_ITEMS, default="-Z",
                               description="The file's forward axis (OGRE: -Z)")

    def execute(self, context):
        from ..io import extension
        from . import armature as arm

        try:
            obj = _resolve_armature(context, self.armature)
            core = extension.load()
        except (ValueError, extension.ExtensionMissing) as exc:
            return _fail(self, str(exc))
        directory = os.path.dirname(os.path.abspath(self.filepath))
        if not os.path.isdir(directory):
            return _fail(self, f"cannot write {self.filepath}: directory {directory} does not exist")
        try:
            skeleton = arm.skeleton_from_armature(core, obj.data)
            skeleton.save(self.filepath, up=self.up_axis, forward=self.forward_axis)
        except (core.ScuttleError, ValueError) as exc:
            return _fail(self, str(exc))
        self.report({"INFO"}, f"exported {obj.name} ({skeleton.bone_count} bones) to {self.filepath}")
        return {"FINISHED"}


class SCUTTLE_OT_bake(bpy.types.Operator):
    """Bake a procedural walk onto the creature as a new take (earlier takes are kept)"""

    bl_idname = "scuttle.bake"
    bl_label = "Bake Walk"
    bl_options = {"REGISTER", "UNDO"}

    armature: StringProperty(name="Armature", description="Creature armature (empty: the active "
                             "object, or every selected armature with Scuttle settings when "
                             "several are selected)")
    armatures: StringProperty(name="Armatures", description="Comma-separated armatures baked "
                              "together in one world (they meet each other), one take each")
    preset: StringProperty(name="Preset", description="Preset name or path to bake with instead "
                           "of the armature's attributes (they are updated to it)")
    goal: StringProperty(name="Goal", description="Goal object name or X,Y,Z point, overriding "
                         "the steering settings")
    use_frame_range: BoolProperty(name="Custom Range", default=False,
                                  description="Bake frame_start..frame_end instead of the "
                                  "settings' range")
    frame_start: IntProperty(name="Start", default=1)
    frame_end: IntProperty(name="End", default=250)
    seed: IntProperty(name="Seed", default=-1, min=-1,
                      description="Seed for this bake (-1: the armature's setting)")
    report_path: StringProperty(name="Report", subtype="FILE_PATH",
                                description="Write a JSON report of the bake here (optional)")
    take: StringProperty(name="Regenerate Take", description="Action of an earlier take: bake "
                         "again with exactly its stored attributes, seed, steering and frames")

    @classmethod
    def poll(cls, context):
        return True

    def execute(self, context):
        from ..io import presets, steering
        from . import bake as bake_mod

        try:
            group = _resolve_group(context, self.armatures, self.armature)
            obj = group[0]
            options = bake_mod.BakeOptions()
            if self.take:
                if len(group) > 1:
                    raise ValueError("a take is regenerated for one armature: give --armature")
                action = bpy.data.actions.get(self.take)
                if action is None:
                    raise ValueError(f"no action named '{self.take}'")
                options = bake_mod.options_from_take(action)
            if self.preset:
                options.attributes = presets.load(presets.find(self.preset, user_preset_dir()))
                options.attributes_source = f"preset {self.preset}"
            if self.goal:
                options.steering = "GOAL"
                if steering.looks_like_vector(self.goal):
                    options.goal_point = steering.parse_vector(self.goal, "goal")
                else:
                    options.goal_object = bpy.data.objects.get(self.goal)
                    if options.goal_object is None:
                        raise ValueError(f"goal '{self.goal}' is neither an object nor an X,Y,Z "
                                         "point")
            if self.use_frame_range:
                options.frame_start, options.frame_end = self.frame_start, self.frame_end
            if self.seed >= 0:
                options.seed = self.seed
            if self.report_path:
                directory = os.path.dirname(os.path.abspath(bpy.path.abspath(self.report_path)))
                if not os.path.isdir(directory):
                    raise ValueError(f"cannot write report {self.report_path}: directory "
                                     f"{directory} does not exist")
            # every creature of a group gets the same overrides; the rest is its own settings
            group_prepared = bake_mod.prepare_group(
                context, [(a, dataclasses.replace(options)) for a in group])
        except (ValueError, presets.PresetError) as exc:
            return _fail(self, str(exc))

        label = obj.name if len(group) == 1 else f"{len(group)} creatures"
        if bpy.app.background:
            progress, finish = bake_mod.console_progress(f"Scuttle bake {label}"), None
        else:
            progress, finish = bake_mod.window_progress(context)
        try:
            sims = bake_mod.simulate_group(group_prepared, progress)
        except bake_mod.BakeError as exc:
            return _fail(self, str(exc))
        finally:
            if finish is not None:
                finish()
        actions = bake_mod.write_takes(context, group_prepared, sims)
        prepared, sim, action = group_prepared[0], sims[0], actions[0]
        if self.report_path:
            try:
                bake_mod.write_report_file(bpy.path.abspath(self.report_path), prepared, sim,
                                           action.name)
            except bake_mod.BakeError as exc:
                self.report({"WARNING"}, str(exc))
        per_frame = 1000.0 * sim.seconds / max(prepared.steps, 1)
        names = ", ".join(f"'{a.name}'" for a in actions)
        self.report({"INFO"}, f"baked {names}: {prepared.steps + 1} frames "
                              f"({per_frame:.2f} ms per frame)")
        return {"FINISHED"}


class SCUTTLE_OT_apply_preset(bpy.types.Operator):
    """Apply a species preset (attributes) to the creature"""

    bl_idname = "scuttle.apply_preset"
    bl_label = "Apply Preset"
    bl_options = {"REGISTER", "UNDO"}

    preset: StringProperty(name="Preset", description="Preset name (from presets/ or your own "
                           "folder) or path to a .json file")
    armature: StringProperty(name="Armature", description="Creature armature (empty: the active "
                             "object)")

    def execute(self, context):
        from ..io import extension, presets
        from . import creature as creature_mod
        from .properties import attributes_to_settings

        try:
            obj = _resolve_armature(context, self.armature)
            core = extension.load()
            preset = presets.find(self.preset, user_preset_dir())
            data = presets.load(preset)
            creature = creature_mod.build(core, obj, data, f"preset {preset.path}")
        except (ValueError, presets.PresetError, extension.ExtensionMissing) as exc:
            return _fail(self, str(exc))
        attributes_to_settings(creature.data, obj.scuttle)
        obj.scuttle.preset_name = preset.name
        creature_mod.store_mapping(obj, creature)
        self.report({"INFO"}, f"applied preset {preset.name} ({presets.describe(creature.data)})")
        return {"FINISHED"}


class SCUTTLE_OT_save_preset(bpy.types.Operator):
    """Save the creature's current attributes as a preset in your own preset folder"""

    bl_idname = "scuttle.save_preset"
    bl_label = "Save Preset"
    bl_options = {"REGISTER", "UNDO"}

    name: StringProperty(name="Name", description="Preset name (the file is NAME.json)")
    directory: StringProperty(name="Folder", subtype="DIR_PATH",
                              description="Folder to save into (empty: your user preset folder)")
    armature: StringProperty(name="Armature", description="Creature armature (empty: the active "
                             "object)")
    overwrite: BoolProperty(name="Overwrite", default=True)

    def invoke(self, context, event):
        obj = context.active_object
        if not self.name and obj is not None and obj.type == "ARMATURE":
            self.name = obj.scuttle.species
        return context.window_manager.invoke_props_dialog(self)

    def execute(self, context):
        from ..io import presets
        from .properties import has_attributes, settings_to_attributes

        try:
            obj = _resolve_armature(context, self.armature)
            if not has_attributes(obj.scuttle):
                raise ValueError(f"'{obj.name}' has no attributes yet: apply a preset or detect "
                                 "its legs first")
            folder = bpy.path.abspath(self.directory) if self.directory else user_preset_dir()
            path = presets.save(settings_to_attributes(obj.scuttle), self.name, folder,
                                overwrite=self.overwrite)
        except (ValueError, presets.PresetError) as exc:
            return _fail(self, str(exc))
        obj.scuttle.preset_name = self.name
        self.report({"INFO"}, f"saved preset {path}")
        return {"FINISHED"}


class SCUTTLE_OT_detect_legs(bpy.types.Operator):
    """Detect the creature's legs (naming convention, else geometry) and fill the leg mapping;
    loads the core's default attributes when the creature has none"""

    bl_idname = "scuttle.detect_legs"
    bl_label = "Detect Legs"
    bl_options = {"REGISTER", "UNDO"}

    armature: StringProperty(name="Armature", description="Creature armature (empty: the active "
                             "object)")

    def execute(self, context):
        from ..io import extension
        from . import creature as creature_mod

        try:
            obj = _resolve_armature(context, self.armature)
            core = extension.load()
            settings = obj.scuttle
            saved = settings.mapping
            settings.mapping = "AUTO"
            try:
                creature, _ = creature_mod.build_detected(core, obj)
            finally:
                settings.mapping = saved
        except (ValueError, extension.ExtensionMissing) as exc:
            return _fail(self, str(exc))
        creature_mod.store_mapping(obj, creature)
        self.report({"INFO"}, f"{len(creature.leg_names)} legs by {creature.model.leg_detection}")
        return {"FINISHED"}


class SCUTTLE_OT_use_take(bpy.types.Operator):
    """Make a take the armature's active action (the current one stays as a muted NLA track)"""

    bl_idname = "scuttle.use_take"
    bl_label = "Use Take"
    bl_options = {"REGISTER", "UNDO"}

    action: StringProperty(name="Take", description="Action name of the take")
    armature: StringProperty(name="Armature")

    def execute(self, context):
        from . import compat

        try:
            obj = _resolve_armature(context, self.armature)
        except ValueError as exc:
            return _fail(self, str(exc))
        action = bpy.data.actions.get(self.action)
        if action is None:
            return _fail(self, f"no action named '{self.action}'")
        anim = obj.animation_data or obj.animation_data_create()
        previous = anim.action
        if previous is action:
            return {"FINISHED"}
        if previous is not None and not any(s.action == previous for t in anim.nla_tracks
                                            for s in t.strips):
            compat.push_to_nla(obj, previous, previous.name, previous.frame_range[0])
        compat.assign_action(obj, action)
        return {"FINISHED"}


class SCUTTLE_OT_add_fur(bpy.types.Operator):
    """Grow fur on the creature's skin: shells and fins from a fur preset, as a geometry-nodes
    modifier after the Armature modifier (applying again resets it, it never stacks)"""

    bl_idname = "scuttle.add_fur"
    bl_label = "Add Fur"
    bl_options = {"REGISTER", "UNDO"}

    preset: StringProperty(name="Fur Preset", default="tarantula",
                           description="Fur preset: tarantula (thick coat: shells and fins), "
                           "huntsman (sparse bristles: fins on the legs), house_spider")
    object: StringProperty(name="Object", description="Skin mesh, or an armature whose skin "
                           "meshes get fur (empty: the active object)")
    fin_group: StringProperty(name="Fin Vertex Group", description="Grow fins only on edges "
                              "whose two points are in this vertex group (empty: the preset's "
                              "edges)")

    def execute(self, context):
        from . import fur

        try:
            skins = fur.resolve_skins(context, self.object)
            for skin in skins:
                preset = fur.check(skin, self.preset, self.fin_group)
        except fur.FurError as exc:
            return _fail(self, str(exc))
        from ..io import fur as fur_io

        for skin in skins:
            fur.add_fur(skin, self.preset, self.fin_group)
            if preset.fin_edges == "LEGS" and fur.leg_material(skin) is None:
                self.report({"WARNING"}, f"'{skin.name}' has no Scuttle Legs material: fins on "
                                         "every edge")
        names = ", ".join(s.name for s in skins)
        self.report({"INFO"}, f"fur {preset.name} on {names}: {fur_io.describe(preset)}")
        return {"FINISHED"}


class SCUTTLE_OT_remove_fur(bpy.types.Operator):
    """Remove Scuttle's fur from the skin (the modifier, and the node groups and materials it
    added when nothing else uses them)"""

    bl_idname = "scuttle.remove_fur"
    bl_label = "Remove Fur"
    bl_options = {"REGISTER", "UNDO"}

    object: StringProperty(name="Object", description="Skin mesh, or an armature whose skin "
                           "meshes lose their fur (empty: the active object)")

    def execute(self, context):
        from . import fur

        try:
            skins = fur.resolve_skins(context, self.object)
        except fur.FurError as exc:
            return _fail(self, str(exc))
        removed = [s.name for s in skins if fur.remove_fur(s)]
        if not removed:
            self.report({"INFO"}, f"no fur on {', '.join(s.name for s in skins)}")
        else:
            self.report({"INFO"}, f"removed fur from {', '.join(removed)}")
        return {"FINISHED"}


def menu_import(self, context):
    self.layout.operator(SCUTTLE_OT_import_skeleton.bl_idname, text="OGRE Skeleton (.skeleton.xml)")


def menu_export(self, context):
    self.layout.operator(SCUTTLE_OT_export_skeleton.bl_idname, text="OGRE Skeleton (.skeleton.xml)")


CLASSES = (SCUTTLE_OT_import_skeleton, SCUTTLE_OT_export_skeleton, SCUTTLE_OT_bake,
           SCUTTLE_OT_apply_preset, SCUTTLE_OT_save_preset, SCUTTLE_OT_detect_legs,
           SCUTTLE_OT_use_take, SCUTTLE_OT_add_fur, SCUTTLE_OT_remove_fur)


def register() -> None:
    """Registers the operators and the File menu entries."""
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.TOPBAR_MT_file_import.append(menu_import)
    bpy.types.TOPBAR_MT_file_export.append(menu_export)


def unregister() -> None:
    """Removes the menu entries and the operators."""
    bpy.types.TOPBAR_MT_file_export.remove(menu_export)
    bpy.types.TOPBAR_MT_file_import.remove(menu_import)
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
