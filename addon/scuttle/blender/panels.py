"""The sidebar panel View3D > Sidebar > Scuttle and the preset menu."""

from __future__ import annotations

import bpy

from ..io import attributes as attrs


def _creature(context):
    obj = context.active_object
    return obj if obj is not None and obj.type == "ARMATURE" else None


class SCUTTLE_MT_presets(bpy.types.Menu):
    """Species presets from presets/ and your own folder"""

    bl_idname = "SCUTTLE_MT_presets"
    bl_label = "Presets"

    def draw(self, context):
        from ..io import presets
        from .operators import user_preset_dir

        layout = self.layout
        found = presets.list_presets(user_preset_dir())
        if not found:
            layout.label(text="No presets found")
        for preset in found:
            op = layout.operator("scuttle.apply_preset", text=f"{preset.name}  ({preset.source})")
            op.preset = preset.path


class SCUTTLE_UL_legs(bpy.types.UIList):
    """Legs with their coxa bones."""

    bl_idname = "SCUTTLE_UL_legs"

    def draw_item(self, context, layout, data, item, icon, active_data, active_propname, index):
        row = layout.row(align=True)
        row.label(text=item.name)
        row.prop_search(item, "bone", context.active_object.data, "bones", text="")


class _ScuttlePanel:
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Scuttle"


class _CreaturePanel(_ScuttlePanel):
    """A sub-panel shown only while a creature (an armature) is selected."""

    @classmethod
    def poll(cls, context):
        return _creature(context) is not None


class SCUTTLE_PT_main(_ScuttlePanel, bpy.types.Panel):
    bl_idname = "SCUTTLE_PT_main"
    bl_label = "Scuttle"

    def draw(self, context):
        layout = self.layout
        obj = _creature(context)
        row = layout.row(align=True)
        row.operator("scuttle.import_skeleton", text="Import Rig", icon="IMPORT")
        row.operator("scuttle.export_skeleton", text="Export", icon="EXPORT")
        if obj is None:
            layout.label(text="Select a creature armature", icon="INFO")
            return
        settings = obj.scuttle
        row = layout.row(align=True)
        row.menu(SCUTTLE_MT_presets.bl_idname, text=settings.preset_name or "Apply Preset",
                 icon="PRESET")
        row.operator("scuttle.save_preset", text="", icon="ADD")
        col = layout.column()
        col.scale_y = 1.4
        col.operator("scuttle.bake", text="Bake Walk", icon="RENDER_ANIMATION")


class SCUTTLE_PT_attributes(_CreaturePanel, bpy.types.Panel):
    bl_idname = "SCUTTLE_PT_attributes"
    bl_label = "Attributes"
    bl_parent_id = "SCUTTLE_PT_main"


    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        settings = _creature(context).scuttle
        if settings.leg_count not in attrs.LEG_COUNTS:
            layout.label(text="No attributes yet", icon="INFO")
            layout.operator("scuttle.detect_legs", text="Detect Legs && Load Defaults")
            return
        layout.prop(settings, "species")
        layout.prop(settings, "gait")
        for field in attrs.GLOBAL_FIELDS:
            layout.prop(settings, field.prop)


class SCUTTLE_PT_legs(_CreaturePanel, bpy.types.Panel):
    bl_idname = "SCUTTLE_PT_legs"
    bl_label = "Legs"
    bl_parent_id = "SCUTTLE_PT_main"
    bl_options = {"DEFAULT_CLOSED"}


    def draw(self, context):
        layout = self.layout
        settings = _creature(context).scuttle
        row = layout.row(align=True)
        row.prop(settings, "mapping", expand=True)
        row.operator("scuttle.detect_legs", text="", icon="VIEWZOOM")
        if settings.detection:
            layout.label(text=f"Detected by {settings.detection}")
        col = layout.column(align=True)
        col.use_property_split = True
        col.prop(settings, "forward_axis")
        col.prop(settings, "up_axis")
        if not len(settings.legs):
            return
        layout.template_list(SCUTTLE_UL_legs.bl_idname, "", settings, "legs", settings,
                             "active_leg", rows=4)
        if settings.active_leg < len(settings.legs):
            leg = settings.legs[settings.active_leg]
            box = layout.box()
            box.use_property_split = True
            box.label(text=f"Leg {leg.name}")
            for field in attrs.LEG_FIELDS:
                box.prop(leg, field.prop)
            box.prop(leg, "show_joints", icon="TRIA_DOWN" if leg.show_joints else "TRIA_RIGHT")
            if leg.show_joints:
                for joint in leg.joints:
                    sub = box.column(align=True)
                    sub.label(text=joint.segment)
                    sub.prop(joint, "axis")
                    sub.prop(joint, "limit_min")
                    sub.prop(joint, "limit_max")
                    sub.prop(joint, "stiffness")


