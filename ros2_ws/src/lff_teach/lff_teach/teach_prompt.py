"""The teach node's interactive prompt (``interactive:=true``): one letter per command on stdin.

    s [success|failure [failure_mode]]   start recording (optionally labelled)
    x                                    stop and keep the demonstration
    l success|failure [failure_mode]     label the last kept demonstration
    q                                    quit (a recording in progress is stopped and kept)
    h                                    this help
"""
from __future__ import annotations

from dataclasses import dataclass

HELP = "\n".join(line.strip() for line in __doc__.splitlines()[2:] if line.strip())
PROMPT = "teach [s/x/l/q/h]> "
COMMANDS = {"s": "start", "x": "stop", "l": "label", "q": "quit", "h": "help", "?": "help"}


@dataclass(frozen=True)
class Command:
    """A parsed prompt line.

    Attributes
    ----------
    action : ``"start"``, ``"stop"``, ``"label"``, ``"quit"``, ``"help"`` or ``""`` (blank line)
    label : ``"success"``, ``"failure"`` or ``""`` (start without a label)
    failure_mode : the failure kind, with label ``"failure"`` only
    """

    action: str
    label: str = ""
    failure_mode: str = ""


def parse_command(line: str) -> Command:
    """One prompt line as a :class:`Command`.

    Raises
    ------
    ValueError
        an unknown command, a missing or unknown label, a failure mode without ``failure``, or
        extra words; the message says what was expected
    """
    words = line.split()
    if not words:
        return Command("")
    action = COMMANDS.get(words[0].lower())
    if action is None:
        raise ValueError(f"unknown command {words[0]!r}; commands:\n{HELP}")
    arguments = words[1:]
    if action in ("stop", "quit", "help"):
        if arguments:
            raise ValueError(f"{words[0]} takes no arguments, got {' '.join(arguments)!r}")
        return Command(action)
    if not arguments:
        if action == "label":
            raise ValueError("label needs success or failure: l success | l failure [mode]")
        return Command(action)
    label, *rest = arguments
    if label not in ("success", "failure"):
        raise ValueError(f"the label must be success or failure, got {label!r}")
    if len(rest) > (1 if label == "failure" else 0):
        raise ValueError(f"{label} takes {'one failure mode' if label == 'failure' else 'nothing'}"
                         f" after it, got {' '.join(rest)!r}")
    return Command(action, label, rest[0] if rest else "")
