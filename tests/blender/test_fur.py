"""Fur (paper §3.1-3.3): shells and fins counted from the evaluated geometry, the shell ramp, the
fins' view-dependent opacity in a render, idempotent add, clean removal, bad input, the CLI and
the comparison render's time."""

import math
import os
import time

import bpy
import numpy as np
import pytest

from conftest import error_lines, run_cli
from helpers import import_rig, snapshot


def _evaluated(obj):
    dg = bpy.context.evaluated_depsgraph_get()
    dg.update()
    return obj.evaluated_get(dg).data


def _values(mesh, name):
    attr = mesh.attributes[name]
    out = np.empty(len(attr.data), dtype=np.float64)
    attr.data.foreach_get("value", out)
    return attr.domain, out


def _positions(mesh):
    co = np.empty(len(mesh.vertices) * 3)
    mesh.vertices.foreach_get("co", co)
    return co.reshape(-1, 3)


def _skin(armature):
    return next(c for c in armature.children if c.type == "MESH")


def _leg_edges(skin):
    # edges of faces with the Legs material, from the original mesh
    legs = [i for i, m in enumerate(skin.data.materials) if m.name == "Scuttle Legs"][0]
    edges = set()
    for poly in skin.data.polygons:
        if poly.material_index == legs:
            edges.update(tuple(sorted(k)) for k in poly.edge_keys)
    return edges


def _counts(skin):
    mesh = skin.data
    return len(mesh.vertices), len(mesh.edges), len(mesh.polygons)


def _state():
    return (sorted(g.name for g in bpy.data.node_groups),
            sorted(m.name for m in bpy.data.materials))


def test_presets_and_the_shell_ramp_without_blender_data():
    from scuttle.io import fur as fur_io

    assert fur_io.names() == ["tarantula", "huntsman", "house_spider"]
    assert fur_io.shell_values(4) == [0.25, 0.5, 0.75, 1.0]
    assert fur_io.shell_values(0) == []
    assert fur_io.find("House Spider").name == "house_spider"
    for name in fur_io.names():
        assert fur_io.validate(fur_io.find(name)).name == name
    thick, sparse = fur_io.find("tarantula"), fur_io.find("huntsman")
    assert thick.shells == 8 and thick.fins and thick.fin_edges == "ALL"
    assert sparse.shells == 0 and sparse.fins and sparse.fin_edges == "LEGS"
    assert sparse.coverage < thick.coverage
    with pytest.raises(fur_io.FurError, match="unknown fur preset 'yeti'"):
        fur_io.find("yeti")
    with pytest.raises(fur_io.FurError, match="neither shells nor fins"):
        fur_io.with_overrides(sparse, fins=False)
    with pytest.raises(fur_io.FurError, match="shell_length"):
        fur_io.with_overrides(sparse, shells=3)
    assert fur_io.with_overrides(thick, shells=12).shells == 12
    assert "8 shells" in fur_io.describe(thick) and "legs" in fur_io.describe(sparse)


@pytest.fixture
def tarantula(empty):
    return import_rig("tarantula")


