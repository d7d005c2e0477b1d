"""The scenario suite's bpy-free tools (scenario_table.compare, probe.summary and
probe.compare_seeds) on made-up rows."""

import importlib.util
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _load(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "tests" / "blender" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


table = _load("scenario_table")
probe = _load("probe")


def _row(species, scene, scale, failing=(), slip=0.5, depth=0.2):
    checks = {}
    for metric in table.METRICS:
        value = {"slip": slip, "depth": depth}.get(metric, 1.0)
        checks[metric] = {"value": value, "threshold": 1.0, "passed": metric not in failing,
                          "unit": "%", "detail": ""}
    return {"species": species, "scene": scene, "scale": scale, "checks": checks}


def test_compare_lists_each_flipped_check_and_counts_failing_checks():
    before = [_row("huntsman", "wall", 1, failing=("goal",)), _row("tarantula", "pole", 10),
              _row("cockroach", "flat", 1)]
    after = [_row("huntsman", "wall", 1, failing=("slip", "depth")), _row("tarantula", "pole", 10),
             _row("house_spider", "flat", 1, failing=("goal",))]
    lines = table.compare(before, after)
    assert lines[:-1] == [
        "huntsman-wall-1-goal: FAIL -> pass (1 -> 1 %)",
        "huntsman-wall-1-slip: pass -> FAIL (0.5 -> 0.5 %)",
        "huntsman-wall-1-depth: pass -> FAIL (0.2 -> 0.2 %)",
    ]
    # only the cells both runs measured count
    assert lines[-1] == "2 cells in both: failing checks 1 -> 2"


def test_summary_counts_goals_clean_cells_and_caps_each_cells_slip():
    rows = [_row("huntsman", "wall", 1), _row("tarantula", "pole", 1, failing=("goal",)),
            _row("cockroach", "stairs", 1, failing=("slip", "rotation"), slip=80.0, depth=3.0)]
    assert probe.summary(rows) == ("cells 3: failing checks 3, goals 2, clean 1, slip 51, "
                                   "depth 3, rotation failures 1")


def test_seed_path_puts_the_seed_before_the_extension_of_a_several_seed_run():
    assert probe.seed_path("out/base.json", 5, [5]) == "out/base.json"
    assert probe.seed_path("out/base.json", 5, [3, 5]) == "out/base.5.json"


def test_compare_seeds_sums_the_seeds_and_lists_net_changes_and_goals():
    before = {3: [_row("huntsman", "wall", 1, failing=("goal",)), _row("cockroach", "flat", 1)],
              5: [_row("huntsman", "wall", 1), _row("cockroach", "flat", 1, failing=("slip",))]}
    after = {3: [_row("huntsman", "wall", 1), _row("cockroach", "flat", 1, failing=("depth",))],
             5: [_row("huntsman", "wall", 1, failing=("goal", "slip")),
                 _row("cockroach", "flat", 1, failing=("slip", "depth"))],
             # a seed only one run measured counts for nothing
             7: [_row("huntsman", "wall", 1, failing=("goal",))]}
    lines = probe.compare_seeds(before, after)
    assert lines[0] == ("seeds 3, 5, 4 cells: failing checks 2 -> 5, goals 3 -> 3, clean 2 -> 1, "
                        "slip 2 -> 2, depth 1 -> 1, rotation failures 0 -> 0")
    assert lines[1] == ("failing per metric: goal 1 -> 1, slip 1 -> 2, depth 0 -> 2, "
                        "surface 0 -> 0, upright 0 -> 0, planted 0 -> 0, rotation 0 -> 0")
    assert lines[2] == "net change per cell: huntsman-wall-1 +1, cockroach-flat-1 +2"
    assert lines[3] == ("goals: huntsman-wall-1 seed 3: reached (1 -> 1 m); "
                        "huntsman-wall-1 seed 5: missed (1 -> 1 m)")
