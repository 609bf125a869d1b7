"""Cable catalogues.

``name`` (optional), ``cables: [{name, diameter [m], density [kg/m], breaking_load [N],
stiffness [N, optional], note [optional]}]`` (``note``: where a rope's figures are not a
maker's datasheet values, what they rest on; the report shows it beside a rope it
recommends) and, optionally, the catalogue's own defaults of the sizing keys
in :data:`DEFAULT_KEYS` (``drum_ratio``, the minimum D/d, and ``safety_factor``, Z_p): steel
and fibre ropes call for different ones (docs/physics.md §8). A study's explicit
``sizing.drum_ratio`` or ``sizing.safety_factor`` overrides them; the schema's default
applies only when neither gives a value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..errors import InputError
from .robot_file import read_yaml

__all__ = ["DEFAULT_KEYS", "Catalogue", "CatalogueCable", "load_catalogue"]

_KEYS = {"name", "diameter", "density", "breaking_load", "stiffness", "note"}
# sizing keys a catalogue may give its own default of (all numbers > 0, no unit)
DEFAULT_KEYS = ("drum_ratio", "safety_factor")


@dataclass(frozen=True)
class CatalogueCable:
    """One rope of a catalogue (SI units)."""

    name: str
    diameter: float          # m
    density: float           # kg/m
    breaking_load: float     # N, minimum breaking force
    stiffness: float | None = None   # N, EA
    note: str | None = None          # what the figures rest on, when not a datasheet


@dataclass(frozen=True)
class Catalogue:
    """A validated catalogue: its ropes, lightest first, and its own sizing defaults."""

    cables: tuple                                  # CatalogueCable, lightest first
    defaults: dict = field(default_factory=dict)   # key of DEFAULT_KEYS -> value


def _positive(where, key, value, unit=""):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not math.isfinite(float(value)) or value <= 0:
        raise InputError(f"{where}{key} must be a number > 0{' ' + unit if unit else ''}, "
                         f"got {value!r}")
    return float(value)


def load_catalogue(path) -> Catalogue:
    """Read and validate a catalogue file; raises InputError naming the key and the file."""
    data = read_yaml(path)
    src = str(path)
    if not isinstance(data, dict) or not isinstance(data.get("cables"), list) \
            or not data["cables"]:
        raise InputError(f"{src}: a catalogue needs a non-empty list 'cables'")
    unknown = set(map(str, data)) - {"name", "cables", *DEFAULT_KEYS}
    if unknown:
        raise InputError(f"{src}: unknown key '{sorted(unknown)[0]}'")
    defaults = {k: _positive(f"{src}: ", k, data[k]) for k in DEFAULT_KEYS if k in data}
    if defaults.get("safety_factor", 1.0) < 1.0:
        raise InputError(f"{src}: safety_factor must be at least 1 (the breaking load over "
                         f"the worst tension), got {data['safety_factor']!r}")
    out = []
    for i, item in enumerate(data["cables"]):
        where = f"{src}: cables[{i}]"
        if not isinstance(item, dict):
            raise InputError(f"{where} must be a mapping")
        bad = set(map(str, item)) - _KEYS
        if bad:
            raise InputError(f"{where}: unknown key '{sorted(bad)[0]}'")
        name = item.get("name")
        if not isinstance(name, str) or not name:
            raise InputError(f"{where}.name must be a non-empty string")
        values = {}
        for key, unit in (("diameter", "m"), ("density", "kg/m"), ("breaking_load", "N"),
                          ("stiffness", "N")):
            if key not in item:
                if key == "stiffness":
                    continue
                raise InputError(f"{where}: missing key '{key}'")
            values[key] = _positive(f"{where}.", key, item[key], unit)
        note = item.get("note")
        if note is not None and (not isinstance(note, str) or not note.strip()):
            raise InputError(f"{where}.note must be a non-empty string")
        out.append(CatalogueCable(name=name, note=note, **values))
    return Catalogue(cables=tuple(sorted(out, key=lambda c: (c.density, c.breaking_load))),
                     defaults=defaults)
