"""Fixtures for the add-on's tests, which run inside Blender (tests/blender/run.py)."""

import os
import subprocess
import sys

import bpy
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
ADDON = os.path.join(ROOT, "addon")
RIGS = sorted(f[: -len(".skeleton.xml")] for f in os.listdir(os.path.join(ROOT, "rigs"))
              if f.endswith(".skeleton.xml"))

if ADDON not in sys.path:
    sys.path.insert(0, ADDON)


def pytest_configure(config):
    """Registers the "open" marker: acceptance checks the core does not meet yet."""
    config.addinivalue_line(
        "markers", "open: an acceptance check not met yet (run and reported, not gating)")


def _enable_addon():
    import addon_utils

    if not hasattr(bpy.types.Object, "scuttle"):
        addon_utils.enable("scuttle", default_set=False, handle_error=_raise)
    assert hasattr(bpy.types.Object, "scuttle"), "the scuttle add-on did not register"


def _raise(exc):
    raise exc


_enable_addon()


@pytest.fixture
def core():
    """The compiled extension; a test that needs it FAILS (never skips) when it is missing."""
    from scuttle.io import extension

    try:
        return extension.load()
    except extension.ExtensionMissing as exc:
        pytest.fail(str(exc))


@pytest.fixture
def empty(core):
    """An empty file (the add-on stays registered)."""
    bpy.ops.wm.read_homefile(use_empty=True)
    _enable_addon()
    yield bpy.context
    bpy.ops.wm.read_homefile(use_empty=True)


def clean_env() -> dict:
    """The environment for Blender subprocesses: pyenv's folders removed from PATH, so that
    Debian's Blender finds Debian's Python packages."""
    env = dict(os.environ)
    env["PATH"] = ":".join(p for p in env.get("PATH", "").split(":") if ".pyenv" not in p)
    env.pop("PYTHONPATH", None)
    env.pop("PYTHONHOME", None)
    return env


def run_cli(*args, blend=None, timeout=600):
    """Runs ``blender -b [blend] --factory-startup --python-exit-code 1 -P cli.py -- args``."""
    cmd = [bpy.app.binary_path, "-b"]
    if blend:
        cmd.append(blend)
    cmd += ["--factory-startup", "--python-exit-code", "1", "-P",
            os.path.join(ADDON, "scuttle", "cli.py"), "--"] + [str(a) for a in args]
    return subprocess.run(cmd, capture_output=True, text=True, env=clean_env(), timeout=timeout,
                          cwd=ROOT)


def error_lines(result) -> list:
    """The ``scuttle: error:`` lines a CLI run printed."""
    return [l for l in result.stderr.splitlines() if l.startswith("scuttle: error:")]


def rig_path(name: str) -> str:
    return os.path.join(ROOT, "rigs", name + ".skeleton.xml")


def preset_path(name: str) -> str:
    return os.path.join(ROOT, "presets", name + ".json")
