"""Loading the compiled ``_scuttle`` extension that CMake places next to the add-on."""

from __future__ import annotations

import importlib
import os
from types import ModuleType

_module: ModuleType | None = None


class ExtensionMissing(RuntimeError):
    """The compiled extension cannot be imported (not built, or built for another Python)."""


def addon_dir() -> str:
    """Returns the add-on's folder (the one holding ``__init__.py`` and ``_scuttle*.so``)."""
    return os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def load() -> ModuleType:
    """Imports ``scuttle._scuttle`` once and returns it; raises ExtensionMissing with a hint."""
    global _module
    if _module is not None:
        return _module
    package = __name__.rsplit(".", 2)[0]
    try:
        _module = importlib.import_module(package + "._scuttle")
    except ImportError as exc:
        raise ExtensionMissing(
            f"the compiled extension _scuttle is not importable from {addon_dir()} ({exc}); "
            "build it with ./setup_build.sh (it must match this Blender's Python "
            "3.11)") from exc
    return _module


def error_type() -> type:
    """Returns ``_scuttle.ScuttleError`` (the one exception type the core raises)."""
    return load().ScuttleError


def available() -> bool:
    """True when the extension imports."""
    try:
        load()
    except ExtensionMissing:
        return False
    return True
