"""Scenario suite (issue 4, "Climb anything"): every species on every climbing scene at creature
scales 1 and 10, each metric its own check, measured from the baked keyframes as Blender
evaluates them (frame_set + pose bone matrices; the surface from the environment's triangles),
never from the core's report.

A cell is species × scene × scale. At scale 10 the scene's geometry, start and goal are scaled
by 10 about the origin and the armature's scale (the creature scale the bake passes to the core)
is 10. The creature starts at the scene's start and heading and walks to the scene's goal, on
the far surface (along the scene's route with path steering where it has one: the torus knot).
Every cell is baked once (seed 3, 60 fps) and measured once; its seven checks
then read the cached measurement. Test ids are ``species-scene-scale-metric``, e.g.
``huntsman-wall-1-slip``. Metrics (io/metrics.py, ``scenario_checks``):

- goal: the body root comes within the arrive radius (2 cm × scale) + 3 rest heights of the goal
  at some frame of the take (the root rides a rest height above the surface the goal is on);
- slip: planted feet drift along the surface by less than 1 % of their leg's length;
- depth: no leg point (4 per segment and the foot) and no body point (every non-leg bone's head
  and tail) is inside the geometry by more than 1 % of the leg length;
- surface: the body root never gets farther than 3 rest heights from the nearest surface (rest
  height: the preset's initElev × scale);
- upright: the angle between the body's up axis and the normal of the surface point nearest to
  the body root, averaged over each stretch between transitions (a frame where the normal of the
  face the root is over turns by more than 45°; over an edge or a corner, the last face's counts)
  after 0.5 s × √scale of settling, is under 30° on the worst stretch;
- planted: at least half the feet are planted at every frame;
- rotation: no bone turns by more than 30° between two frames (every bone relative to its
  parent, the root relative to the armature).

Take length: the route (|Δx| + |Δy| + |Δz| from start to goal, the length of the scene's route
on the torus knot) at the preset's MaxSpeed, × 2 + 2 s, at most 40 s, all × √scale because the core
scales times by √scale (docs/architecture.md, "Scale"). MaxSpeed is a top speed: the creatures
cruise at 60-75 % of it, and at the pace their strides allow where a swing would otherwise span
fewer than three frames; the slow species (MaxSpeed 0.1 m/s) need 20-30 s for the longer routes,
hence the 40 s bound.

Matrix: the full one, 4 species × 9 scenes × 2 scales = 72 cells (504 checks); a cell bakes and
measures in 1-3 s, so the suite takes a few minutes. ``-k`` selects part of it (the cells of the
selected checks are the only ones baked).

Checks the core does not meet yet are in OPEN (marked ``open``: run and reported, not gating).
After every run the suite writes out/scenarios.md and out/scenarios.json. To regenerate the table,
update OPEN from the run and paste the table into README.md, in one command,
``./setup_build.sh scenarios``, which builds and then runs:

    SCUTTLE_SCENARIO_UPDATE=1 blender -b --factory-startup \\
        --python-exit-code 1 -P tests/blender/run.py -- -k test_scenarios

(or ``python3 tests/blender/scenario_table.py out/scenarios.json --update`` from a run's JSON).
``SCUTTLE_SCENARIO_SEED`` bakes every cell with another seed (default 3, the seed OPEN and the
README's table are for), to tell a change's effect from one seed's luck; do not update with it.
"""

from __future__ import annotations

import hashlib
import math
import os
import subprocess
import time

import bpy
import numpy as np
import pytest

import scenario_table
from conftest import ROOT, _enable_addon
from helpers import bake, build_scene, import_rig, measure_scenario

SPECIES = ("huntsman", "tarantula", "house_spider", "cockroach")
SCENES = ("flat", "stairs", "stairs_down", "wall", "box_room", "table", "pole", "torus_knot",
          "rubble")
SCALES = (1, 10)
UPDATE = os.environ.get("SCUTTLE_SCENARIO_UPDATE", "") not in ("", "0")

FPS = 60
SEED = int(os.environ.get("SCUTTLE_SCENARIO_SEED", "3"))
ARRIVE = 0.02            # metres at scale 1, times the scale
GOAL_TOLERANCE = 3.0     # rest heights
SETTLE_SECONDS = 0.5     # at scale 1, times √scale
MAX_SECONDS = 40.0       # at scale 1, times √scale
OUT = os.path.join(ROOT, "out")

