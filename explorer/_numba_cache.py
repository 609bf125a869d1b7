"""Where numba keeps explorer's compiled kernels: one folder per version of their source.

numba's on-disk cache (``cache=True``) checks only the source file of each compiled function,
not the files of the functions it calls and compiles into it. After a change to one module
(an upgrade, a ``git checkout``, an edit) the kernels of another module would load with the
old code of their callees: wrong numbers, and no error (tests/test_numba_cache.py shows it).
So the kernels are cached in a folder named by a hash of every module of the folders that
hold compiled code, :data:`KERNEL_FOLDERS` (the kernels import nothing else of the package;
tests/test_numba_cache.py checks both), and any change there starts a new folder::

    $NUMBA_CACHE_DIR/<hash>                        when NUMBA_CACHE_DIR is set
    $XDG_CACHE_HOME/cdpr-explorer/numba/<hash>     otherwise (XDG_CACHE_HOME: ~/.cache)

Where that folder cannot be made, a private temporary folder (``tempfile.mkdtemp``, mode
0700) serves this process only, with a warning. ``explorer/__init__.py`` sets numba's cache
folder to it while it imports the kernel modules and then gives numba back the folder it
had, so that a user's own cached functions stay where numba would put them. numba fixes a
function's cache path when it is decorated, and every kernel is decorated by
``import explorer``. Folders of older sources are not removed; each holds some 25 MB and may
be deleted at any time.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import warnings
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
#: The package's folders whose modules hold (or are compiled into) numba kernels.
KERNEL_FOLDERS = ("physics", "solvers")


def source_hash(root: Path | None = None) -> str:
    """Return the first 16 hex digits of the SHA-256 of the kernel folders' ``.py`` files.

    ``root`` is the package's folder (default: this package); names and contents count, file
    times do not; anything that is not a readable regular file (an editor's lock link) is
    left out.
    """
    root = PACKAGE if root is None else Path(root)
    digest = hashlib.sha256()
    for folder in KERNEL_FOLDERS:
        for path in sorted((root / folder).rglob("*.py")):
            try:
                if not path.is_file():
                    continue
                data = path.read_bytes()
            except OSError:
                continue
            digest.update(path.relative_to(root).as_posix().encode())
            digest.update(b"\0")
            digest.update(data)
    return digest.hexdigest()[:16]


def cache_dir() -> Path | None:
    """Return this source's cache folder (module notes); None where no base is known.

    A relative ``XDG_CACHE_HOME`` is ignored (the XDG specification says so), and so is a
    home folder that cannot be found.
    """
    base = os.environ.get("NUMBA_CACHE_DIR")
    if base:
        return Path(base).expanduser() / source_hash()
    xdg = os.environ.get("XDG_CACHE_HOME")
    if xdg and os.path.isabs(xdg):
        home = Path(xdg)
    else:
        home = Path(os.path.expanduser("~"))
        if not home.is_absolute():
            return None
        home = home / ".cache"
    return home / "cdpr-explorer" / "numba" / source_hash()


def configure() -> str:
    """Point numba's cache at :func:`cache_dir`; return the folder numba had (for :func:`restore`).

    Where the folder cannot be made, a private temporary folder, with a warning.
    """
    import numba.core.config as config

    previous = config.CACHE_DIR
    path = cache_dir()
    try:
        if path is None:
            raise OSError("no home folder to cache in")
        path.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        try:
            private = tempfile.mkdtemp(prefix="cdpr-explorer-numba-")
        except OSError:
            return previous                 # numba's own choice, as without this module
        warnings.warn(f"numba cache folder {path}: {error}; compiling into {private} for "
                      "this process only", stacklevel=2)
        path = Path(private)
    config.CACHE_DIR = str(path)
    return previous


def restore(previous: str) -> None:
    """Give numba back the cache folder :func:`configure` found."""
    import numba.core.config as config

    config.CACHE_DIR = previous
