"""Packs the built add-on into a zip that any Blender 3.4+ on the same platform can install
(Edit > Preferences > Add-ons > Install...), with the species presets and rigs bundled inside:

    python3 addon/scuttle/io/package.py out/scuttle.zip

Standard library only; run it after ./setup_build.sh has built the extension.
"""

from __future__ import annotations

import glob
import os
import sys
import zipfile


def package(out_path: str) -> list[str]:
    """Writes the zip; returns the archive names written."""
    addon = os.path.dirname(os.path.dirname(os.path.realpath(__file__)))
    root = os.path.dirname(os.path.dirname(addon))
    if not glob.glob(os.path.join(addon, "_scuttle*.so")) + glob.glob(
            os.path.join(addon, "_scuttle*.pyd")):
        raise SystemExit(f"package.py: no compiled _scuttle in {addon}: run ./setup_build.sh first")
    names = []
    with zipfile.ZipFile(out_path, "w", zipfile.ZIP_DEFLATED) as archive:
        for folder, dirs, files in os.walk(addon):
            dirs[:] = sorted(d for d in dirs if d != "__pycache__" and not d.startswith("."))
            for name in sorted(files):
                if name.endswith((".pyc", ".tmp")):
                    continue
                path = os.path.join(folder, name)
                arc = os.path.join("scuttle", os.path.relpath(path, addon))
                archive.write(path, arc)
                names.append(arc)
        for pattern, target in (("presets/*.json", "presets"), ("rigs/*.skeleton.xml", "rigs"),
                                ("rigs/README.md", "rigs"), ("presets/README.md", "presets")):
            for path in sorted(glob.glob(os.path.join(root, pattern))):
                arc = os.path.join("scuttle", target, os.path.basename(path))
                if arc not in names:
                    archive.write(path, arc)
                    names.append(arc)
    return names


if __name__ == "__main__":
    if len(sys.argv) != 2 or not sys.argv[1].endswith(".zip"):
        raise SystemExit("usage: python3 addon/scuttle/io/package.py OUT.zip")
    written = package(sys.argv[1])
    print(f"{sys.argv[1]}: {len(written)} files")