# The open acceptance checks: cells × metrics the core does not meet yet, decided from a run
# (SCUTTLE_SCENARIO_UPDATE=1 rewrites this block). They run and are reported, and do not gate.
# --- open checks: begin (written by scenario_table.py --update) ---
OPEN = {
    "cockroach-rubble-1-depth",
    "cockroach-rubble-1-goal",
    "cockroach-rubble-1-upright",
    "cockroach-rubble-10-depth",
    "cockroach-rubble-10-goal",
    "cockroach-stairs-1-depth",
    "cockroach-stairs-1-goal",
    "cockroach-stairs-1-planted",
    "cockroach-stairs-1-upright",
    "cockroach-stairs-10-depth",
    "cockroach-stairs-10-goal",
    "cockroach-stairs-10-upright",
    "cockroach-stairs_down-1-depth",
    "cockroach-stairs_down-1-goal",
    "cockroach-stairs_down-1-slip",
    "cockroach-stairs_down-1-upright",
    "cockroach-stairs_down-10-depth",
    "cockroach-stairs_down-10-goal",
    "cockroach-stairs_down-10-upright",
    "cockroach-table-10-depth",
    "cockroach-torus_knot-1-depth",
    "house_spider-rubble-1-depth",
    "house_spider-rubble-1-goal",
    "house_spider-rubble-1-slip",
    "house_spider-rubble-1-upright",
    "house_spider-rubble-10-depth",
    "house_spider-rubble-10-goal",
    "house_spider-rubble-10-rotation",
    "house_spider-rubble-10-slip",
    "house_spider-rubble-10-upright",
    "house_spider-stairs-1-rotation",
    "house_spider-stairs-10-slip",
    "house_spider-stairs_down-1-depth",
    "house_spider-stairs_down-1-slip",
    "huntsman-pole-1-goal",
    "huntsman-pole-1-upright",
    "huntsman-pole-10-goal",
    "huntsman-pole-10-slip",
    "huntsman-rubble-1-depth",
    "huntsman-rubble-1-goal",
    "huntsman-rubble-1-slip",
    "huntsman-rubble-1-surface",
    "huntsman-rubble-1-upright",
    "huntsman-rubble-10-depth",
    "huntsman-rubble-10-goal",
    "huntsman-stairs-1-goal",
    "huntsman-torus_knot-1-goal",
    "huntsman-torus_knot-1-slip",
    "huntsman-torus_knot-10-goal",
    "huntsman-torus_knot-10-rotation",
    "tarantula-pole-1-goal",
    "tarantula-pole-1-upright",
    "tarantula-pole-10-goal",
    "tarantula-pole-10-upright",
    "tarantula-rubble-1-depth",
    "tarantula-rubble-1-goal",
    "tarantula-rubble-1-slip",
    "tarantula-rubble-1-upright",
    "tarantula-rubble-10-depth",
    "tarantula-rubble-10-goal",
    "tarantula-rubble-10-slip",
    "tarantula-rubble-10-upright",
    "tarantula-stairs-1-goal",
    "tarantula-stairs-1-upright",
    "tarantula-stairs-10-goal",
    "tarantula-stairs-10-upright",
    "tarantula-stairs_down-1-depth",
    "tarantula-stairs_down-1-goal",
    "tarantula-stairs_down-1-upright",
    "tarantula-stairs_down-10-goal",
}
# --- open checks: end ---


def cells() -> list[tuple[str, str, int]]:
    """Every cell, scale by scale, species by species."""
    return [(species, scene, scale) for scale in SCALES for species in SPECIES for scene in SCENES]


def _params():
    params = []
    for species, scene, scale in cells():
        for metric in scenario_table.METRICS:
            test_id = f"{species}-{scene}-{scale}-{metric}"
            marks = [pytest.mark.open] if test_id in OPEN else []
            params.append(pytest.param((species, scene, scale), metric, id=test_id, marks=marks))
    return params


def route_length(geometry, scale: float) -> float:
    """Length of the way from the scene's start to its goal over the surfaces (the scene scaled
    by scale): along its route where it has one, else |Δx| + |Δy| + |Δz|."""
    if geometry.route is not None:
        return float(np.linalg.norm(np.diff(geometry.route, axis=0), axis=1).sum())
    start, goal = np.asarray(geometry.start), np.asarray(geometry.goal)
    return float(np.abs(goal - start).sum())


def take_seconds(route: float, max_speed: float, scale: float) -> float:
    """Seconds of take for a route at creature scale ``scale`` (see the module docstring): the
    core's speeds scale by √scale, so the time at scale 1 is route / scale / MaxSpeed."""
    unit_seconds = route / scale / max_speed
    return min(2.0 * unit_seconds + 2.0, MAX_SECONDS) * math.sqrt(scale)


