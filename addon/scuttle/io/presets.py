"""Species presets: the repository's ``presets/`` folder, one bundled with a zipped add-on, and the
user's own folder; each preset is ``NAME.json`` in the attribute schema."""

from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass
from typing import Any

from . import attributes as attrs
from .extension import addon_dir

_SAFE_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.\- ]{0,62}$")


class PresetError(ValueError):
    """A preset that cannot be found, read, validated or written."""


@dataclass(frozen=True)
class Preset:
    """A preset file found on disk: its name (file name without .json), path and where it lives."""

    name: str
    path: str
    source: str  # "bundled", "repository" or "user"


def repository_root() -> str:
    """The repository holding the add-on (``addon/scuttle/../..``), symlinks resolved."""
    return os.path.dirname(os.path.dirname(os.path.realpath(addon_dir())))


def search_dirs(user_dir: str | None = None) -> list[tuple[str, str]]:
    """Folders searched for presets, in order: bundled (``scuttle/presets``), the repository's
    ``presets/``, then the user's folder; as (source, path) pairs that exist."""
    candidates = [("bundled", os.path.join(os.path.realpath(addon_dir()), "presets")),
                  ("repository", os.path.join(repository_root(), "presets"))]
    if user_dir:
        candidates.append(("user", user_dir))
    seen = set()
    found = []
    for source, path in candidates:
        real = os.path.realpath(path)
        if os.path.isdir(real) and real not in seen:
            seen.add(real)
            found.append((source, real))
    return found


def list_presets(user_dir: str | None = None) -> list[Preset]:
    """Every preset found, sorted by name; a user preset hides a shipped one of the same name."""
    by_name: dict[str, Preset] = {}
    for source, folder in search_dirs(user_dir):
        for entry in sorted(os.listdir(folder)):
            if entry.endswith(".json") and not entry.startswith("."):
                name = entry[:-5]
                by_name[name] = Preset(name, os.path.join(folder, entry), source)
    return [by_name[k] for k in sorted(by_name)]


def find(name_or_path: str, user_dir: str | None = None) -> Preset:
    """A preset by name (``huntsman``) or by path (``/x/y.json``); PresetError listing the known
    names when there is no such preset."""
    if os.sep in name_or_path or name_or_path.endswith(".json"):
        if not os.path.isfile(name_or_path):
            raise PresetError(f"preset file {name_or_path} does not exist")
        base = os.path.basename(name_or_path)
        return Preset(base[:-5] if base.endswith(".json") else base, os.path.abspath(name_or_path),
                      "file")
    presets = list_presets(user_dir)
    for preset in presets:
        if preset.name == name_or_path:
            return preset
    known = ", ".join(p.name for p in presets) or "none"
    raise PresetError(f"no preset named '{name_or_path}' (known: {known})")


def load(preset: Preset) -> dict[str, Any]:
    """Reads and validates a preset with the core; returns the expanded attribute dict."""
    try:
        with open(preset.path, "r", encoding="utf-8") as handle:
            text = handle.read()
    except OSError as exc:
        raise PresetError(f"{preset.path}: cannot read: {exc.strerror}") from None
    try:
        return attrs.to_dict(attrs.parse(text, preset.path))
    except attrs.AttributesError as exc:
        raise PresetError(str(exc)) from None


def check_name(name: str) -> None:
    """Raises PresetError unless name is usable as a file name."""
    if not _SAFE_NAME.match(name) or name in (".", ".."):
        raise PresetError(f"preset name '{name}' must be 1-63 letters, digits, spaces, '_', '-' "
                          "or '.', starting with a letter or digit")


def save(data: dict[str, Any], name: str, user_dir: str, overwrite: bool = True) -> str:
    """Validates ``data`` with the core and writes ``user_dir/NAME.json``; returns its path."""
    check_name(name)
    data = dict(data)
    try:
        text = attrs.to_json(attrs.normalized(data))
    except attrs.AttributesError as exc:
        raise PresetError(f"preset '{name}': {exc}") from None
    os.makedirs(user_dir, exist_ok=True)
    path = os.path.join(user_dir, name + ".json")
    if os.path.exists(path) and not overwrite:
        raise PresetError(f"preset {path} exists")
    tmp = path + ".tmp"
    try:
        with open(tmp, "w", encoding="utf-8") as handle:
            handle.write(text)
        os.replace(tmp, path)
    except OSError as exc:
        raise PresetError(f"{path}: cannot write: {exc.strerror}") from None
    return path


def describe(data: dict[str, Any]) -> str:
    """A one-line summary of attributes, e.g. ``huntsman, 8 legs, tetrapod``."""
    return f"{data.get('species', '?')}, {data.get('legs', '?')} legs, {data.get('gait', '?')}"


def dumps(data: dict[str, Any]) -> str:
    """Compact JSON of an attribute dict, as stored on a take's action."""
    return json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=False)


def rig_search_dirs() -> list[str]:
    """Folders searched for rigs by name: bundled ``scuttle/rigs``, the repository's ``rigs/``."""
    out = []
    for path in (os.path.join(os.path.realpath(addon_dir()), "rigs"),
                 os.path.join(repository_root(), "rigs")):
        if os.path.isdir(path) and path not in out:
            out.append(path)
    return out


def find_rig(name_or_path: str) -> str:
    """A rig file by path, or by name (``huntsman`` -> ``rigs/huntsman.skeleton.xml``)."""
    if os.path.isfile(name_or_path):
        return os.path.abspath(name_or_path)
    if os.sep not in name_or_path and not name_or_path.endswith(".xml"):
        for folder in rig_search_dirs():
            path = os.path.join(folder, name_or_path + ".skeleton.xml")
            if os.path.isfile(path):
                return path
    raise PresetError(f"rig file {name_or_path} does not exist")


def species_of_rig(path: str) -> str:
    """The base name of a rig file: ``rigs/huntsman.skeleton.xml`` -> ``huntsman``."""
    base = os.path.basename(path)
    for suffix in (".skeleton.xml", ".xml"):
        if base.endswith(suffix):
            return base[: -len(suffix)]
    return base
