"""One writer per output folder: an exclusive lock on a file in it.

:func:`lock_folder` opens ``FOLDER/NAME`` (by default :data:`FOLDER_LOCK`, the
one name every writer — ``simulate``'s run, a sweep — locks, so that they
exclude each other too) and takes an exclusive advisory lock on it (``flock``;
the kernel releases it when its holder exits, even by SIGKILL), then writes
the holder (``WRITER: pid P on HOST``) into it.  A second writer of the same
folder is refused with :class:`FolderInUseError` naming the holder and what
it is.  Released, the lock file is removed (before its lock is let go, so
that no writer waits on a name that is gone); one left by a killed process
holds no lock and is taken over.

The lock file is opened without following a link (``O_NOFOLLOW``) and must be
a regular file with one name: a symbolic link, a hard link to another file,
a FIFO or a device in its place is refused, so taking the lock (which
rewrites the file) never writes anywhere else.
"""

from __future__ import annotations

import os
import platform
from pathlib import Path

from ..errors import FolderInUseError
from .files import open_plain_file

__all__ = ["FOLDER_LOCK", "FolderLock", "lock_folder"]

#: The lock file of every writer of an output folder.
FOLDER_LOCK = "writer.lock"


class FolderLock:
    """A held folder lock (:func:`lock_folder`); a context manager that releases it."""

    def __init__(self, path: Path, fh):
        self.path, self._fh = path, fh

    def release(self) -> None:
        """Remove the lock file and let the lock go (idempotent)."""
        if self._fh is not None:
            self.path.unlink(missing_ok=True)
            self._fh.close()
            self._fh = None

    def __enter__(self) -> FolderLock:
        return self

    def __exit__(self, *exc) -> None:
        self.release()


def lock_folder(folder, name: str = FOLDER_LOCK, writer: str = "run") -> FolderLock:
    """Hold ``folder/name`` exclusively.

    Parameters
    ----------
    folder : str or Path
        An existing folder.
    name : str, optional
        The lock file's name in it (default :data:`FOLDER_LOCK`).
    writer : str, optional
        What writes the folder (``"run"``, ``"sweep"``), recorded in the lock
        file for the message another writer gets.

    Returns
    -------
    FolderLock
        Held until released (or the ``with`` block ends, or the process ends).

    Raises
    ------
    FolderInUseError
        Another process holds the lock; the message names it.
    OSError
        The lock file is a link, a hard link to another file, or not a regular
        file; the message names it and what it is.
    """
    path = Path(folder) / name
    for _ in range(3):  # the holder removed the file between our open and our lock: again
        fh = _open(path)
        try:
            import fcntl

            try:
                fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                kind, _, holder = fh.read(200).strip().rpartition(": ")
                raise FolderInUseError(
                    f"{str(Path(folder))!r} is being written by another {kind or 'process'} "
                    f"({holder or 'its holder unknown'}); wait for it to finish, or give "
                    "another output folder"
                ) from None
            if not _same_file(path, fh):
                fh.close()
                continue
            fh.truncate(0)
            fh.write(f"{writer}: pid {os.getpid()} on {platform.node()}\n")
            fh.flush()
        except BaseException:
            fh.close()
            raise
        return FolderLock(path, fh)
    raise FolderInUseError(f"{str(Path(folder))!r}: its lock file {name!r} keeps being replaced")


def _open(path: Path):
    """``path`` opened for reading and writing, created if absent (:func:`open_plain_file`)."""
    fd = open_plain_file(path, os.O_RDWR | os.O_CREAT, "lock")
    return os.fdopen(fd, "r+", encoding="utf-8")


def _same_file(path: Path, fh) -> bool:
    """Whether ``path`` still names the file open as ``fh``."""
    try:
        st = path.lstat()
    except FileNotFoundError:
        return False
    mine = os.fstat(fh.fileno())
    return (st.st_dev, st.st_ino) == (mine.st_dev, mine.st_ino)