def build_id() -> str:
    """A hash of everything a measurement depends on: the extension, the add-on, presets, rigs
    and the suite's own code; rows of an earlier run are kept in the table only if it matches."""
    h = hashlib.sha1()
    folders = [(os.path.join(ROOT, "addon", "scuttle"), (".py", ".so")),
               (os.path.join(ROOT, "presets"), (".json",)),
               (os.path.join(ROOT, "rigs"), (".xml",))]
    files = []
    for folder, exts in folders:
        for base, _, names in os.walk(folder):
            files += [os.path.join(base, n) for n in names if n.endswith(exts)]
    here = os.path.dirname(os.path.abspath(__file__))
    files += [os.path.join(here, n) for n in ("helpers.py", "test_scenarios.py",
                                              "scenario_table.py")]
    for path in sorted(files):
        h.update(os.path.relpath(path, ROOT).encode())
        with open(path, "rb") as f:
            data = f.read()
        if path.endswith("test_scenarios.py"):
            # the open marks decide what gates, not what is measured
            a = data.index(scenario_table.OPEN_BEGIN.encode())
            b = data.index(scenario_table.OPEN_END.encode())
            data = data[:a] + data[b:]
        h.update(data)
    return h.hexdigest()[:16]


def _git_head() -> str:
    try:
        return subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"],
                              capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "?"


def measure_cell(species: str, scene: str, scale: int) -> dict:
    """Bakes one cell and returns its row: settings, timings and every check."""
    from scuttle.io import metrics

    began = time.perf_counter()
    bpy.ops.wm.read_homefile(use_empty=True)
    _enable_addon()
    geometry, collection = build_scene(scene, scale=float(scale))
    armature = import_rig(species, scale=float(scale), skin=False)
    armature.location = geometry.start
    assert armature.scuttle.preset_name == species, "the import applied the species' preset"
    route = route_length(geometry, float(scale))
    seconds = take_seconds(route, armature.scuttle.max_speed, scale)
    frames = (1, 1 + int(round(seconds * FPS)))
    arrive = ARRIVE * scale
    steer = dict(environment=collection, arrive_radius=arrive, use_heading=True,
                 heading=math.radians(geometry.heading), speed=0.0)
    if geometry.route is not None:
        bake(armature, frames, seed=SEED, fps=FPS, steering="PATH",
             path=bpy.data.objects[f"{geometry.name} route"], **steer)
    else:
        bake(armature, frames, seed=SEED, goal=",".join(f"{v:.9g}" for v in geometry.goal),
             fps=FPS, steering="GOAL", **steer)
    baked = time.perf_counter()
    samples = measure_scenario(armature, range(frames[0], frames[1] + 1))
    rest_height = armature.scuttle.init_elev * scale
    checks = metrics.scenario_checks(samples, geometry.goal, arrive, GOAL_TOLERANCE * rest_height,
                                     rest_height, FPS, SETTLE_SECONDS * math.sqrt(scale))
    done = time.perf_counter()
    bpy.ops.wm.read_homefile(use_empty=True)
    _enable_addon()
    return {"species": species, "scene": scene, "scale": scale, "frames": frames[1] - frames[0] + 1,
            "seconds": (frames[1] - frames[0]) / FPS, "route_m": route,
            "legs": int(len(samples["leg_lengths"])), "rest_height_m": rest_height,
            "arrive_radius_m": arrive, "bake_s": round(baked - began, 2),
            "measure_s": round(done - baked, 2),
            "checks": {k: v.as_dict() for k, v in checks.items()}}


def _order(row: dict) -> tuple:
    return (SCALES.index(row["scale"]), SPECIES.index(row["species"]), SCENES.index(row["scene"]))


