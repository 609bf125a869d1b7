"""Cable catalogues.

``cables: [{name, diameter [m], density [kg/m], breaking_load [N], stiffness [N, optional]}]``
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import InputError
from .robot_file import read_yaml

__all__ = ["CatalogueCable", "load_catalogue"]

_KEYS = {"name", "diameter", "density", "breaking_load", "stiffness"}


@dataclass(frozen=True)
class CatalogueCable:
    """One rope of a catalogue (SI units)."""

    name: str
    diameter: float          # m
    density: float           # kg/m
    breaking_load: float     # N, minimum breaking force
    stiffness: float | None = None   # N, EA


def load_catalogue(path) -> tuple:
    """Read and validate a catalogue file; the cables sorted lightest first."""
    data = read_yaml(path)
    src = str(path)
    if not isinstance(data, dict) or not isinstance(data.get("cables"), list) \
            or not data["cables"]:
        raise InputError(f"{src}: a catalogue needs a non-empty list 'cables'")
    unknown = set(data) - {"name", "cables"}
    if unknown:
        raise InputError(f"{src}: unknown key '{sorted(unknown)[0]}'")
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
            v = item[key]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or \
                    not math.isfinite(float(v)) or v <= 0:
                raise InputError(f"{where}.{key} must be a number > 0 {unit}, got {v!r}")
            values[key] = float(v)
        out.append(CatalogueCable(name=name, **values))
    return tuple(sorted(out, key=lambda c: (c.density, c.breaking_load)))
