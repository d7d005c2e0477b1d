"""The scenario suite's table: Markdown and JSON from measured cells, and the one-command update
of the suite's open marks and of README's pasted table.

Used by tests/blender/test_scenarios.py at the end of its run. Also runs on its own, with any
Python 3 that has no Blender, to rebuild the table from the JSON a run wrote:

    python3 tests/blender/scenario_table.py out/scenarios.json [--update]

``--update`` rewrites the OPEN set in test_scenarios.py (every failing check of the cells in the
JSON becomes open, every passing one gates) and pastes the table into README.md.

To compare two runs check by check (the JSON of the suite or of tests/blender/probe.py):

    python3 tests/blender/scenario_table.py --compare BEFORE.json AFTER.json

prints every check that passes in one and fails in the other, with both values, and the count of
checks each run fails.
"""

from __future__ import annotations

import json
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
TEST_MODULE = os.path.join(HERE, "test_scenarios.py")
README = os.path.join(ROOT, "README.md")
OPEN_BEGIN = "# --- open checks: begin (written by scenario_table.py --update) ---"
OPEN_END = "# --- open checks: end ---"
TABLE_BEGIN = "<!-- scenario table: begin (written by tests/blender/scenario_table.py) -->"
TABLE_END = "<!-- scenario table: end -->"

# column order and the number format of each metric's value
METRICS = ("goal", "slip", "depth", "surface", "upright", "planted", "rotation")
FORMATS = {"goal": "{:.3f} m", "slip": "{:.2f} %", "depth": "{:.2f} %", "surface": "{:.2f}x",
           "upright": "{:.1f}°", "planted": "{:.0f}", "rotation": "{:.1f}°"}
LEGEND = {
    "goal": "closest distance of the body root to the goal; passes within the arrive radius + "
            "3 rest heights (threshold in the JSON)",
    "slip": "worst drift of a planted foot along the surface, % of its leg's length (< 1 %)",
    "depth": "deepest leg or body point inside the geometry, % of the leg length (< 1 %)",
    "surface": "farthest the body root gets from the nearest surface, in rest heights (< 3)",
    "upright": "worst mean angle between the body's up and the nearest surface's normal over "
               "a stretch between transitions, after 0.5 s·√scale of settling (< 30°)",
    "planted": "fewest feet planted in any frame (at least half of them)",
    "rotation": "largest turn of any bone (relative to its parent) between two frames (< 30°)",
}


def cell_id(row: dict) -> str:
    """species-scene-scale, as in the test ids."""
    return f"{row['species']}-{row['scene']}-{row['scale']:g}"


def markdown(rows: list[dict], open_ids: set) -> str:
    """The table: one row per cell, per metric its value and pass or fail; an open check (not
    gating) is marked with a star."""
    head = ["cell", "take"] + list(METRICS)
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in rows:
        cells = [cell_id(row), f"{row['seconds']:.1f} s"]
        for metric in METRICS:
            check = row["checks"][metric]
            text = FORMATS[metric].format(check["value"])
            if metric == "planted":
                text += f"/{row['legs']}"
            mark = "pass" if check["passed"] else "**FAIL**"
            star = "*" if f"{cell_id(row)}-{metric}" in open_ids else ""
            cells.append(f"{text} {mark}{star}")
        lines.append("| " + " | ".join(cells) + " |")
    passed = sum(c["passed"] for r in rows for c in r["checks"].values())
    total = sum(len(r["checks"]) for r in rows)
    lines.append("")
    lines.append(f"{passed} of {total} checks pass over {len(rows)} cells; * = open acceptance "
                 "check (run and reported, not gating).")
    lines.append("")
    for metric in METRICS:
        lines.append(f"- **{metric}**: {LEGEND[metric]}")
    return "\n".join(lines) + "\n"


