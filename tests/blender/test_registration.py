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

    # registered, with the heavy modules (the extension, numpy users) not imported yet
    check = ("import bpy, sys; "
             "heavy = [m for m in ('scuttle._scuttle', 'scuttle.blender.bake', "
             "'scuttle.blender.keyframes', 'scuttle.io.scenes') if m in sys.modules]; "
             "print('heavy modules at registration:', heavy); "
             "sys.exit(0 if hasattr(bpy.types.Object, 'scuttle') and "
             "hasattr(bpy.ops.scuttle, 'bake') and not heavy else 3)")
    run = subprocess.run([bpy.app.binary_path, "-b", "--factory-startup", "--addons", "scuttle",
                          "--python-exit-code", "1", "--python-expr", check],
                         capture_output=True, text=True, env=clean_env(), timeout=120)
    assert run.returncode == 0, ("blender --addons scuttle did not load the add-on (run "
                                 "./setup_build.sh to link it):\n" + run.stderr[-2000:])


class _Layout:
    """Stands in for UILayout in background mode: checks every property, operator and menu the
    panels name, so a typo fails here instead of in the sidebar."""

    def __init__(self, calls):
        self.calls = calls
        self.use_property_split = False
        self.scale_y = 1.0

    def _child(self, *args, **kwargs):
        return _Layout(self.calls)

    row = column = box = split = _child

    def label(self, **kwargs):
        self.calls.append(("label", kwargs.get("text")))

    def separator(self, **kwargs):
        pass

    def prop(self, data, name, **kwargs):
        assert name in data.bl_rna.properties, f"{type(data).__name__} has no property {name}"
        self.calls.append(("prop", name))

    def prop_search(self, data, name, search_data, search_name, **kwargs):
        assert name in data.bl_rna.properties and search_name in search_data.bl_rna.properties

    def operator(self, idname, **kwargs):
        module, op = idname.split(".")
        rna = getattr(getattr(bpy.ops, module), op).get_rna_type()
        self.calls.append(("operator", idname))
        return _OpProps(rna)

    def menu(self, idname, **kwargs):
        assert hasattr(bpy.types, idname), idname

    def template_list(self, listtype, list_id, data, prop, active_data, active_prop, **kwargs):
        assert hasattr(bpy.types, listtype)
        assert prop in data.bl_rna.properties and active_prop in active_data.bl_rna.properties


class _OpProps:
    def __init__(self, rna):
        object.__setattr__(self, "_rna", rna)

    def __setattr__(self, key, value):
        assert key in self._rna.properties, f"{self._rna.identifier} has no property {key}"


def test_panels_draw_for_a_creature(empty, core):
    from helpers import bake, build_scene, import_rig

    _, collection = build_scene("flat")
    obj = import_rig("huntsman")
    obj.scuttle.environment = collection
    bake(obj, (1, 20), goal="0.2,0,0")
    obj.scuttle.legs[0].show_joints = True

    class Context:
        active_object = obj
        scene = bpy.context.scene

    for steering in ("GOAL", "PATH", "VELOCITY", "IDLE"):
        obj.scuttle.steering = steering
        calls = []
        for name in ("main", "attributes", "legs", "environment", "bake"):
            cls = getattr(bpy.types, f"SCUTTLE_PT_{name}")
            if hasattr(cls, "poll"):
                assert cls.poll(Context)
            cls.draw(type("P", (), {"layout": _Layout(calls)})(), Context)
        drawn = {c[1] for c in calls if c[0] == "prop"}
        assert {"max_speed", "init_elev", "gait", "seed", "steering", "environment"} <= drawn
        assert ("operator", "scuttle.bake") in calls
        assert any(c == ("operator", "scuttle.use_take") for c in calls)
    calls = []
    bpy.types.SCUTTLE_MT_presets.draw(type("M", (), {"layout": _Layout(calls)})(), Context)
    assert calls.count(("operator", "scuttle.apply_preset")) >= 4
    obj.scuttle.legs.clear()
    obj.scuttle.leg_count = 0
    calls = []
    bpy.types.SCUTTLE_PT_attributes.draw(type("P", (), {"layout": _Layout(calls)})(), Context)
    assert ("operator", "scuttle.detect_legs") in calls


def test_zip_installs_into_another_blender(tmp_path):
    """The packaged zip, installed into a fresh user folder of another Blender session, registers
    and finds its bundled presets and rigs."""
    import subprocess

    from conftest import ADDON, clean_env

    zip_path = str(tmp_path / "scuttle.zip")
    packer = subprocess.run(["python3", f"{ADDON}/scuttle/io/package.py", zip_path],
                            capture_output=True, text=True, env=clean_env(), timeout=120)
    assert packer.returncode == 0, packer.stderr
    env = clean_env()
    env["BLENDER_USER_SCRIPTS"] = str(tmp_path / "scripts")
    script = (
        "import bpy, sys, addon_utils\n"
        f"bpy.ops.preferences.addon_install(filepath={zip_path!r})\n"
        "addon_utils.enable('scuttle', default_set=True)\n"
        "from scuttle.io import presets\n"
        "names = [p.name for p in presets.list_presets()]\n"
        "src = {p.source for p in presets.list_presets()}\n"
        "ok = hasattr(bpy.ops.scuttle, 'bake') and 'huntsman' in names and src == {'bundled'}\n"
        "ok = ok and presets.find_rig('huntsman').endswith('huntsman.skeleton.xml')\n"
        "ok = ok and bpy.ops.scuttle.import_skeleton(filepath=presets.find_rig('huntsman')) == {'FINISHED'}\n"
        "sys.exit(0 if ok else 4)\n")
    run = subprocess.run([bpy.app.binary_path, "-b", "--factory-startup", "--python-exit-code",
                          "1", "--python-expr", script], capture_output=True, text=True,
                         env=env, timeout=180, cwd=str(tmp_path))
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
