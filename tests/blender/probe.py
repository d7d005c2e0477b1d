"""Developer's probe for the scenario suite: bakes cells outside pytest and prints what a change
did, for comparing a change against the code before it at several seeds. Runs inside Blender:

    blender -b --factory-startup --python-exit-code 1 -P tests/blender/probe.py -- COMMAND ...

Commands:

- ``cells [--seed N[,N...]] [--jobs J] [--out FILE] [CELL ...]``: bakes the cells (all 72 by
  default; a cell is ``species-scene-scale``), J Blender processes at once (default 2), and prints
  one line per cell (each check's value, ``!`` where it fails) and a summary line: failing checks,
  goals reached, clean cells (no failing check), summed slip and depth (each cell's capped at 50 %
  of a leg) and cells failing the rotation check. ``--out`` writes the rows as JSON, in the format
  of out/scenarios.json, for ``scenario_table.py --compare``. With several seeds, each seed's
  cells are baked in turn, FILE gets the seed before its extension (``base.json`` becomes
  ``base.3.json``, ``base.5.json``, ...) and a last line sums the seeds' summaries.
- ``compare BEFORE AFTER [--seed N[,N...]]``: what a change did over several seeds, from two
  runs of ``cells --out`` (the files named as ``cells`` names them; needs no Blender, also runs
  as ``python3 tests/blender/probe.py compare ...``): both runs' summaries summed over the seeds,
  the failing checks per metric, each cell's net change in failing checks over the seeds, and
  the goals reached in one run and missed in the other, per seed.
- ``path CELL [--seed N] [--every K]``: every K frames (default 30) the body root, its up axis, the
  normal of the surface nearest it and the angle between them, and every foot's height over the
  surfaces (cm); then the cell's checks with their details.
- ``slip CELL [--seed N]``: per leg, the contact run (frames) with the worst drift of a planted
  foot, as the slip check measures it, and the core's leg states over that run (the frames the
  foot was in stance, swinging or searching while the keyframes show it on the surface).

The seed is the bake's (``SCUTTLE_SCENARIO_SEED`` of the suite, default 3). The rows are measured
exactly as the suite measures them (test_scenarios.measure_cell).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "addon"))
sys.path.insert(0, HERE)

CAP = 50.0  # % of a leg: one cell's slip or depth counts at most this much in the sums


def _measure(cell: str, seed: int, keep_samples: bool = False):
    """Bakes and measures one cell with the suite's own code; with keep_samples also returns the
    sampled take (helpers.measure_scenario's dictionary)."""
    os.environ["SCUTTLE_SCENARIO_SEED"] = str(seed)
    import test_scenarios as suite

    suite.SEED = seed
    species, scene, scale = cell.rsplit("-", 2)
    got = {}
    measure = suite.measure_scenario

    def grab(*args, **kwargs):
        got["samples"] = measure(*args, **kwargs)
        return got["samples"]

    suite.measure_scenario = grab
    try:
        row = suite.measure_cell(species, scene, int(scale))
    finally:
        suite.measure_scenario = measure
    return (row, got["samples"]) if keep_samples else row


def _line(row: dict) -> str:
    import scenario_table

    checks = row["checks"]
    parts = [f"{m}={checks[m]['value']:.4g}{'' if checks[m]['passed'] else '!'}"
             for m in scenario_table.METRICS]
    return f"{scenario_table.cell_id(row)} " + " ".join(parts)


def totals(rows: list[dict]) -> dict:
    """The summary's numbers for a set of rows: cells, failing checks, goals reached, clean cells,
    summed slip and depth (each cell's capped at CAP) and rotation failures."""
    out = dict(cells=len(rows), failing=0, goals=0, clean=0, slip=0.0, depth=0.0, rotation=0)
    for row in rows:
        checks = row["checks"]
        fails = sum(not c["passed"] for c in checks.values())
        out["failing"] += fails
        out["clean"] += fails == 0
        out["goals"] += checks["goal"]["passed"]
        out["rotation"] += not checks["rotation"]["passed"]
        out["slip"] += min(checks["slip"]["value"], CAP)
        out["depth"] += min(checks["depth"]["value"], CAP)
    return out


def describe(label: str, t: dict) -> str:
    """A summary line: label, then the numbers of totals (or of totals summed over seeds)."""
    return (f"{label}: failing checks {t['failing']}, goals {t['goals']}, clean {t['clean']}, "
            f"slip {t['slip']:.0f}, depth {t['depth']:.0f}, rotation failures {t['rotation']}")


def summary(rows: list[dict]) -> str:
    """The summary line of a set of rows (see the module docstring)."""
    return describe(f"cells {len(rows)}", totals(rows))


def seed_path(path: str, seed: int, seeds: list[int]) -> str:
    """The file of one seed's rows: path itself for a single seed, else with the seed before its
    extension (base.json -> base.3.json)."""
    if len(seeds) == 1:
        return path
    stem, ext = os.path.splitext(path)
    return f"{stem}.{seed}{ext}"


def compare_seeds(before: dict[int, list[dict]], after: dict[int, list[dict]]) -> list[str]:
    """The lines of ``compare`` for two runs, each a dictionary of seed -> rows, over the seeds
    and cells both measured (see the module docstring)."""
    import scenario_table

    seeds = [s for s in before if s in after]
    old, new, both = {}, {}, {}
    for seed in seeds:
        a = {scenario_table.cell_id(r): r for r in before[seed]}
        b = {scenario_table.cell_id(r): r for r in after[seed]}
        both[seed] = [c for c in a if c in b]
        old[seed], new[seed] = a, b
    t_old = [totals([old[s][c] for c in both[s]]) for s in seeds]
    t_new = [totals([new[s][c] for c in both[s]]) for s in seeds]

    def pair(key: str) -> str:
        return f"{sum(t[key] for t in t_old):.0f} -> {sum(t[key] for t in t_new):.0f}"

    lines = [f"seeds {', '.join(map(str, seeds))}, {sum(len(both[s]) for s in seeds)} cells: "
             f"failing checks {pair('failing')}, goals {pair('goals')}, clean {pair('clean')}, "
             f"slip {pair('slip')}, depth {pair('depth')}, "
             f"rotation failures {pair('rotation')}"]
    per_metric, net, goals = [], {}, []
    for metric in scenario_table.METRICS:
        x = sum(not old[s][c]["checks"][metric]["passed"] for s in seeds for c in both[s])
        y = sum(not new[s][c]["checks"][metric]["passed"] for s in seeds for c in both[s])
        per_metric.append(f"{metric} {x} -> {y}")
    lines.append("failing per metric: " + ", ".join(per_metric))
    for seed in seeds:
        for cell in both[seed]:
            a, b = old[seed][cell]["checks"], new[seed][cell]["checks"]
            change = totals([new[seed][cell]])["failing"] - totals([old[seed][cell]])["failing"]
            net[cell] = net.get(cell, 0) + change
            if a["goal"]["passed"] != b["goal"]["passed"]:
                verdict = "reached" if b["goal"]["passed"] else "missed"
                goals.append(f"{cell} seed {seed}: {verdict} "
                             f"({a['goal']['value']:.3g} -> {b['goal']['value']:.3g} m)")
    moved = sorted((change, cell) for cell, change in net.items() if change)
    lines.append("net change per cell: " +
                 (", ".join(f"{cell} {change:+d}" for change, cell in moved) or "none"))
    lines.append("goals: " + ("; ".join(goals) or "no change"))
    return lines


def _all_cells() -> list[str]:
    import test_scenarios as suite

    return [f"{s}-{sc}-{k}" for s, sc, k in suite.cells()]


def cells_command(args) -> int:
    seeds = args.seed
    if len(seeds) > 1:
        # each seed in turn, as a run of its own; then the seeds' summaries summed
        runs = []
        for seed in seeds:
            out = seed_path(args.out, seed, seeds) if args.out else None
            rows = _cells_run(args, seed, out)
            if rows is None:
                return 1
            runs.append(totals(rows))
        print(describe(f"seeds {', '.join(map(str, seeds))}",
                       {k: sum(r[k] for r in runs) for k in runs[0]}))
        return 0
    return 0 if _cells_run(args, seeds[0], args.out) is not None else 1


def _cells_run(args, seed: int, out_path: str | None) -> list[dict] | None:
    """Bakes and prints the wanted cells with one seed (see cells_command); the rows, or None when
    a Blender process failed."""
    wanted = args.cells or _all_cells()
    if args.part:
        k, n = (int(v) for v in args.part.split("/"))
        wanted = wanted[k::n]
        rows = []
        for cell in wanted:
            rows.append(_measure(cell, seed))
            print(_line(rows[-1]), flush=True)
        with open(out_path, "w", encoding="utf-8") as f:
            json.dump({"rows": rows}, f)
        return rows
    # the cells shared out among Blender processes, each writing its rows to a file
    jobs = max(1, min(args.jobs, len(wanted)))
    children, outs = [], []
    with tempfile.TemporaryDirectory(prefix="scuttle_probe_") as tmp:
        for k in range(jobs):
            out = os.path.join(tmp, f"part{k}.json")
            outs.append(out)
            cmd = [bpy_binary(), "-b", "--factory-startup", "--python-exit-code", "1", "-P",
                   os.path.abspath(__file__), "--", "cells", "--seed", str(seed),
                   "--part", f"{k}/{jobs}", "--out", out] + list(wanted)
            children.append(subprocess.Popen(cmd, stdout=subprocess.DEVNULL,
                                             stderr=subprocess.DEVNULL))
        for child in children:
            child.communicate()
            if child.returncode != 0:
                print(f"probe.py: a part failed (exit {child.returncode})", file=sys.stderr)
                return None
        rows = []
        for out in outs:
            with open(out, encoding="utf-8") as f:
                rows += json.load(f)["rows"]
    order = {cell: i for i, cell in enumerate(wanted)}
    import scenario_table

    rows.sort(key=lambda r: order[scenario_table.cell_id(r)])
    for row in rows:
        print(_line(row))
    print(summary(rows), flush=True)
    if out_path:
        with open(out_path, "w", encoding="utf-8") as f:
            json.dump({"meta": {"seed": seed}, "rows": rows}, f, indent=1)
    return rows


def compare_command(args) -> int:
    seeds = args.seed
    runs = []
    for path in (args.before, args.after):
        run = {}
        for seed in seeds:
            name = seed_path(path, seed, seeds)
            try:
                with open(name, encoding="utf-8") as f:
                    run[seed] = json.load(f)["rows"]
            except (OSError, ValueError, KeyError) as e:
                print(f"probe.py: cannot read the rows of {name}: {e}", file=sys.stderr)
                return 2
        runs.append(run)
    print("\n".join(compare_seeds(*runs)))
    return 0


def bpy_binary() -> str:
    import bpy

    return bpy.app.binary_path


def path_command(args) -> int:
    import numpy as np

    row, s = _measure(args.cell, args.seed, keep_samples=True)
    for i in range(0, len(s["frames"]), args.every):
        r, u, n = s["root"][i], s["root_up"][i], s["root_normal"][i]
        angle = float(np.degrees(np.arccos(np.clip(u @ n, -1.0, 1.0))))
        feet = ",".join(f"{h * 100:.1f}" for h in s["foot_heights"][i])
        print(f"frame {s['frames'][i]:5d} root ({r[0]:.3f}, {r[1]:.3f}, {r[2]:.3f}) "
              f"up ({u[0]:.2f}, {u[1]:.2f}, {u[2]:.2f}) normal ({n[0]:.2f}, {n[1]:.2f}, "
              f"{n[2]:.2f}) angle {angle:5.1f} feet {feet}")
    for metric, check in row["checks"].items():
        print(f"{metric}: {check['value']:.4g} {check['unit']} "
              f"{'pass' if check['passed'] else 'FAIL'} ({check['detail']})")
    return 0


def slip_command(args) -> int:
    import numpy as np
    from scuttle.blender import bake
    from scuttle.io import metrics, report

    # keep the core's per-frame leg states of the bake (row 0 is the take's first frame)
    kept = {}
    simulate_group = bake.simulate_group

    def keep(*a, **k):
        sims = simulate_group(*a, **k)
        kept["sim"] = sims[0]
        return sims

    bake.simulate_group = keep
    try:
        _, s = _measure(args.cell, args.seed, keep_samples=True)
    finally:
        bake.simulate_group = simulate_group
    sim = kept["sim"]
    states = sim.outputs["leg_states"]
    lengths = s["leg_lengths"]
    mask, _ = metrics.contact_mask(s["foot_heights"], lengths)
    feet, normals, frames = s["feet"], s["foot_normals"], s["frames"]
    for leg in range(feet.shape[1]):
        worst, where = 0.0, None
        for first, last in metrics.runs(mask[:, leg]):
            drift = metrics.run_drift(feet, normals, leg, first, last)
            if drift is not None and drift > worst:
                worst, where = drift, (frames[first], frames[last])
        span = f"frames {where[0]}-{where[1]}" if where else "no contact run"
        core = ""
        if where:
            rows = states[where[0] - int(sim.frames[0]):where[1] - int(sim.frames[0]) + 1, leg]
            core = ", core: " + " ".join(f"{name} {int(np.count_nonzero(rows == code))}"
                                         for code, name in report.LEG_STATE_NAMES.items())
        print(f"leg {leg}: {worst / lengths[leg] * 100:.2f} % of the leg, {span}{core}")
    return 0


def seed_list(text: str) -> list[int]:
    """A --seed value: one seed or several, comma-separated, each named once."""
    try:
        seeds = [int(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"not a seed or a comma-separated list of seeds: {text!r}") from None
    if len(set(seeds)) != len(seeds):
        raise argparse.ArgumentTypeError(f"a seed named twice: {text!r}")
    return seeds


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="probe.py")
    sub = parser.add_subparsers(dest="command", required=True)
    cells = sub.add_parser("cells")
    cells.add_argument("cells", nargs="*")
    cells.add_argument("--seed", type=seed_list, default=[3])
    cells.add_argument("--jobs", type=int, default=2)
    cells.add_argument("--out")
    cells.add_argument("--part", help=argparse.SUPPRESS)
    for name in ("path", "slip"):
        one = sub.add_parser(name)
        one.add_argument("cell")
        one.add_argument("--seed", type=int, default=3)
        if name == "path":
            one.add_argument("--every", type=int, default=30)
    compare = sub.add_parser("compare")
    compare.add_argument("before")
    compare.add_argument("after")
    compare.add_argument("--seed", type=seed_list, default=[3])
    args = parser.parse_args(argv)
    if args.command == "compare":
        return compare_command(args)
    if args.command == "cells" and len(args.seed) > 1 and args.part:
        parser.error("--part takes one seed")
    from scuttle.io import extension

    extension.load()
    unknown = [c for c in getattr(args, "cells", None) or [] if c not in _all_cells()]
    if getattr(args, "cell", None) and args.cell not in _all_cells():
        unknown.append(args.cell)
    if unknown:
        print(f"probe.py: no such cell: {unknown[0]} (cells are species-scene-scale, e.g. "
              "huntsman-wall-1)", file=sys.stderr)
        return 2
    return {"cells": cells_command, "path": path_command, "slip": slip_command}[args.command](args)


if __name__ == "__main__":
    sys.exit(main(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:]))
