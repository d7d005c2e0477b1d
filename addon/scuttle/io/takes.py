"""Take bookkeeping: every bake makes a new action named ``Take N · species · seed S``."""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Iterable

SEPARATOR = " · "
_TAKE_RE = re.compile(r"^Take (\d+) · (.+) · seed (\d+)(?:\.\d{3,})?$")


@dataclass(frozen=True)
class TakeName:
    """The parts of a take's action name."""

    number: int
    species: str
    seed: int

    def __str__(self) -> str:
        return take_name(self.number, self.species, self.seed)


def take_name(number: int, species: str, seed: int) -> str:
    """Returns the action name of take ``number``, e.g. ``Take 3 · huntsman · seed 7``."""
    if number < 1:
        raise ValueError(f"take number must be >= 1, got {number}")
    species = species.strip() or "creature"
    return f"Take {number}{SEPARATOR}{species}{SEPARATOR}seed {seed}"


def parse_take_name(name: str) -> TakeName | None:
    """Splits a take's action name (Blender's ``.001`` suffix allowed); None for other names."""
    match = _TAKE_RE.match(name)
    if match is None:
        return None
    return TakeName(int(match.group(1)), match.group(2), int(match.group(3)))


def next_take_number(names: Iterable[str]) -> int:
    """Returns one more than the highest take number among ``names`` (1 when there is none)."""
    highest = 0
    for name in names:
        parsed = parse_take_name(name)
        if parsed is not None:
            highest = max(highest, parsed.number)
    return highest + 1


def unique_take_name(number: int, species: str, seed: int, taken: Iterable[str]) -> tuple[int, str]:
    """Returns (number, name) with the first number >= ``number`` whose name is not in ``taken``."""
    used = set(taken)
    while True:
        name = take_name(number, species, seed)
        if name not in used:
            return number, name
        number += 1
