"""Parameter-space attempts in a bag: a player's attempts, or one robot trial of a session.

A parameter-space trial is set by one vector theta ([GB12] Sect. 6); its bag holds, per attempt,
one /lff/trial_parameters (lff_msgs/TrialParameters: theta) and one /lff/trial_outcome
(lff_msgs/TrialOutcome: how it ended) with the same ``trial_id``, and one /lff/demo_info with
the label of the whole. Two kinds:

- a player's bag (DemoInfo.kind ``"attempts"``): every attempt of one person at one task, in
  order, the last one the success (a player tries until they succeed); no joint states (a
  person chose theta, no robot moved);
- a robot trial's bag (kind ``"trial"``): one attempt, beside the robot's /joint_states (and the
  commands) as recorded while it ran theta.
"""
from __future__ import annotations

from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import Any, Sequence

from lff_common.bags.errors import BagError
from lff_common.bags.layout import (DEMO_INFO_TOPIC, DEMO_INFO_TYPE, TRIAL_OUTCOME_TOPIC,
                                   TRIAL_OUTCOME_TYPE, TRIAL_PARAMETERS_TOPIC,
                                   TRIAL_PARAMETERS_TYPE)
from lff_common.bags.messages import (demo_info_data, demo_info_message, seconds_to_ns,
                                     trial_outcome_data, trial_outcome_message,
                                     trial_parameters_data, trial_parameters_message)
from lff_common.bags.reader import read_bag
from lff_common.bags.recorder import QOS_LATCHED, BagRecorder, write_demo_bag
from lff_common.bags.records import (DemoInfoData, JointStates, TrialOutcomeData,
                                     TrialParametersData)


@dataclass(frozen=True, eq=False)
class ParameterAttempt:
    """One attempt: its parameters and its outcome (the same ``trial_id``)."""

    parameters: TrialParametersData
    outcome: TrialOutcomeData

    def __post_init__(self) -> None:
        if not isinstance(self.parameters, TrialParametersData):
            raise ValueError(f"parameters must be a TrialParametersData, got "
                             f"{type(self.parameters).__name__}")
        if not isinstance(self.outcome, TrialOutcomeData):
            raise ValueError(f"outcome must be a TrialOutcomeData, got "
                             f"{type(self.outcome).__name__}")
        if self.parameters.trial_id != self.outcome.trial_id:
            raise ValueError(f"the parameters of trial {self.parameters.trial_id} cannot go "
                             f"with the outcome of trial {self.outcome.trial_id}")


@dataclass(frozen=True, eq=False)
class AttemptsBag:
    """A bag of parameter-space attempts (module notes).

    Attributes
    ----------
    path : the bag directory
    info : its /lff/demo_info
    attempts : in trial order
    """

    path: Path
    info: DemoInfoData
    attempts: tuple[ParameterAttempt, ...]


