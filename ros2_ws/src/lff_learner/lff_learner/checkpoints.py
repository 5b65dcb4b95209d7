"""Numbered model checkpoints in a directory: every fit and update is kept, the newest resumes.

Files are ``model_<n>.npz`` with a sequence number that grows with every save, each written
atomically by :meth:`~lff_learner.model.LearnedModel.save` (temporary file, fsync, rename), so a
crash leaves either the previous newest checkpoint or the new one, never half a file. ROS-free.
"""
from __future__ import annotations

import re
from os import PathLike
from pathlib import Path

from lff_common.atomic import remove_stale_temporaries

from .model import LearnedModel

_NAME = re.compile(r"^model_(\d{6,})\.npz$")


class CheckpointStore:
    """The checkpoints of one model directory.

    Parameters
    ----------
    directory : where checkpoints live (created on the first save)
    """

    def __init__(self, directory: str | PathLike[str]) -> None:
        self.directory = Path(directory).expanduser()

    def paths(self) -> list[Path]:
        """Checkpoint files, oldest first."""
        if not self.directory.is_dir():
            return []
        numbered = [(int(m.group(1)), p) for p in self.directory.iterdir()
                    if (m := _NAME.match(p.name))]
        return [p for _, p in sorted(numbered)]

    def save(self, model: LearnedModel) -> Path:
        """Write ``model`` as the newest checkpoint; returns its path.

        Raises
        ------
        OSError
            the directory cannot be created or written
        """
        self.directory.mkdir(parents=True, exist_ok=True)
        existing = self.paths()
        number = int(_NAME.match(existing[-1].name).group(1)) + 1 if existing else 1
        path = self.directory / f"model_{number:06d}.npz"
        model.save(path)
        return path

    def latest(self) -> tuple[Path | None, LearnedModel | None, list[str]]:
        """The newest readable checkpoint. The temporary files of saves that were killed are
        removed first.

        Returns
        -------
        path, model, problems : the checkpoint and its model (None, None when there is no
            readable one); ``problems`` lists newer checkpoints that could not be read (each
            "<path>: <reason>") and the temporary files removed, so a caller can say what it
            skipped
        """
        problems = [f"{path}: the temporary file of an unfinished save, removed"
                    for path in remove_stale_temporaries(self.directory)]
        for path in reversed(self.paths()):
            try:
                return path, LearnedModel.load(path), problems
            except ValueError as exc:
                problems.append(str(exc))
        return None, None, problems