def write(rows: list[dict], meta: dict, open_ids: set, directory: str) -> tuple[str, str]:
    """Writes scenarios.md and scenarios.json into directory; returns their paths."""
    os.makedirs(directory, exist_ok=True)
    md_path = os.path.join(directory, "scenarios.md")
    json_path = os.path.join(directory, "scenarios.json")
    text = markdown(rows, open_ids)
    header = (f"# Scenario suite\n\n{meta.get('summary', '')}\n\n")
    with open(md_path, "w", encoding="utf-8") as f:
        f.write(header + text)
    with open(json_path, "w", encoding="utf-8") as f:
        json.dump({"meta": meta, "rows": rows}, f, indent=1, sort_keys=True)
        f.write("\n")
    return md_path, json_path


def read_open(path: str = TEST_MODULE) -> set:
    """The OPEN set as written between the markers in test_scenarios.py."""
    text = open(path, encoding="utf-8").read()
    block = text[text.index(OPEN_BEGIN):text.index(OPEN_END)]
    return set(re.findall(r'"([^"]+)"', block))


def update_open(rows: list[dict], path: str = TEST_MODULE) -> set:
    """Rewrites the OPEN set: the failing checks of the measured cells, plus the open checks of
    cells this run did not measure (left as they were)."""
    measured = {cell_id(r) for r in rows}
    keep = {i for i in read_open(path) if i.rsplit("-", 1)[0] not in measured}
    failing = {f"{cell_id(r)}-{m}" for r in rows for m, c in r["checks"].items() if not c["passed"]}
    ids = sorted(keep | failing)
    text = open(path, encoding="utf-8").read()
    a = text.index(OPEN_BEGIN) + len(OPEN_BEGIN)
    b = text.index(OPEN_END)
    body = "\nOPEN = {\n" + "".join(f'    "{i}",\n' for i in ids) + "}\n"
    if not ids:
        body = "\nOPEN: set = set()\n"
    with open(path, "w", encoding="utf-8") as f:
        f.write(text[:a] + body + text[b:])
    return set(ids)


def update_readme(table: str, path: str = README) -> bool:
    """Pastes the table between the markers in README.md; False when the markers are missing."""
    text = open(path, encoding="utf-8").read()
    if TABLE_BEGIN not in text or TABLE_END not in text:
        return False
    a = text.index(TABLE_BEGIN) + len(TABLE_BEGIN)
    b = text.index(TABLE_END)
    with open(path, "w", encoding="utf-8") as f:
        f.write(text[:a] + "\n" + table + text[b:])
    return True


def compare(before: list[dict], after: list[dict]) -> list[str]:
    """The checks of the cells both runs measured that pass in one and fail in the other, one line
    each, then a line with how many checks each run fails in those cells."""
    old = {cell_id(r): r["checks"] for r in before}
    new = {cell_id(r): r["checks"] for r in after}
    both = [c for c in old if c in new]
    lines = []
    for cell in both:
        for metric in METRICS:
            a, b = old[cell][metric], new[cell][metric]
            if a["passed"] != b["passed"]:
                lines.append(f"{cell}-{metric}: {'pass' if a['passed'] else 'FAIL'} -> "
                             f"{'pass' if b['passed'] else 'FAIL'} "
                             f"({a['value']:.4g} -> {b['value']:.4g} {b['unit']})")
    failing_before = sum(not old[c][m]["passed"] for c in both for m in METRICS)
    failing_after = sum(not new[c][m]["passed"] for c in both for m in METRICS)
    lines.append(f"{len(both)} cells in both: failing checks {failing_before} -> {failing_after}")
    return lines


def main(argv: list[str]) -> int:
    if len(argv) == 3 and argv[0] == "--compare":
        runs = []
        for path in argv[1:]:
            with open(path, encoding="utf-8") as f:
                runs.append(json.load(f)["rows"])
        print("\n".join(compare(*runs)))
        return 0
    if not argv or argv[0].startswith("-"):
        print(__doc__)
        return 2
    with open(argv[0], encoding="utf-8") as f:
        data = json.load(f)
    rows = data["rows"]
    open_ids = update_open(rows) if "--update" in argv else read_open()
    text = markdown(rows, open_ids)
    if "--update" in argv:
        update_readme(text)
    directory = os.path.dirname(os.path.abspath(argv[0]))
    write(rows, data["meta"], open_ids, directory)
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
