"""Material table: names (case-insensitive) mapped to friction, restitution, adhesion, slip angle
and dust. The shipped table is ``presets/materials/materials.json``; a user's own file extends it
and overrides entries of the same name. Errors name ``file:line:col: materials.NAME.key``."""

from __future__ import annotations

import os
import re
from dataclasses import dataclass

from . import presets

# key: (default, lowest, highest); adhesion is newtons per anchored foot, slip_angle degrees
KEYS: dict[str, tuple[float, float, float]] = {
    "friction": (0.8, 0.0, 1000.0),
    "restitution": (0.0, 0.0, 1.0),
    "adhesion": (1000.0, 0.0, 1e9),
    "slip_angle": (180.0, 0.0, 180.0),
    "dust": (0.0, 0.0, 1e9),
}
NAME_MAX = 63


class MaterialError(ValueError):
    """A material file that cannot be read or has a bad entry."""


@dataclass(frozen=True)
class Material:
    """One material's physical properties (the core's sc_material_def)."""

    name: str
    friction: float = 0.8
    restitution: float = 0.0
    adhesion: float = 1000.0
    slip_angle: float = 180.0
    dust: float = 0.0

    def kwargs(self) -> dict[str, float]:
        """The keyword arguments of ``World.add_material``."""
        return {k: getattr(self, k) for k in KEYS}


def shipped_path() -> str:
    """The material table that ships with the add-on."""
    return os.path.join(presets.repository_root(), "presets", "materials", "materials.json")


class _Node:
    """A parsed JSON value with where it starts."""

    __slots__ = ("value", "line", "col")

    def __init__(self, value, line: int, col: int):
        self.value, self.line, self.col = value, line, col


class _Parser:
    """Strict JSON with the position of every value (objects keep their keys' positions)."""

    def __init__(self, text: str, source: str):
        self.text, self.source, self.i = text, source, 0

    def where(self, i: int | None = None) -> tuple[int, int]:
        i = self.i if i is None else i
        line = self.text.count("\n", 0, i) + 1
        return line, i - (self.text.rfind("\n", 0, i) + 1) + 1

    def fail(self, what: str, path: str = "", i: int | None = None) -> MaterialError:
        line, col = self.where(i)
        return MaterialError(f"{self.source}:{line}:{col}: {path + ': ' if path else ''}{what}")

    def space(self) -> None:
        while self.i < len(self.text) and self.text[self.i] in " \t\r\n":
            self.i += 1

    def value(self, path: str) -> _Node:
        self.space()
        if self.i >= len(self.text):
            raise self.fail("unexpected end of file", path)
        line, col = self.where()
        ch = self.text[self.i]
        if ch == "{":
            self.i += 1
            items: dict[str, tuple[_Node, _Node]] = {}
            self.space()
            if self.text.startswith("}", self.i):
                self.i += 1
                return _Node(items, line, col)
            while True:
                self.space()
                if not self.text.startswith('"', self.i):
                    raise self.fail("expected a key in quotes", path)
                key = self.value(path)
                self.space()
                if not self.text.startswith(":", self.i):
                    raise self.fail("expected ':' after a key", path)
                self.i += 1
                sub = f"{path}.{key.value}" if path else key.value
                if key.value in items:
                    raise self.fail("duplicate key", sub, self._index(key))
                items[key.value] = (key, self.value(sub))
                self.space()
                if self.text.startswith(",", self.i):
                    self.i += 1
                    continue
                if self.text.startswith("}", self.i):
                    self.i += 1
                    return _Node(items, line, col)
                raise self.fail("expected ',' or '}'", path)
        if ch == '"':
            end = self.i + 1
            out = []
            while end < len(self.text) and self.text[end] != '"':
                if self.text[end] == "\\":
                    esc = self.text[end + 1:end + 2]
                    simple = {'"': '"', "\\": "\\", "/": "/", "b": "\b", "f": "\f", "n": "\n",
                              "r": "\r", "t": "\t"}
                    if esc in simple:
                        out.append(simple[esc])
                        end += 2
                        continue
                    if esc == "u" and len(self.text) >= end + 6:
                        try:
                            out.append(chr(int(self.text[end + 2:end + 6], 16)))
                        except ValueError:
                            raise self.fail("bad \\u escape", path, end) from None
                        end += 6
                        continue
                    raise self.fail("bad escape", path, end)
                if self.text[end] < " ":
                    raise self.fail("control character in a string", path, end)
                out.append(self.text[end])
                end += 1
            if end >= len(self.text):
                raise self.fail("unterminated string", path)
            self.i = end + 1
            return _Node("".join(out), line, col)
        for word, val in (("true", True), ("false", False), ("null", None)):
            if self.text.startswith(word, self.i):
                self.i += len(word)
                return _Node(val, line, col)
        end = self.i
        while end < len(self.text) and self.text[end] in "+-0123456789.eE":
            end += 1
        token = self.text[self.i:end]
        if not token or not re.fullmatch(r"-?(0|[1-9]\d*)(\.\d+)?([eE][+-]?\d+)?", token):
            raise self.fail("expected a value", path)
        self.i = end
        return _Node(float(token), line, col)

    def _index(self, node: _Node) -> int:
        lines = self.text.split("\n")
        return sum(len(x) + 1 for x in lines[:node.line - 1]) + node.col - 1


