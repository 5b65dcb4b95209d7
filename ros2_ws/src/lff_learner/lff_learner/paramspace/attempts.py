"""A person's attempts at a parameter-space task, from their bags ([GB12] Sect. 7).

A player's bag (:mod:`lff_common.bags.attempts`) holds every attempt they made, the last one
their success. The models are built from the failures only: [GB12] "neglecting the last,
successful attempt", so every attempt before the first success, in the order made.
"""
from __future__ import annotations

from dataclasses import dataclass
from os import PathLike
from typing import Sequence

import numpy as np

from lff_common.bags import AttemptsBag, read_attempts_bag
from lff_sim_bridge.parameter_task import ParameterSpace


@dataclass(frozen=True, eq=False)
class Attempts:
    """The attempts of one or more bags, in order.

    Attributes
    ----------
    failures : the failed attempts before each bag's first success, shape (S, P)
    successes : each bag's successful attempt (if it has one), shape (n, P)
    bags : the bags read
    """

    failures: np.ndarray
    successes: np.ndarray
    bags: tuple[AttemptsBag, ...]


def read_attempts(paths: Sequence[str | PathLike[str]], task: str, space: ParameterSpace
                  ) -> Attempts:
    """The attempts at ``task`` in the bags ``paths`` (module notes), checked against the task.

    Raises
    ------
    ValueError
        no bag, a bag of another task, parameters other than the space's names, or values
        outside its box (BagError, a ValueError, for an unreadable bag)
    """
    if not paths:
        raise ValueError("no bag of attempts given")
    failures, successes, bags = [], [], []
    for path in paths:
        bag = read_attempts_bag(path)
        if bag.info.task != task:
            raise ValueError(f"{path}: attempts at {bag.info.task!r}, the session's task is "
                             f"{task!r}")
        for attempt in bag.attempts:
            if attempt.parameters.names != space.names:
                raise ValueError(f"{path}: parameters ({', '.join(attempt.parameters.names)}) "
                                 f"are not {task}'s ({', '.join(space.names)})")
            theta = space.check(attempt.parameters.values,
                                f"{path}: trial {attempt.parameters.trial_id}")
            if attempt.outcome.success:
                successes.append(theta)
                break
            failures.append(theta)
        bags.append(bag)
    p = space.dimension
    return Attempts(np.array(failures).reshape(-1, p), np.array(successes).reshape(-1, p),
                    tuple(bags))
