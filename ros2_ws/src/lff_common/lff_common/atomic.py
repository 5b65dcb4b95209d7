"""Files that appear whole or not at all: checkpoints and session records survive a crash."""
from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Iterator


@contextmanager
def atomic_write(path: Path, mode: str = "w") -> Iterator[IO]:
    """Open a temporary file beside ``path``; on leaving the block flush, fsync and rename it
    to ``path``. An exception in the block removes the temporary file and leaves ``path`` as
    it was.

    Parameters
    ----------
    path : the file to write; its directory must exist
    mode : "w" (text) or "wb" (binary)
    """
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, mode) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
