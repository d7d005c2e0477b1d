"""The add-on's property defaults (its bpy-free attribute tables) are the core's defaults: the one
source, sc_attributes_default, must not drift from what the Blender UI shows before a preset."""
import pathlib
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "addon"))

import _scuttle as sc  # noqa: E402
from scuttle.io import attributes  # noqa: E402


@pytest.mark.parametrize("legs", [6, 8])
def test_global_and_leg_defaults_match_the_core(legs):
    core = sc.Attributes.default(legs).to_dict()
    for field in attributes.GLOBAL_FIELDS:
        assert field.default == pytest.approx(core[field.key]), field.key
    for name, leg in core["per_leg"].items():
        for field in attributes.LEG_FIELDS:
            assert field.default == pytest.approx(leg[field.key]), f"{name}.{field.key}"