@pytest.fixture(scope="module")
def scenarios(request):
    """Measures cells on first use and keeps their rows; at the end writes out/scenarios.md and
    out/scenarios.json (with the rows of an earlier run of the same build for cells this run did
    not measure, e.g. the other half of an open / not open split), and with
    SCUTTLE_SCENARIO_UPDATE=1 also updates OPEN and README's table."""
    from scuttle.io import extension

    try:
        extension.load()
    except extension.ExtensionMissing as exc:
        pytest.fail(str(exc))
    rows: dict = {}
    began = time.perf_counter()

    failed: dict = {}

    def get(cell):
        # a cell that cannot be baked fails each of its checks with the same error, once baked
        if cell in failed:
            raise failed[cell]
        if cell not in rows:
            try:
                rows[cell] = measure_cell(*cell)
            except Exception as exc:
                failed[cell] = exc
                raise
        return rows[cell]

    yield get
    if not rows:
        return
    ident = build_id()
    merged = {(r["species"], r["scene"], r["scale"]): r for r in rows.values()}
    previous = os.path.join(OUT, "scenarios.json")
    if os.path.isfile(previous):
        import json

        with open(previous, encoding="utf-8") as f:
            old = json.load(f)
        if old.get("meta", {}).get("build") == ident:
            for r in old["rows"]:
                merged.setdefault((r["species"], r["scene"], r["scale"]), r)
    ordered = sorted(merged.values(), key=_order)
    elapsed = time.perf_counter() - began
    meta = {"build": ident, "git": _git_head(), "fps": FPS, "seed": SEED,
            "run_seconds": round(elapsed, 1),
            "summary": f"Baked keyframes measured in Blender {bpy.app.version_string}, commit "
                       f"{_git_head()}, {len(ordered)} cells, seed {SEED}, {FPS} fps."}
    open_ids = scenario_table.update_open(ordered) if UPDATE else OPEN
    md_path, _ = scenario_table.write(ordered, meta, open_ids, OUT)
    text = scenario_table.markdown(ordered, open_ids)
    if UPDATE:
        scenario_table.update_readme(text)
    report = request.config.pluginmanager.get_plugin("terminalreporter")
    capture = request.config.pluginmanager.get_plugin("capturemanager")
    if report is not None and capture is not None:
        with capture.global_and_fixture_disabled():
            report.write_line("")
            report.write_line(f"== scenario suite: {len(rows)} cells measured in {elapsed:.0f} s;"
                              f" table in {md_path}")
            report.write(text)


@pytest.mark.parametrize("cell, metric", _params())
def test_scenario(scenarios, cell, metric):
    row = scenarios(cell)
    check = row["checks"][metric]
    assert check["passed"], (
        f"{'-'.join(map(str, cell))}: {metric} = {check['value']:.4g} {check['unit']} "
        f"(threshold {check['threshold']:.4g}): {check['detail']}")


def _inside_stairs(p):
    from scuttle.io import scenes

    return p[:, 2] < scenes.stairs_height(p[:, 0], p[:, 1], x0=0.25)


def _inside_box_room(p):
    room = (np.abs(p[:, 0]) < 0.5) & (np.abs(p[:, 1]) < 0.5) & (p[:, 2] > 0) & (p[:, 2] < 0.5)
    return ~room


def _inside_wall(p):
    return (p[:, 2] < 0) | ((p[:, 0] > 0.35) & (p[:, 0] < 0.45) & (p[:, 2] < 0.5))


def _inside_table(p):
    return (p[:, 2] < 0) | ((np.abs(p[:, 0]) < 0.3) & (np.abs(p[:, 1]) < 0.3) & (p[:, 2] < 0.3))


@pytest.mark.parametrize("scene, inside, lo, hi", [
    ("stairs", _inside_stairs, (0.0, -0.7, -0.05), (1.6, 0.7, 0.6)),
    ("box_room", _inside_box_room, (-0.6, -0.6, -0.1), (0.6, 0.6, 0.6)),
    ("wall", _inside_wall, (-0.2, -0.3, -0.05), (0.6, 0.3, 0.6)),
    ("table", _inside_table, (-0.4, -0.4, -0.05), (0.4, 0.4, 0.4)),
])
def test_depth_sign_matches_the_scene_solids(scene, inside, lo, hi):
    """The measurement's inside test against the scenes' solids worked out by hand: random
    points, points right above every step edge, and points just inside a wall's foot."""
    from helpers import SolidSurface
    from scuttle.io import scenes

    rng = np.random.default_rng(7)
    points = rng.uniform(lo, hi, (4000, 3))
    if scene == "stairs":
        edges = 0.25 + 0.12 * np.arange(10)
        above = np.column_stack([np.repeat(edges, 20), rng.uniform(-0.5, 0.5, 200),
                                 np.repeat(0.05 * np.arange(1, 11), 20) + rng.uniform(0.001, 0.03, 200)])
        points = np.vstack([points, above])
    if scene == "wall":
        foot = np.column_stack([rng.uniform(0.351, 0.449, 200), rng.uniform(-0.3, 0.3, 200),
                                rng.uniform(0.0002, 0.003, 200)])
        points = np.vstack([points, foot])
    distance, _ = SolidSurface(scenes.scene(scene).meshes).query(points)
    # Blender's tree finds nearest points to about 10 micrometres (single precision)
    clear = np.abs(distance) > 1e-4
    wrong = clear & ((distance < 0) != inside(points))
    assert not wrong.any(), f"{scene}: wrong side for {points[wrong][:3]}"


