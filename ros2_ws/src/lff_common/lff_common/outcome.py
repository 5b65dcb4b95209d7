"""How a program ended, as data: a session's status and every executable's exit code. ROS-free.

Every executable of the project exits with an :class:`ExitCode`; a learning session's result
carries a :class:`SessionStatus` (lff_msgs/action/RunSession's ``status`` constants have the same
values), and :func:`exit_code` maps one to the other, so ``make demo``, ``trial_manager
autostart:=true`` and a script driving the action agree on what a session's end means.
"""
from __future__ import annotations

import enum


class ExitCode(enum.IntEnum):
    """Exit status of every executable."""

    DONE = 0
    """The job was done as intended (a session that succeeded, a demonstration recorded)."""
    NOT_AS_INTENDED = 1
    """The job ran, but its result is not the intended one (no success within the budget)."""
    NOT_DONE = 2
    """The job could not be done: invalid parameters, a peer missing or refusing."""
    INTERRUPTED = 130
    """A job stopped by Ctrl-C (SIGINT) or cancelled before it was done (a session, a
    demonstration); a node that serves until it is stopped exits DONE on Ctrl-C."""


class SessionStatus(enum.IntEnum):
    """How a learning session ended (RunSession.Result.status)."""

    SUCCEEDED = 1
    """A trial succeeded."""
    NO_SUCCESS = 2
    """The trial budget was spent without a success."""
    FAILED = 3
    """The session could not run or go on (bad goal, demonstrations that do not fit, a node
    that stayed away, an I/O error)."""
    CANCELLED = 4
    """The session was cancelled (its trials so far are kept and it can be resumed)."""


_EXIT_CODES = {SessionStatus.SUCCEEDED: ExitCode.DONE,
               SessionStatus.NO_SUCCESS: ExitCode.NOT_AS_INTENDED,
               SessionStatus.FAILED: ExitCode.NOT_DONE,
               SessionStatus.CANCELLED: ExitCode.INTERRUPTED}


def exit_code(status: int | SessionStatus) -> ExitCode:
    """The exit code of a program whose job was a session that ended with ``status``.

    Raises
    ------
    ValueError
        ``status`` is not a :class:`SessionStatus` value
    """
    try:
        return _EXIT_CODES[SessionStatus(status)]
    except ValueError:
        raise ValueError(f"status must be one of {', '.join(f'{s.value} ({s.name})' for s in SessionStatus)}, got {status!r}") from None