def test_shells_and_fins_in_the_evaluated_mesh(tarantula):
    from scuttle.io import fur as fur_io

    skin = _skin(tarantula)
    v, e, p = _counts(skin)
    assert bpy.ops.scuttle.add_fur(preset="tarantula", object=tarantula.name) == {"FINISHED"}
    preset = fur_io.find("tarantula")
    n = preset.shells
    assert n == 8
    mesh = _evaluated(skin)
    domain, shell = _values(mesh, fur_io.SHELL_ATTRIBUTE)
    assert domain == "POINT"
    # every shell layer is a whole copy of the skin: v points with value k / N
    for k, value in enumerate(fur_io.shell_values(n), start=1):
        assert value == pytest.approx(k / n)
        assert np.count_nonzero(np.isclose(shell, value)) == v, k
    # fins on every edge: one quad per edge, a root and a tip point per skin point
    _, fin = _values(mesh, fur_io.FIN_ATTRIBUTE)
    assert np.count_nonzero(fin == 1.0) == v
    assert len(mesh.vertices) == v * (1 + n) + 2 * v
    assert len(mesh.polygons) == p * (1 + n) + e
    slots = [m.name for m in mesh.materials]
    fin_slot = [i for i, name in enumerate(slots) if name.startswith("Scuttle Fur Fin")]
    shell_slot = [i for i, name in enumerate(slots) if name.startswith("Scuttle Fur Shell")]
    index = np.empty(len(mesh.polygons), dtype=np.int32)
    mesh.polygons.foreach_get("material_index", index)
    assert np.count_nonzero(index == fin_slot[0]) == e
    assert np.count_nonzero(index == shell_slot[0]) == p * n

    # the ramp: shell k sits k / N of the shell length out along the skin's smooth normal
    co = _positions(mesh)
    root = np.empty(len(mesh.vertices) * 3)
    mesh.attributes[fur_io.ROOT_ATTRIBUTE].data.foreach_get("vector", root)
    lift = np.linalg.norm(co - root.reshape(-1, 3), axis=1)
    for value in fur_io.shell_values(n):
        layer = np.isclose(shell, value)
        np.testing.assert_allclose(lift[layer], value * preset.shell_length, rtol=1e-3,
                                   atol=1e-7)
    fin_tips = fin == 1.0
    np.testing.assert_allclose(lift[fin_tips], preset.fin_length, rtol=1e-3)


def test_sparse_bristles_only_on_the_legs(empty):
    from scuttle.io import fur as fur_io

    armature = import_rig("huntsman")
    skin = _skin(armature)
    v, e, p = _counts(skin)
    legs = _leg_edges(skin)
    assert 0 < len(legs) < e
    assert bpy.ops.scuttle.add_fur(preset="huntsman", object=skin.name) == {"FINISHED"}
    mesh = _evaluated(skin)
    shell = _values(mesh, fur_io.SHELL_ATTRIBUTE)[1] if fur_io.SHELL_ATTRIBUTE in \
        mesh.attributes else np.zeros(len(mesh.vertices))
    assert not np.any(shell > 0), "the huntsman preset has no shells"
    leg_points = {i for edge in legs for i in edge}
    assert len(mesh.polygons) == p + len(legs)
    assert len(mesh.vertices) == v + 2 * len(leg_points)
    _, fin = _values(mesh, fur_io.FIN_ATTRIBUTE)
    assert np.count_nonzero(fin == 1.0) == len(leg_points)


def test_fur_follows_the_pose(tarantula):
    from scuttle.io import fur as fur_io

    skin = _skin(tarantula)
    bone = tarantula.pose.bones["L1_femur"]
    bone.rotation_mode = "XYZ"
    rest_skin = _positions(_evaluated(skin))
    bone.rotation_euler = (0.0, 0.0, math.radians(40.0))
    moved_skin = np.count_nonzero(np.linalg.norm(_positions(_evaluated(skin)) - rest_skin,
                                                 axis=1) > 1e-4)
    bone.rotation_euler = (0.0, 0.0, 0.0)
    bpy.ops.scuttle.add_fur(preset="tarantula", object=skin.name)
    assert [m.type for m in skin.modifiers] == ["ARMATURE", "NODES"]
    mesh = _evaluated(skin)
    rest = _positions(mesh)
    shell = _values(mesh, fur_io.SHELL_ATTRIBUTE)[1]
    bone.rotation_euler = (0.0, 0.0, math.radians(40.0))
    moved = np.linalg.norm(_positions(_evaluated(skin)) - rest, axis=1)
    # every shell moves with the skin under it (and a few points next to it, whose normals
    # turn with the moved faces)
    assert 0 < moved_skin < len(skin.data.vertices) // 4
    for value in fur_io.shell_values(8):
        layer = np.count_nonzero(moved[np.isclose(shell, value)] > 1e-4)
        assert moved_skin <= layer <= moved_skin + 12, (value, layer, moved_skin)
    assert moved.max() > 0.005


