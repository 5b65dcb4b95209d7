"""The one error every bag operation raises."""
from __future__ import annotations

from os import PathLike
from pathlib import Path


class BagError(ValueError):
    """A bag that cannot be written or read as a demonstration or trial.

    ``str(error)`` reads ``"<path>: <reason>"``: the learner node hands it back verbatim
    (FitModel.message), so it always names the file and what is wrong with it.

    Parameters
    ----------
    path : the bag directory (or the file inside it) at fault
    reason : what is wrong, e.g. ``"no messages on /joint_states"``

    Attributes
    ----------
    path : Path
    reason : str
    """

    def __init__(self, path: str | PathLike[str], reason: str) -> None:
        self.path = Path(path)
        self.reason = reason
        super().__init__(f"{self.path}: {reason}")

    def __reduce__(self):
        # Keeps the exception picklable (multiprocessing, pytest-xdist) with its two arguments.
        return type(self), (self.path, self.reason)