def write_attempts_bag(path: str | PathLike[str], info: DemoInfoData,
                       attempts: Sequence[ParameterAttempt], *,
                       joint_states: JointStates | None = None,
                       extra: dict[str, list[tuple[int, Any]]] | None = None,
                       overwrite: bool = False) -> Path:
    """Write a bag of parameter-space attempts.

    Parameters
    ----------
    path : bag directory to create
    info : the label; every attempt's task must be ``info.task``
    attempts : at least one, trial ids strictly increasing
    joint_states : the robot's states while a robot trial ran (None: a player's attempts)
    extra : more topics, as :func:`~lff_common.bags.write_demo_bag` takes them (e.g. the
        velocity commands); only with ``joint_states``
    overwrite : replace an existing bag

    Returns
    -------
    Path
        the bag directory

    Raises
    ------
    ValueError
        inconsistent input (BagError for bag-level problems)
    """
    if not isinstance(info, DemoInfoData):
        raise ValueError(f"info must be a DemoInfoData, got {type(info).__name__}")
    attempts = list(attempts)
    if not attempts:
        raise ValueError("attempts must hold at least one attempt")
    previous = 0
    for attempt in attempts:
        if not isinstance(attempt, ParameterAttempt):
            raise ValueError(f"attempts must hold ParameterAttempts, got "
                             f"{type(attempt).__name__}")
        if attempt.parameters.task != info.task or attempt.outcome.task != info.task:
            raise ValueError(f"attempt {attempt.parameters.trial_id} is of task "
                             f"{attempt.parameters.task!r}, the bag of {info.task!r}")
        if attempt.parameters.trial_id <= previous:
            raise ValueError(f"trial ids must increase, got {attempt.parameters.trial_id} "
                             f"after {previous}")
        previous = attempt.parameters.trial_id
    entries = {TRIAL_PARAMETERS_TOPIC: [], TRIAL_OUTCOME_TOPIC: []}
    for attempt in attempts:
        entries[TRIAL_PARAMETERS_TOPIC].append(
            (seconds_to_ns(attempt.parameters.stamp), trial_parameters_message(attempt.parameters)))
        entries[TRIAL_OUTCOME_TOPIC].append(
            (seconds_to_ns(attempt.outcome.stamp), trial_outcome_message(attempt.outcome)))
    if joint_states is not None:
        return write_demo_bag(path, joint_states, info, extra={**(extra or {}), **entries},
                              overwrite=overwrite)
    if extra:
        raise ValueError("extra topics go with joint_states (a robot trial)")
    end = max(t for topic in entries.values() for t, _ in topic)
    with BagRecorder(path, overwrite=overwrite) as bag:
        bag.add_topic(TRIAL_PARAMETERS_TOPIC, TRIAL_PARAMETERS_TYPE, qos=QOS_LATCHED)
        bag.add_topic(TRIAL_OUTCOME_TOPIC, TRIAL_OUTCOME_TYPE, qos=QOS_LATCHED)
        bag.add_topic(DEMO_INFO_TOPIC, DEMO_INFO_TYPE, qos=QOS_LATCHED)
        for params, outcome in zip(entries[TRIAL_PARAMETERS_TOPIC], entries[TRIAL_OUTCOME_TOPIC]):
            bag.write_message(TRIAL_PARAMETERS_TOPIC, *params)
            bag.write_message(TRIAL_OUTCOME_TOPIC, *outcome)
        bag.write_message(DEMO_INFO_TOPIC, end, demo_info_message(info))
    return Path(path)


def read_attempts_bag(path: str | PathLike[str]) -> AttemptsBag:
    """Read a bag of parameter-space attempts.

    Raises
    ------
    BagError
        unreadable bag, no /lff/demo_info or /lff/trial_parameters message, or parameters
        without an outcome of the same trial id (or the reverse)
    """
    path = Path(path)
    contents = read_bag(path, topics=[DEMO_INFO_TOPIC, TRIAL_PARAMETERS_TOPIC,
                                      TRIAL_OUTCOME_TOPIC])
    info = demo_info_data(contents.on(DEMO_INFO_TOPIC)[-1][1])
    parameter_messages = contents.on(TRIAL_PARAMETERS_TOPIC)
    outcome_messages = contents.on(TRIAL_OUTCOME_TOPIC)
    try:
        parameters = [trial_parameters_data(m) for _, m in parameter_messages]
        outcomes = {o.trial_id: o for o in (trial_outcome_data(m) for _, m in outcome_messages)}
        if sorted(outcomes) != sorted(p.trial_id for p in parameters):
            raise ValueError(f"parameters of trials {[p.trial_id for p in parameters]} but "
                             f"outcomes of trials {sorted(outcomes)}")
        attempts = tuple(ParameterAttempt(p, outcomes[p.trial_id])
                         for p in sorted(parameters, key=lambda p: p.trial_id))
    except ValueError as exc:
        raise BagError(path, f"not a bag of parameter-space attempts: {exc}") from None
    return AttemptsBag(path=path, info=info, attempts=attempts)