def test_adding_twice_does_not_stack(tarantula):
    skin = _skin(tarantula)
    bpy.ops.scuttle.add_fur(preset="tarantula", object=tarantula.name)
    first = (len(_evaluated(skin).vertices), len(skin.modifiers), _state())
    bpy.ops.scuttle.add_fur(preset="tarantula", object=tarantula.name)
    assert (len(_evaluated(skin).vertices), len(skin.modifiers), _state()) == first
    # another preset replaces the coat (8 shells and every edge -> 4 shells, legs' edges)
    bpy.ops.scuttle.add_fur(preset="house_spider", object=tarantula.name)
    assert len(skin.modifiers) == 2
    v, e, p = _counts(skin)
    legs = _leg_edges(skin)
    assert len(_evaluated(skin).polygons) == p * 5 + len(legs)


def test_remove_restores_the_mesh(tarantula):
    skin = _skin(tarantula)
    before_mods = [(m.name, m.type) for m in skin.modifiers]
    before_counts = len(_evaluated(skin).vertices)
    before = _state()
    bpy.ops.scuttle.add_fur(preset="tarantula", object=tarantula.name)
    assert len(_evaluated(skin).vertices) > before_counts
    assert bpy.ops.scuttle.remove_fur(object=tarantula.name) == {"FINISHED"}
    assert [(m.name, m.type) for m in skin.modifiers] == before_mods
    assert len(_evaluated(skin).vertices) == before_counts
    assert _state() == before
    assert "scuttle_fur" not in skin
    # removing again is harmless
    assert bpy.ops.scuttle.remove_fur(object=tarantula.name) == {"FINISHED"}


def test_remove_keeps_what_another_creature_uses(tarantula):
    other = import_rig("house_spider")
    bpy.ops.scuttle.add_fur(preset="tarantula", object=tarantula.name)
    bpy.ops.scuttle.add_fur(preset="tarantula", object=other.name)
    bpy.ops.scuttle.remove_fur(object=tarantula.name)
    assert "Scuttle Fur" in bpy.data.node_groups
    assert "Scuttle Fur Shell · tarantula" in bpy.data.materials
    assert len(_evaluated(_skin(other)).vertices) > len(_skin(other).data.vertices)


@pytest.mark.parametrize("kwargs, expect", [
    (dict(preset="mammoth"), "unknown fur preset 'mammoth'"),
    (dict(preset="tarantula", object="Nope"), "no object named 'Nope'"),
    (dict(preset="tarantula", object="Lamp"), "not a mesh or an armature"),
    (dict(preset="tarantula", object="Bare"), "has no skin mesh"),
    (dict(preset="tarantula", fin_group="nothing"), "no vertex group 'nothing'"),
])
def test_bad_input_changes_nothing(tarantula, kwargs, expect):
    lamp = bpy.data.objects.new("Lamp", bpy.data.lights.new("Lamp", "POINT"))
    bpy.context.scene.collection.objects.link(lamp)
    bare = bpy.data.objects.new("Bare", bpy.data.armatures.new("Bare"))
    bpy.context.scene.collection.objects.link(bare)
    bpy.context.view_layer.update()
    bpy.context.view_layer.objects.active = tarantula
    before, state = snapshot(), _state()
    with pytest.raises(RuntimeError) as info:
        bpy.ops.scuttle.add_fur(**kwargs)
    assert expect in str(info.value)
    assert snapshot() == before and _state() == state
    assert [m.type for m in _skin(tarantula).modifiers] == ["ARMATURE"]


def test_no_active_object(empty):
    with pytest.raises(RuntimeError, match="no active object"):
        bpy.ops.scuttle.add_fur(preset="tarantula")


