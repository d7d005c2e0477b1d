"""Fur presets for shells and fins (paper §3.1-3.3), as plain parameters.

Shells are ``shells`` concentric copies of the skin pushed out along its smooth normals; shell
k of N (k = 1..N) sits at ``k / N * shell_length`` and carries the attribute ``scuttle_shell`` =
k / N (the skin itself has 0). Fins are strips ``fin_length`` high extruded along the normal from the
skin's edges (every edge, or only the legs' edges); their points carry ``scuttle_fin`` = 0 at the
root and 1 at the tip. Lengths are in the skin's own units (metres at creature scale 1).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields, replace

SHELL_ATTRIBUTE = "scuttle_shell"
FIN_ATTRIBUTE = "scuttle_fin"
ROOT_ATTRIBUTE = "scuttle_root"
FIN_EDGES = ("ALL", "LEGS")


class FurError(ValueError):
    """An unknown fur preset or a parameter out of range."""


@dataclass(frozen=True)
class FurPreset:
    """One coat: geometry (shells, fins) and the procedural texture of both."""

    name: str
    label: str
    description: str
    shells: int  # number of shell layers (0: fins only)
    shell_length: float  # distance of the outermost shell from the skin
    fins: bool
    fin_length: float
    fin_edges: str  # "ALL" edges of the skin or the "LEGS" only
    color: tuple  # linear RGB of the hair
    root_brightness: float  # RGB multiplier at the skin
    tip_brightness: float  # RGB multiplier at the outermost shell / the fin's tip
    density: float  # strands per unit length (Voronoi scale)
    thickness: float  # strand width as a fraction of the spacing (0..2, 2 fills everything)
    coverage: float  # fraction of strand sites with a hair (1: thick, low: sparse)
    kink: float  # sideways wander of a strand, in strand spacings, at full height
    kink_scale: float  # how quickly the wander changes along the surface (per unit length)
    alpha_falloff: float  # opacity lost from the skin to the outermost shell (0..1)
    fin_density: float
    fin_coverage: float
    fin_fade: float  # exponent of |cos| between the fin's normal and the view

    def as_dict(self) -> dict:
        """The preset as a JSON-friendly dict."""
        return asdict(self)


def shell_values(shells: int) -> list[float]:
    """The ``scuttle_shell`` value of each layer, innermost first: k / N for k = 1..N."""
    if shells < 0:
        raise FurError(f"shells must be >= 0, got {shells}")
    return [k / shells for k in range(1, shells + 1)]


# lengths suit the generated skins: the tarantula's is about 9 cm across, the huntsman's 8 cm with
# long thin legs, the house spider's 2.5 cm
PRESETS = {
    "tarantula": FurPreset(
        name="tarantula", label="Tarantula",
        description="thick coat of fine hair: shells and fins",
        shells=8, shell_length=0.0022, fins=True, fin_length=0.003, fin_edges="ALL",
        color=(0.055, 0.038, 0.028), root_brightness=0.35, tip_brightness=1.9,
        density=2600.0, thickness=0.75, coverage=0.9, kink=0.35, kink_scale=900.0,
        alpha_falloff=0.75, fin_density=1800.0, fin_coverage=0.6, fin_fade=1.0),
    "huntsman": FurPreset(
        name="huntsman", label="Huntsman", description="sparse bristles on the legs: fins only",
        shells=0, shell_length=0.0, fins=True, fin_length=0.004, fin_edges="LEGS",
        color=(0.22, 0.15, 0.08), root_brightness=0.5, tip_brightness=1.4,
        density=900.0, thickness=0.5, coverage=0.35, kink=0.05, kink_scale=300.0,
        alpha_falloff=0.5, fin_density=450.0, fin_coverage=0.4, fin_fade=1.0),
    "house_spider": FurPreset(
        name="house_spider", label="House Spider",
        description="short fine coat and leg bristles: a few shells, fins on the legs",
        shells=4, shell_length=0.0005, fins=True, fin_length=0.0012, fin_edges="LEGS",
        color=(0.12, 0.09, 0.06), root_brightness=0.45, tip_brightness=1.5,
        density=5000.0, thickness=0.55, coverage=0.6, kink=0.15, kink_scale=2000.0,
        alpha_falloff=0.7, fin_density=2500.0, fin_coverage=0.45, fin_fade=1.2),
}


def names() -> list[str]:
    """The fur preset names."""
    return list(PRESETS)


def find(name: str) -> FurPreset:
    """The preset called name (case and spaces/underscores ignored); FurError names the choices."""
    key = name.strip().lower().replace(" ", "_").replace("-", "_")
    if key not in PRESETS:
        raise FurError(f"unknown fur preset '{name}' (choose from {', '.join(PRESETS)})")
    return PRESETS[key]


def validate(preset: FurPreset) -> FurPreset:
    """Checks every parameter's range; returns the preset or raises FurError."""
    if not 0 <= preset.shells <= 64:
        raise FurError(f"fur {preset.name}: shells must be 0..64, got {preset.shells}")
    if preset.fin_edges not in FIN_EDGES:
        raise FurError(f"fur {preset.name}: fin_edges must be one of {', '.join(FIN_EDGES)}")
    for f in fields(preset):
        value = getattr(preset, f.name)
        if isinstance(value, float) and not value >= 0.0:
            raise FurError(f"fur {preset.name}: {f.name} must be >= 0, got {value}")
    if preset.shells and not preset.shell_length > 0:
        raise FurError(f"fur {preset.name}: shells need shell_length > 0")
    if preset.fins and not preset.fin_length > 0:
        raise FurError(f"fur {preset.name}: fins need fin_length > 0")
    if not preset.shells and not preset.fins:
        raise FurError(f"fur {preset.name}: neither shells nor fins")
    return preset


def with_overrides(preset: FurPreset, **changes) -> FurPreset:
    """A validated copy of preset with some parameters changed (None values are ignored)."""
    return validate(replace(preset, **{k: v for k, v in changes.items() if v is not None}))


def describe(preset: FurPreset) -> str:
    """One line for reports: what the coat is made of."""
    parts = []
    if preset.shells:
        parts.append(f"{preset.shells} shells to {preset.shell_length * 1000:.2g} mm")
    if preset.fins:
        where = "every edge" if preset.fin_edges == "ALL" else "the legs' edges"
        parts.append(f"fins {preset.fin_length * 1000:.2g} mm on {where}")
    return ", ".join(parts)