class SCUTTLE_PT_environment(_CreaturePanel, bpy.types.Panel):
    bl_idname = "SCUTTLE_PT_environment"
    bl_label = "Environment & Steering"
    bl_parent_id = "SCUTTLE_PT_main"


    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        settings = _creature(context).scuttle
        layout.prop(settings, "environment", text="Walk On")
        if settings.environment is None:
            layout.label(text="All visible meshes but the creature", icon="INFO")
        layout.separator()
        layout.prop(settings, "steering")
        if settings.steering == "GOAL":
            layout.prop(settings, "goal_object")
            if settings.goal_object is None:
                layout.prop(settings, "goal_point")
        elif settings.steering == "PATH":
            layout.prop(settings, "path")
        if settings.steering in ("GOAL", "PATH", "VELOCITY"):
            layout.prop(settings, "speed")
        if settings.steering in ("GOAL", "PATH"):
            layout.prop(settings, "arrive_radius")
        layout.prop(settings, "use_heading")
        if settings.use_heading:
            layout.prop(settings, "heading")


class SCUTTLE_PT_bake(_CreaturePanel, bpy.types.Panel):
    bl_idname = "SCUTTLE_PT_bake"
    bl_label = "Frames, Seed & Takes"
    bl_parent_id = "SCUTTLE_PT_main"


    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        obj = _creature(context)
        settings = obj.scuttle
        layout.prop(settings, "use_scene_range")
        col = layout.column(align=True)
        if settings.use_scene_range:
            col.prop(context.scene, "frame_start", text="Start")
            col.prop(context.scene, "frame_end", text="End")
        else:
            col.prop(settings, "frame_start")
            col.prop(settings, "frame_end")
        layout.prop(settings, "seed")
        active = obj.animation_data.action if obj.animation_data else None
        found = [a for a in bpy.data.actions if a.get("scuttle_armature") == obj.name]
        if found:
            layout.label(text="Takes")
            col = layout.column(align=True)
            for action in sorted(found, key=lambda a: int(a.get("scuttle_take", 0))):
                row = col.row(align=True)
                icon = "RADIOBUT_ON" if action == active else "RADIOBUT_OFF"
                op = row.operator("scuttle.use_take", text=action.name, icon=icon)
                op.action = action.name
                op = row.operator("scuttle.bake", text="", icon="FILE_REFRESH")
                op.take = action.name


class SCUTTLE_PT_fur(_CreaturePanel, bpy.types.Panel):
    bl_idname = "SCUTTLE_PT_fur"
    bl_label = "Fur"
    bl_parent_id = "SCUTTLE_PT_main"
    bl_options = {"DEFAULT_CLOSED"}


    def draw(self, context):
        from ..io import fur as fur_io
        from . import compat, fur

        layout = self.layout
        obj = _creature(context)
        skins = [c for c in obj.children if c.type == "MESH"]
        if not skins:
            layout.label(text="No skin mesh to grow fur on", icon="INFO")
            return
        row = layout.row(align=True)
        for name in fur_io.names():
            op = row.operator("scuttle.add_fur", text=fur_io.PRESETS[name].label)
            op.preset = name
            op.object = obj.name
        for skin in skins:
            mod = fur.fur_modifier(skin)
            if mod is None:
                continue
            box = layout.box()
            row = box.row()
            row.label(text=f"{skin.name}: {skin.get(fur.TAG, 'fur')}", icon="MOD_PARTICLES")
            op = row.operator("scuttle.remove_fur", text="", icon="X")
            op.object = skin.name
            col = box.column(align=True)
            col.use_property_split = True
            keys = compat.modifier_input_keys(mod.node_group)
            for name in ("Shells", "Shell Length", "Fins", "Fin Length", "Legs Only"):
                col.prop(mod, f'["{keys[name]}"]', text=name)


CLASSES = (SCUTTLE_MT_presets, SCUTTLE_UL_legs, SCUTTLE_PT_main, SCUTTLE_PT_attributes,
           SCUTTLE_PT_legs, SCUTTLE_PT_environment, SCUTTLE_PT_bake, SCUTTLE_PT_fur)


def register() -> None:
    """Registers the panel, its sub-panels, the leg list and the preset menu."""
    for cls in CLASSES:
        bpy.utils.register_class(cls)


def unregister() -> None:
    """Unregisters them."""
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
