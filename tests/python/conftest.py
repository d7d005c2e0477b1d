"""Pytest setup for the _scuttle extension: import it from addon/scuttle where CMake puts it."""
import pathlib
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "addon" / "scuttle"))


@pytest.fixture
def root():
    """The repository root, for rigs/ and presets/."""
    return ROOT
