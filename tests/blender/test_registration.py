"""The add-on registers its operators, menus, panel and properties, with tooltips and limits."""

import bpy

from scuttle.io import attributes as attrs


def test_operators_and_menus():
    for op in ("import_skeleton", "export_skeleton", "bake", "apply_preset", "save_preset",
               "detect_legs"):
        rna = getattr(bpy.ops.scuttle, op).get_rna_type()
        assert rna.description, op
        assert {"REGISTER", "UNDO"} <= set(getattr(bpy.types, f"SCUTTLE_OT_{op}").bl_options)
    names = [f.__name__ for f in bpy.types.TOPBAR_MT_file_import._dyn_ui_initialize()]
    assert "menu_import" in names
    assert "menu_export" in [f.__name__ for f in bpy.types.TOPBAR_MT_file_export._dyn_ui_initialize()]


def test_panel_in_the_sidebar():
    panel = bpy.types.SCUTTLE_PT_main
    assert (panel.bl_space_type, panel.bl_region_type, panel.bl_category) == (
        "VIEW_3D", "UI", "Scuttle")
    for sub in ("attributes", "legs", "environment", "bake"):
        assert getattr(bpy.types, f"SCUTTLE_PT_{sub}").bl_parent_id == "SCUTTLE_PT_main"


def test_attribute_properties_have_tooltips_and_soft_limits():
    from scuttle.blender.properties import ScuttleCreature, ScuttleJoint, ScuttleLeg

    rna = ScuttleCreature.bl_rna.properties
    for field in attrs.GLOBAL_FIELDS:
        prop = rna[field.prop]
        assert field.key in prop.description or len(prop.description) > 30, field.prop
        assert prop.soft_min < prop.soft_max
    leg = ScuttleLeg.bl_rna.properties
    for field in attrs.LEG_FIELDS:
        assert leg[field.prop].description.startswith(field.key)
        assert leg[field.prop].unit == "LENGTH"
    joint = ScuttleJoint.bl_rna.properties
    assert joint["limit_min"].subtype == "ANGLE" and joint["limit_min"].soft_max == 0.0
    assert rna["speed"].unit == "VELOCITY" and rna["init_elev"].unit == "LENGTH"


def test_attributes_round_trip_through_the_properties(empty, core):
    from scuttle.blender.properties import attributes_to_settings, settings_to_attributes
    from scuttle.io import presets

    for preset in presets.list_presets():
        data = presets.load(preset)
        obj = bpy.data.objects.new("holder", None)
        attributes_to_settings(data, obj.scuttle)
        back = attrs.normalized(settings_to_attributes(obj.scuttle))
        assert back == data, preset.name
        bpy.data.objects.remove(obj)


def test_presets_apply_and_save(empty, core, tmp_path):
    from helpers import import_rig

    obj = import_rig("house_spider", use_preset=False)
    assert obj.scuttle.preset_name == ""
    assert bpy.ops.scuttle.apply_preset(preset="huntsman", armature=obj.name) == {"FINISHED"}
    assert obj.scuttle.species == "huntsman"
    obj.scuttle.max_speed = 0.123
    obj.scuttle.species = "fast_house_spider"
    assert bpy.ops.scuttle.save_preset(name="fast", directory=str(tmp_path),
                                       armature=obj.name) == {"FINISHED"}
    import json

    saved = json.loads((tmp_path / "fast.json").read_text())
    assert saved["MaxSpeed"] == 0.123 and saved["species"] == "fast_house_spider"
    assert bpy.ops.scuttle.apply_preset(preset=str(tmp_path / "fast.json"),
                                        armature=obj.name) == {"FINISHED"}
    (tmp_path / "broken.json").write_text('{"species": "x", "legs": 8, "MaxSpeed": -1}')
    try:
        bpy.ops.scuttle.apply_preset(preset=str(tmp_path / "broken.json"), armature=obj.name)
        raise AssertionError("a broken preset was applied")
    except RuntimeError as exc:
        assert "broken.json:1:" in str(exc) and "MaxSpeed" in str(exc)
    assert abs(obj.scuttle.max_speed - 0.123) < 1e-6


def test_blender_finds_the_installed_addon():
    import subprocess

    from conftest import clean_env

    check = ("import bpy, sys; "
             "sys.exit(0 if hasattr(bpy.types.Object, 'scuttle') and "
             "hasattr(bpy.ops.scuttle, 'bake') else 3)")
    run = subprocess.run([bpy.app.binary_path, "-b", "--factory-startup", "--addons", "scuttle",
                          "--python-exit-code", "1", "--python-expr", check],
                         capture_output=True, text=True, env=clean_env(), timeout=120)
    assert run.returncode == 0, ("blender --addons scuttle did not load the add-on (run "
                                 "./setup_build.sh to link it):\n" + run.stderr[-2000:])