def parse(text: str, source: str = "<string>") -> dict[str, Material]:
    """The materials of one file's text, by lower-case name; MaterialError naming
    ``source:line:col: materials.NAME.key`` for the first problem."""
    p = _Parser(text, source)
    root = p.value("")
    p.space()
    if p.i != len(text):
        raise p.fail("text after the JSON value")
    if not isinstance(root.value, dict):
        raise MaterialError(f"{source}:{root.line}:{root.col}: expected an object")
    for key, (knode, _) in root.value.items():
        if key != "materials":
            raise MaterialError(f"{source}:{knode.line}:{knode.col}: {key}: unknown key "
                                "(expected 'materials')")
    if "materials" not in root.value:
        raise MaterialError(f"{source}:{root.line}:{root.col}: materials: missing")
    table = root.value["materials"][1]
    if not isinstance(table.value, dict):
        raise MaterialError(f"{source}:{table.line}:{table.col}: materials: expected an object")
    out: dict[str, Material] = {}
    for name, (knode, entry) in table.value.items():
        path = f"materials.{name}"
        if not name or len(name.encode()) > NAME_MAX:
            raise MaterialError(f"{source}:{knode.line}:{knode.col}: {path}: a name must be "
                                f"1..{NAME_MAX} bytes")
        if name.lower() in out:
            raise MaterialError(f"{source}:{knode.line}:{knode.col}: {path}: defined twice "
                                "(names ignore case)")
        if not isinstance(entry.value, dict):
            raise MaterialError(f"{source}:{entry.line}:{entry.col}: {path}: expected an object")
        values = {}
        for key, (kn, vn) in entry.value.items():
            if key not in KEYS:
                raise MaterialError(f"{source}:{kn.line}:{kn.col}: {path}.{key}: unknown key "
                                    f"(expected {', '.join(KEYS)})")
            _, lo, hi = KEYS[key]
            if isinstance(vn.value, bool) or not isinstance(vn.value, float):
                raise MaterialError(f"{source}:{vn.line}:{vn.col}: {path}.{key}: expected a "
                                    "number")
            if not lo <= vn.value <= hi:
                raise MaterialError(f"{source}:{vn.line}:{vn.col}: {path}.{key}: must be "
                                    f"{lo:g}..{hi:g}, not {vn.value:g}")
            values[key] = vn.value
        out[name.lower()] = Material(name.lower(), **values)
    return out


def load(path: str) -> dict[str, Material]:
    """The materials of a file; MaterialError when it cannot be read or has a bad entry."""
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except (OSError, UnicodeDecodeError) as exc:
        raise MaterialError(f"{path}: cannot read material table ({exc})") from None
    return parse(text, path)


def table(user_path: str | None = None) -> dict[str, Material]:
    """The shipped table extended (and overridden by name) by the user's file, if given."""
    out = load(shipped_path())
    if user_path:
        out.update(load(user_path))
    return out


def lookup(materials: dict[str, Material], name: str | None) -> Material | None:
    """The material named name, ignoring case; None for no name or an unknown one."""
    if not name:
        return None
    return materials.get(name.strip().lower())
