"""The kernels' decorator: numba's ``njit(cache=True)``, cached per version of the kernels' sources.

numba's on-disk cache checks only the decorated function's own file: a
kernel that inlines or calls a function of another module loads its old
machine code after that module changed, so an updated install would run the
old arithmetic without a word.  Every kernel of the package is therefore
decorated by :func:`njit` here, which caches into a folder named after a
hash of all the kernel modules' sources (:data:`SOURCES`):

* ``$NUMBA_CACHE_DIR/cartesian_smc-<hash>`` when that variable is set;
* else ``$XDG_CACHE_HOME/cartesian_smc/numba-<hash>`` (``~/.cache`` without it).

A folder that cannot be created leaves numba its own choice (beside the
sources, or its user-wide cache).  numba's setting is changed only while a
kernel is decorated and restored after, so functions of one's own keep
theirs.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba
from numba.core import config

__all__ = ["SOURCES", "FOLDER", "source_hash", "njit"]

_PACKAGE = Path(__file__).resolve().parents[2]

#: The modules the compiled kernels are made of: every kernel, and what it inlines or calls.
SOURCES = tuple(sorted([
    *(_PACKAGE / "numerics" / "kernels").glob("*.py"),
    *(_PACKAGE / "control").glob("*_kernels.py"),
]))


def source_hash(paths) -> str:
    """The first 16 hex digits of the SHA-256 of the files' names and bytes, in order."""
    digest = hashlib.sha256()
    for path in paths:
        path = Path(path)
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()[:16]


def _folder():
    """The cache folder of the module docstring, created; None where it cannot be."""
    tag = source_hash(SOURCES)
    if config.CACHE_DIR:
        folder = Path(config.CACHE_DIR) / f"cartesian_smc-{tag}"
    else:
        base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
        folder = Path(base) / "cartesian_smc" / f"numba-{tag}"
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    return str(folder) if os.access(folder, os.W_OK) else None


#: Where the kernels are cached (None: numba's own choice, the folder could not be made).
FOLDER = _folder()


def njit(function=None, **options):
    """``numba.njit(cache=True, **options)`` with the cache in :data:`FOLDER`.

    Used bare (``@njit``) or with options (``@njit(inline="always")``).
    """

    def decorate(f):
        previous = config.CACHE_DIR
        if FOLDER is not None:  # numba picks a kernel's cache folder when it is decorated
            config.CACHE_DIR = FOLDER
        try:
            return numba.njit(cache=True, **options)(f)
        finally:
            config.CACHE_DIR = previous

    return decorate if function is None else decorate(function)
