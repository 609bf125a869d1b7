"""Provenance: versions of the explorer and its dependencies, hashes of the files used."""

from __future__ import annotations

import hashlib
import platform
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

_PACKAGES = ("cdpr-explorer", "numpy", "numba", "scipy", "salib", "pandas", "pyarrow", "piqp",
             "pyyaml")


def sha256_file(path) -> str:
    """Hex SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def versions() -> dict[str, str]:
    """Installed versions of the explorer and its dependencies."""
    out = {"python": platform.python_version()}
    for name in _PACKAGES:
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = "not installed"
    return out


def provenance(files: dict | None = None, options: dict | None = None) -> dict:
    """Build a JSON-able record: versions, sha256 of each named file, the options used."""
    record = {"versions": versions()}
    if files:
        record["files"] = {k: {"path": str(p), "sha256": sha256_file(p)}
                           for k, p in files.items() if p is not None and Path(p).is_file()}
    if options:
        record["options"] = {k: (str(v) if isinstance(v, Path) else v)
                             for k, v in options.items() if k != "handler"}
    return record
