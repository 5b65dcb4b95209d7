"""Option values the learning experiments share: name lists and the training sets."""
from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from .experiment import ExperimentError


def names(text: str, option: str, known: tuple[str, ...]) -> list[str]:
    """The comma-separated names of ``text``, each one of ``known``, none twice.

    Raises
    ------
    ExperimentError
        an empty list, an unknown or a repeated name (the message names ``option``)
    """
    listed = [part.strip() for part in text.split(",") if part.strip()]
    unknown = [n for n in listed if n not in known]
    if not listed or unknown or len(set(listed)) != len(listed):
        raise ExperimentError(f"option {option!r} must list distinct names of "
                              f"{', '.join(known)}, got {text!r}")
    return listed


def bags_dir(text: str) -> Path:
    """The ``bags_dir`` option: ``text``, or ``$LFF_ROOT/bags`` when empty."""
    if text:
        return Path(text).expanduser().resolve()
    if "LFF_ROOT" not in os.environ:
        raise ExperimentError("option 'bags_dir' is empty and $LFF_ROOT is not set (source "
                              "env.sh, or give --option bags_dir=DIR)")
    return Path(os.environ["LFF_ROOT"]) / "bags"


def chosen_sets(options: dict[str, Any], task: str) -> dict[str, list[str]]:
    """The training sets of ``task`` the ``sets`` and ``bags_dir`` options pick: set name ->
    its bag directories.

    Raises
    ------
    ExperimentError
        no bags for ``task``, or a set it does not have (the message lists its sets)
    """
    from lff_common.bags.sets import training_sets

    root = bags_dir(options["bags_dir"])
    try:
        sets = training_sets(root, task)
    except ValueError as exc:
        raise ExperimentError(str(exc)) from None
    wanted = [s.strip() for s in options["sets"].split(",") if s.strip()] or list(sets)
    missing = [s for s in wanted if s not in sets]
    if missing:
        raise ExperimentError(f"option 'sets': {task} has no set {', '.join(missing)}; it has "
                              f"{', '.join(sets)}")
    return {name: [str(b) for b in sets[name]] for name in wanted}