def _fin_scene():
    # one quad in the XY plane; a vertex group picks its edge along y = 0 for the only fin
    mesh = bpy.data.meshes.new("Quad")
    mesh.from_pydata([(-0.5, 0, 0), (0.5, 0, 0), (0.5, 1, 0), (-0.5, 1, 0)], [], [(0, 1, 2, 3)])
    obj = bpy.data.objects.new("Quad", mesh)
    bpy.context.scene.collection.objects.link(obj)
    obj.vertex_groups.new(name="fin").add([0, 1], 1.0, "REPLACE")
    assert bpy.ops.scuttle.add_fur(preset="huntsman", object=obj.name,
                                   fin_group="fin") == {"FINISHED"}
    return obj


def test_one_fin_from_a_vertex_group(empty):
    from scuttle.io import fur as fur_io

    obj = _fin_scene()
    mesh = _evaluated(obj)
    # the quad, then the fin: its own two root points and two tips
    assert (len(mesh.vertices), len(mesh.polygons)) == (4 + 4, 1 + 1)
    _, fin = _values(mesh, fur_io.FIN_ATTRIBUTE)
    tips = _positions(mesh)[fin == 1.0]
    length = fur_io.find("huntsman").fin_length
    np.testing.assert_allclose(sorted(map(tuple, tips)), [(-0.5, 0, length), (0.5, 0, length)],
                               atol=1e-6)