def _walk(frames=120, legs=6):
    # a made-up take that meets every metric: feet planted in two alternating tripods, the body
    # gliding at 5 mm over flat ground toward a goal 0.1 m ahead
    t = np.arange(frames)
    swing = (t[:, None] // 20 + np.arange(legs)[None, :]) % 2 == 1
    feet = np.zeros((frames, legs, 3))
    feet[..., 0] = np.arange(legs) * 0.01
    heights = np.where(swing, 0.004, 0.0)
    root = np.column_stack([t / (frames - 1) * 0.1, np.zeros(frames), np.full(frames, 0.005)])
    rotations = np.tile(np.eye(3), (frames, 3, 1, 1))
    return {
        "feet": feet, "foot_heights": heights, "foot_normals": np.tile([0.0, 0.0, 1.0],
                                                                       (frames, legs, 1)),
        "leg_depths": np.zeros((frames, legs, 5)), "body_depths": np.zeros((frames, 2)),
        "root": root, "root_up": np.tile([0.0, 0.0, 1.0], (frames, 1)),
        "root_distance": root[:, 2].copy(), "root_normal": np.tile([0.0, 0.0, 1.0], (frames, 1)),
        "rotations": rotations, "bone_names": ["root", "a", "b"],
        "leg_lengths": np.full(legs, 0.04),
    }


def _checks(samples):
    from scuttle.io import metrics

    return metrics.scenario_checks(samples, (0.1, 0.0, 0.0), 0.02, 0.015, 0.005, 60.0, 0.5)


def test_scenario_metrics_pass_a_clean_walk_and_fail_each_fault():
    """Each metric passes the made-up clean take and fails a take with just its own fault."""
    assert all(c.passed for c in _checks(_walk()).values())
    faults = {}
    s = _walk()
    s["root"][:, 0] *= 0.5
    faults["goal"] = s
    s = _walk()
    s["feet"][42:56, 0, 0] += np.linspace(0, 0.001, 14)      # 1 mm drift in one stance
    s["feet"][56:60, 0, 0] += 0.001
    faults["slip"] = s
    s = _walk()
    s["body_depths"][50, 1] = 0.0005                        # 0.5 mm inside, 1.25 % of a leg
    faults["depth"] = s
    s = _walk()
    s["root_distance"][60] = 0.016                          # 3.2 rest heights away
    faults["surface"] = s
    s = _walk()
    s["root_normal"][60:] = [1.0, 0.0, 0.0]                 # onto a wall, the body never turns
    faults["upright"] = s
    s = _walk()
    s["foot_heights"][70, :4] = 0.004                       # four of six feet up at once
    faults["planted"] = s
    s = _walk()
    c, d = math.cos(math.radians(31)), math.sin(math.radians(31))
    s["rotations"][80:, 2] = [[c, -d, 0.0], [d, c, 0.0], [0.0, 0.0, 1.0]]
    faults["rotation"] = s
    for metric, samples in faults.items():
        failed = {m for m, c in _checks(samples).items() if not c.passed}
        assert failed == {metric}, f"{metric} fault: failing {sorted(failed)}"


def test_upright_transitions_over_an_edge_do_not_hang_on_rounding():
    """Over a 90 degree edge the nearest surface's normal is the mean of the two faces', 45
    degrees from each: whether the turns onto and off it pass the 45 degree transition threshold
    must not depend on the last bit of that normal. Transitions follow the faces the body is
    over, so the take is cut once, where the body reaches the riser's face."""
    from scuttle.io import metrics

    frames = 200
    normals = np.tile([0.0, 0.0, 1.0], (frames, 1))
    on_face = np.ones(frames, dtype=bool)
    normals[90:97] = [math.sqrt(0.5), 0.0, math.sqrt(0.5)]     # over the edge
    on_face[90:97] = False
    normals[97:] = [1.0, 0.0, 0.0]                              # down the riser
    # the body's up follows 10 frames late, as it turns over the edge
    up = np.roll(normals, 10, axis=0)
    up[:10] = normals[0]
    results = []
    for nudge in (-1e-7, 0.0, 1e-7):
        n = normals.copy()
        n[90:97, 0] += nudge
        results.append(metrics.up_alignment(up, n, 30, on_face=on_face))
    assert all(r["transitions"] == [97] for r in results), [r["transitions"] for r in results]
    assert max(r["worst"] for r in results) - min(r["worst"] for r in results) < 1e-4
