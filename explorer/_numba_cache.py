"""Where numba keeps the compiled kernels: one folder per version of the package's source.

numba's on-disk cache (``cache=True``) checks only the source file of each compiled function,
not those of the functions it calls and compiles into it. After a change to one module (an
upgrade that leaves the other files' times alone, a ``git checkout``, an edit) the kernels
of another module would load stale, with the old code of their callees: wrong numbers, and
no error. So the cache lives in a folder named by a hash of every module of the package, and
any change to the source starts a new one::

    $NUMBA_CACHE_DIR/<hash>                     when NUMBA_CACHE_DIR is set
    $XDG_CACHE_HOME/cdpr-explorer/numba/<hash>  otherwise (XDG_CACHE_HOME: ~/.cache)

Imported by ``explorer/__init__.py`` before any compiled module, in every process (the dask
workers too: they compute the same hash). Folders of older sources are not removed; each
holds some 25 MB and may be deleted at any time.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path


def source_hash(root: Path | None = None) -> str:
    """Return the first 16 hex digits of the SHA-256 of every ``.py`` file under ``root``.

    ``root`` defaults to the package's folder; names and contents count, file times do not.
    """
    root = Path(__file__).resolve().parent if root is None else Path(root)
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(b"\0")
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def cache_dir() -> Path:
    """Return the numba cache folder of this source (see the module notes)."""
    base = os.environ.get("NUMBA_CACHE_DIR")
    if base:
        return Path(base) / source_hash()
    home = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(home) / "cdpr-explorer" / "numba" / source_hash()


def configure() -> None:
    """Point numba's cache at :func:`cache_dir` (before any kernel is decorated).

    Where that folder cannot be made, a folder under the system's temporary directory.
    """
    import numba.core.config as config

    path = cache_dir()
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError:
        path = Path(tempfile.gettempdir()) / "cdpr-explorer-numba" / path.name
        path.mkdir(parents=True, exist_ok=True)
    config.CACHE_DIR = str(path)