def _render_alpha(scene, camera, angle_deg, folder):
    from scuttle.blender import fur

    # orthographic, level with the fin's middle, turned angle_deg from the fin's normal
    a = math.radians(angle_deg)
    centre = (0.0, 0.0, 0.5 * 0.3)
    camera.location = (centre[0] + 3 * math.sin(a), centre[1] - 3 * math.cos(a), centre[2])
    camera.rotation_euler = (math.radians(90), 0.0, a)
    pixels = fur.render_pixels(scene, os.path.join(folder, f"fin_{angle_deg}.png"))
    h, w = pixels.shape[:2]
    return float(pixels[h // 2 - 4:h // 2 + 4, w // 2 - 4:w // 2 + 4, 3].mean())


def test_fin_opacity_fades_with_the_view_angle(empty, tmp_path):
    from scuttle.blender import fur

    obj = _fin_scene()
    fur.set_input(obj, "Fin Length", 0.3)
    _, fin_mat = [fur.get_input(obj, n) for n in ("Shell Material", "Fin Material")]
    node = fin_mat.node_tree.nodes["Scuttle Fur"]
    # solid strands, so that only the view angle sets the opacity; linear fade
    node.inputs["Thickness"].default_value = 4.0
    node.inputs["Coverage"].default_value = 1.0
    node.inputs["Fade"].default_value = 1.0
    scene = bpy.context.scene
    fur._render_setup(scene, 32, 32, 16)
    cam = bpy.data.cameras.new("Cam")
    cam.type = "ORTHO"
    cam.ortho_scale = 0.2
    camera = bpy.data.objects.new("Cam", cam)
    scene.collection.objects.link(camera)
    scene.camera = camera
    facing = _render_alpha(scene, camera, 0, str(tmp_path))
    oblique = _render_alpha(scene, camera, 60, str(tmp_path))
    grazing = _render_alpha(scene, camera, 85, str(tmp_path))
    print(f"fin alpha: facing {facing:.3f}, 60 deg {oblique:.3f}, 85 deg {grazing:.3f}")
    assert facing > 0.95
    assert oblique == pytest.approx(0.5, abs=0.12)
    assert grazing < 0.15
    assert facing > oblique > grazing


def test_cli_fur_and_errors(empty, tmp_path):
    out = str(tmp_path / "fur.blend")
    result = run_cli("fur", "--rig", "huntsman", "--preset", "huntsman", "--out", out)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "scuttle: fur huntsman" in result.stdout
    bpy.ops.wm.open_mainfile(filepath=out)
    skin = bpy.data.objects["huntsman Skin"]
    assert [m.type for m in skin.modifiers] == ["ARMATURE", "NODES"]
    assert skin.modifiers[1].node_group.name == "Scuttle Fur"
    for args, expect in [(("--preset", "yeti"), "unknown fur preset 'yeti'"),
                         (("--armature", "nobody"), "no object named 'nobody'"),
                         (("--render", str(tmp_path / "x.jpg")), "must end in .png")]:
        bad = str(tmp_path / "bad.blend")
        result = run_cli("fur", "--out", bad, *args, blend=out)
        assert result.returncode == 2, result.stdout[-2000:]
        lines = error_lines(result)
        assert len(lines) == 1 and expect in lines[0], result.stderr[-2000:]
        assert not os.path.exists(bad)


def test_comparison_render_is_bounded(tarantula, tmp_path):
    from scuttle.blender import fur

    skin = _skin(tarantula)
    bpy.ops.scuttle.add_fur(preset="tarantula", object=tarantula.name)
    out = str(tmp_path / "fur.png")
    start = time.perf_counter()
    result = fur.render_comparison(bpy.context, skin, out, 160, 120, 8)
    seconds = time.perf_counter() - start
    print(f"fur comparison 2 x 160x120 x 8 samples: {seconds:.1f} s, coverage "
          f"{result['coverage'][0]:.3f} | {result['coverage'][1]:.3f}")
    assert seconds < 60.0
    assert os.path.getsize(out) > 0
    # shells add coat between the fins: the creature covers more of the frame
    assert result["coverage"][1] > result["coverage"][0] > 0.01
    assert fur.get_input(skin, "Shells") == 8


class _Layout:
    """Records what the Fur panel draws and checks every operator property and modifier input it
    names."""

    def __init__(self, calls):
        self.calls = calls
        self.use_property_split = False

    def _child(self, *args, **kwargs):
        return _Layout(self.calls)

    row = column = box = _child

    def label(self, **kwargs):
        self.calls.append(("label", kwargs.get("text")))

    def prop(self, data, name, **kwargs):
        key = name[2:-2] if name.startswith('["') else None
        assert (key in data) if key else (name in data.bl_rna.properties), name
        self.calls.append(("prop", kwargs.get("text", name)))

    def operator(self, idname, **kwargs):
        module, op = idname.split(".")
        rna = getattr(getattr(bpy.ops, module), op).get_rna_type()
        self.calls.append(("operator", idname))
        layout = self

        class Props:
            def __setattr__(self, key, value):
                assert key in rna.properties, f"{idname} has no property {key}"
                layout.calls.append(("set", key, value))

        return Props()


def test_operators_registered_and_fur_panel_draws(tarantula):
    for op in ("add_fur", "remove_fur"):
        assert getattr(bpy.ops.scuttle, op).get_rna_type().description
        assert {"REGISTER", "UNDO"} <= set(getattr(bpy.types, f"SCUTTLE_OT_{op}").bl_options)
    panel = bpy.types.SCUTTLE_PT_fur
    assert panel.bl_parent_id == "SCUTTLE_PT_main"

    class Context:
        active_object = tarantula

    assert panel.poll(Context)
    calls = []
    panel.draw(type("P", (), {"layout": _Layout(calls)})(), Context)
    assert [c[2] for c in calls if c[:2] == ("set", "preset")] == [
        "tarantula", "huntsman", "house_spider"]
    assert ("operator", "scuttle.remove_fur") not in calls
    bpy.ops.scuttle.add_fur(preset="tarantula", object=tarantula.name)
    calls = []
    panel.draw(type("P", (), {"layout": _Layout(calls)})(), Context)
    assert ("operator", "scuttle.remove_fur") in calls
    assert {"Shells", "Shell Length", "Fins", "Fin Length"} <= {c[1] for c in calls
                                                                 if c[0] == "prop"}
