"""The session runner's :class:`~lff_learner.runner.World` in parameter space, in process.

Each trial takes its theta from the :class:`~.learner.ParameterLearner` (one draw per trial) and
runs it on a platform (:mod:`lff_sim_bridge.platforms`): a golf task in its Simulation, driven by
the task's controller exactly as the trial manager drives the sim bridge over DDS, or the
abstract platform. A kept trial is one bag (:func:`lff_common.bags.write_attempts_bag`): its
/lff/trial_parameters, /lff/trial_outcome and /lff/demo_info, and for a robot its
/joint_states and velocity commands; without a bag (experiments) the record alone keeps theta.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lff_common.bags import (DemoInfoData, JointStates, ParameterAttempt, TrialOutcomeData,
                             TrialParametersData, float64_multi_array_message, seconds_to_ns,
                             write_attempts_bag)
from lff_common.interfaces import VELOCITY_COMMANDS
from lff_learner.runner import SessionError, Verdict
from lff_learner.server import ModelSummary
from lff_learner.session import SessionSettings, TrialRecord
from lff_learner.stream import StreamSummary
from lff_sim_bridge.platforms import NO_ROBOT, Attempt, Platform

from .learner import PARAMETER_METHOD, ParameterLearner
from .sampling import Draw


def parameter_summary(commands: np.ndarray | None, period: float, stop_reason: str
                      ) -> StreamSummary:
    """A parameter trial's controller as a :class:`~lff_learner.stream.StreamSummary`:
    ``commands`` (T, m) [rad/s] sent every ``period`` [s] (None: no robot); exploration NaN
    (a parameter-space trial explores by its draw, not per command)."""
    n = 0 if commands is None else int(commands.shape[0])
    peak = float(np.linalg.norm(commands, axis=1).max()) if n else 0.0
    return StreamSummary(commands=n, skipped_states=0, duration=n * period,
                         mean_exploration=math.nan, max_exploration=math.nan,
                         mean_iterations=0.0, peak_speed=peak, stop_reason=stop_reason)


def trial_parameters(trial_id: int, settings: SessionSettings, names: tuple[str, ...],
                     draw: Draw, stamp: float = 0.0) -> TrialParametersData:
    """The /lff/trial_parameters of a drawn trial."""
    return TrialParametersData(trial_id=trial_id, task=settings.task, names=names,
                               values=draw.value, source=f"{PARAMETER_METHOD} {settings.model}",
                               proposals=draw.proposals, stamp=stamp)


@dataclass
class _Run:
    """One in-process parameter trial, to keep in a bag or in memory."""

    verdict: Verdict
    summary: StreamSummary
    stop_reason: str
    attempt: Attempt
    parameters: TrialParametersData
    bag: Path | None

    def keep(self, info: DemoInfoData, outcome: TrialOutcomeData) -> TrialRecord:
        robot = self.attempt.robot
        if self.bag is not None:
            record = ParameterAttempt(self.parameters, outcome)
            if robot is None:
                write_attempts_bag(self.bag, info, [record])
            else:
                states = JointStates(names=list(robot.names), stamps=robot.stamps,
                                     positions=robot.positions)
                commands = [(seconds_to_ns(t), float64_multi_array_message(c))
                            for t, c in zip(robot.stamps, robot.commands)]
                write_attempts_bag(self.bag, dataclasses.replace(info, joints=robot.controlled),
                                   [record], joint_states=states,
                                   extra={VELOCITY_COMMANDS: commands})
        return TrialRecord(trial_id=outcome.trial_id, bag_path=outcome.bag_path,
                           success=outcome.success, failure_mode=outcome.failure_mode,
                           reward=outcome.reward, grade=outcome.grade,
                           label_source=outcome.label_source, duration=outcome.duration,
                           note=outcome.note, parameters=tuple(self.parameters.values.tolist()))

    def discard(self) -> None:
        pass


class PlatformWorld:
    """The World of in-process parameter-space sessions (module notes).

    Parameters
    ----------
    platform : where theta runs
    learner : where theta comes from
    """

    def __init__(self, platform: Platform, learner: ParameterLearner) -> None:
        self.platform, self.learner = platform, learner

    def run_trial(self, trial_id: int, settings: SessionSettings, model: ModelSummary,
                  bag: Path | None) -> _Run:
        if settings.task != self.platform.name:
            raise SessionError(f"the platform is {self.platform.name}, the session's task "
                               f"{settings.task}")
        draw = self.learner.draw(trial_id, settings.seed)
        attempt = self.platform.attempt(draw.value, record=bag is not None)
        outcome = attempt.outcome
        verdict = Verdict(success=outcome.success, failure_mode=outcome.failure_mode,
                          reward=outcome.reward, note=outcome.note, duration=outcome.time,
                          stamp=outcome.time, robot=self.platform.robot)
        robot = attempt.robot
        reason = ("no robot: the platform judged theta" if self.platform.robot == NO_ROBOT
                  else "the task's verdict (the controller's motion ended)")
        period = float(robot.stamps[1] - robot.stamps[0]) if robot is not None else 0.0
        summary = parameter_summary(None if robot is None else robot.commands, period, reason)
        return _Run(verdict, summary, reason, attempt,
                    trial_parameters(trial_id, settings, self.platform.space.names, draw), bag)

    def recover(self) -> None:
        pass
