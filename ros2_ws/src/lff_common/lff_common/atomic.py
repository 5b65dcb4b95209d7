"""Files that appear whole or not at all, and survive a power loss once they have appeared.

:func:`atomic_write` writes a file under a temporary name, flushes it to the disk and renames
it into place, then flushes the directory, so after a crash the name holds either the old
content or the new one, never part of a file. A write killed before its rename leaves its
temporary file; :func:`remove_stale_temporaries` takes those away (the learner and the session
directory call it when they open their directory). Files get the permissions of the process's
umask, like any other file it creates (0644 under the usual 022).
"""
from __future__ import annotations

import os
import re
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Iterator

_TEMPORARY = re.compile(r"^\..+\.[a-z0-9_]{8}\.tmp$")


def fsync_directory(path: Path) -> None:
    """Flush a directory's entries (a rename into it, a new file) to the disk."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def fsync_tree(path: Path) -> None:
    """Flush every file and directory under ``path`` (and ``path``) to the disk."""
    for root, _, files in os.walk(path):
        for name in files:
            fd = os.open(Path(root) / name, os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)
        fsync_directory(Path(root))


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_write(path: Path, mode: str = "w") -> Iterator[IO]:
    """Open a temporary file beside ``path``; on leaving the block flush, fsync and rename it
    to ``path`` and fsync the directory. An exception in the block removes the temporary file
    and leaves ``path`` as it was.

    Parameters
    ----------
    path : the file to write; its directory must exist
    mode : "w" (text) or "wb" (binary)
    """
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, 0o666 & ~_umask())  # mkstemp makes it private (0600)
        with os.fdopen(fd, mode) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
        fsync_directory(path.parent)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def remove_stale_temporaries(directory: Path) -> list[Path]:
    """Remove the temporary files of :func:`atomic_write` calls that were killed before their
    rename; returns what was removed. Only for a directory no other process writes now."""
    if not directory.is_dir():
        return []
    stale = sorted(p for p in directory.iterdir() if p.is_file() and _TEMPORARY.match(p.name))
    for path in stale:
        path.unlink(missing_ok=True)
    return stale
