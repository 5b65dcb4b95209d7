"""The session runner's World in parameter space over DDS: one theta per trial on the sim
bridge node ([GB12] Sect. 6-7).

A trial draws its theta from the :class:`~lff_learner.paramspace.learner.ParameterLearner`,
resets the sim with it (lff_msgs/ResetSim ``parameters``: the golf task places the ball and sets
the putter down at it), then answers every new joint state of the lockstep sim with the task
controller's next command (:class:`ControllerStream`, on the trial manager's internal node: the
same commands, period by period, as an in-process trial), zero once the stroke is over, until
the sim's verdict. The trial's bag records /joint_states, the commands, its
/lff/trial_parameters, /lff/demo_info and /lff/trial_outcome.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
from std_msgs.msg import Float64MultiArray

from lff_common.bags import (DEMO_INFO_TOPIC, DEMO_INFO_TYPE, FLOAT64_MULTI_ARRAY_TYPE,
                             JOINT_STATE_TYPE, JOINT_STATES_TOPIC, QOS_LATCHED,
                             QOS_SENSOR_DATA, TRIAL_OUTCOME_TOPIC, TRIAL_OUTCOME_TYPE,
                             TRIAL_PARAMETERS_TOPIC, TRIAL_PARAMETERS_TYPE, BagRecorder,
                             DemoInfoData, TrialOutcomeData, TrialParametersData,
                             trial_parameters_message)
from lff_learner.paramspace.learner import ParameterLearner
from lff_learner.paramspace.world import parameter_summary, trial_parameters
from lff_learner.ros.session_io import DdsTrialRun, SessionIo, _ns, _seconds
from lff_learner.runner import SessionError, Verdict
from lff_learner.server import ModelSummary
from lff_learner.session import SessionSettings, TrialRecord
from lff_msgs.msg import TrialOutcome
from lff_msgs.srv import ResetSim
from lff_sim_bridge.parameter_task import ParameterTask
from lff_sim_bridge.task import get_task


class ControllerStream:
    """Answers each new state of one trial with its task's controller command (lockstep).

    Called by the io node, under its lock, with every state. Until :meth:`begin` gives the
    trial's start stamp it only remembers the newest state (the sim publishes the start state
    during its reset, possibly before the reset's answer arrives); from then on the k-th distinct
    stamp from the start gets ``command(k)``, and a state published again (a lockstep sim that
    did not hear the command) gets the same command again.

    Parameters
    ----------
    io : the internal node (its recorder records the start state when it came early)
    task : the task, its parameters set to the trial's theta
    period : the sim's control period [s]
    """

    def __init__(self, io: SessionIo, task: ParameterTask, period: float) -> None:
        self.io, self.task, self.period = io, task, period
        self.start: int | None = None
        self.latest: tuple[int, bytes] | None = None
        self.answered: int | None = None
        self.commands: list[np.ndarray] = []
        self.resent = 0
        self.stamps: list[int] = []
        self._publish = io.command_publisher().publish

    def begin(self, start_ns: int) -> None:
        """The trial's start stamp is known; answer the start state if it is already here."""
        self.start = start_ns
        if self.latest is not None and self.latest[0] == start_ns:
            stamp, data = self.latest
            io = self.io
            if io.recorder is not None and io.window.accept(stamp):
                io.recorder.write(JOINT_STATES_TOPIC, stamp, data)
            self(stamp, data)

    def __call__(self, stamp: int, data: bytes) -> None:
        self.latest = (stamp, data)
        if self.start is None or stamp < self.start:
            return
        if stamp == self.answered:
            self.resent += 1
        else:
            self.answered = stamp
            self.stamps.append(stamp)
            self.commands.append(self.task.command(len(self.commands), self.period))
        self._publish(Float64MultiArray(data=self.commands[-1].tolist()))

    def spacing_error(self) -> str:
        """"" when consecutive states were one control period apart, else what was seen."""
        steps = np.diff(self.stamps)
        expected = round(self.period * 1e9)
        if steps.size and np.any(steps != expected):
            return (f"the sim's states are {int(np.median(steps))} ns apart, the trial "
                    f"manager's control_rate gives {expected} ns: set control_rate to the "
                    "sim's rate")
        return ""


@dataclass
class DdsParameterRun(DdsTrialRun):
    """A parameter-space trial the sim has judged, its bag still open."""

    parameters: TrialParametersData | None = None
    joints: tuple[str, ...] = ()

    def keep(self, info: DemoInfoData, outcome: TrialOutcomeData) -> TrialRecord:
        self.recorder.write_message(TRIAL_PARAMETERS_TOPIC, _ns(self.parameters.stamp),
                                    trial_parameters_message(self.parameters))
        record = super().keep(dataclasses.replace(info, joints=self.joints), outcome)
        return dataclasses.replace(record,
                                   parameters=tuple(self.parameters.values.tolist()))


class DdsParameterWorld:
    """The runner's World of parameter-space sessions over DDS (module notes).

    Parameters
    ----------
    io : the trial manager's internal node
    learner : where each trial's theta comes from
    robot : the robot stored in trial bags ("": the sim's report)
    publish : publishes a labelled outcome on the trial manager's ``~/trial_outcome``
    control_rate : the sim's control rate [Hz] (the controller's command period)
    """

    def __init__(self, io: SessionIo, learner: ParameterLearner, robot: str,
                 publish: Callable[[TrialOutcome], None], control_rate: float) -> None:
        self.io, self.learner, self.robot, self.publish = io, learner, robot, publish
        self.period = 1.0 / control_rate

    def run_trial(self, trial_id: int, settings: SessionSettings, model: ModelSummary,
                  bag: Path | None) -> DdsParameterRun:
        io = self.io
        draw = self.learner.draw(trial_id, settings.seed)
        task = get_task(settings.task)
        if not isinstance(task, ParameterTask):
            raise SessionError(f"task {settings.task} takes no parameters")
        task.set_parameters(draw.value)
        recorder = BagRecorder(bag, overwrite=False)
        for topic, msgtype, qos in (
                (JOINT_STATES_TOPIC, JOINT_STATE_TYPE, QOS_SENSOR_DATA),
                (io.config.command_topic, FLOAT64_MULTI_ARRAY_TYPE, QOS_SENSOR_DATA),
                (TRIAL_PARAMETERS_TOPIC, TRIAL_PARAMETERS_TYPE, QOS_LATCHED),
                (DEMO_INFO_TOPIC, DEMO_INFO_TYPE, QOS_LATCHED),
                (TRIAL_OUTCOME_TOPIC, TRIAL_OUTCOME_TYPE, QOS_LATCHED)):
            recorder.add_topic(topic, msgtype, qos=qos)
        stream = ControllerStream(io, task, self.period)
        io.record(recorder, 2**63 - 1)
        with io.lock:
            io.outcomes.pop(trial_id, None)
            io.controller = stream
        try:
            reset = io.call(io.reset, ResetSim.Request(
                task=settings.task, seed=settings.seed * 1000 + trial_id, trial_id=trial_id,
                parameters=draw.value.tolist()))
            if not reset.ok:
                raise SessionError(f"the sim refused the reset: {reset.message}")
            start = reset.stamp.sec * 1_000_000_000 + reset.stamp.nanosec
            with io.lock:
                io.window.start_ns = start
                stream.begin(start)
            io.wait(lambda: trial_id in io.outcomes, 60.0 + 20.0 * task.timeout,
                    "the sim's verdict", watch_learner=False)  # a watchdog, in wall time
            decided = io.outcomes[trial_id]
            io.wait(lambda: io.recorded(_seconds(decided.header.stamp)), 10.0,
                    "the trial's joint states up to its verdict", watch_learner=False)
        except BaseException:
            self._release()
            recorder.abort()
            raise
        self._release()
        error = stream.spacing_error()
        if error:
            recorder.abort()
            raise SessionError(error)
        verdict = Verdict(success=decided.success, failure_mode=decided.failure_mode,
                          reward=decided.reward, note=decided.note,
                          duration=_seconds(decided.duration),
                          stamp=_seconds(decided.header.stamp),
                          robot=self.robot or decided.robot or "unknown")
        reason = "the task's verdict (the controller's motion ended)"
        summary = dataclasses.replace(
            parameter_summary(np.array(stream.commands), self.period, reason),
            resent_commands=stream.resent)
        return DdsParameterRun(verdict, summary, reason, recorder, io, self.publish,
                               parameters=trial_parameters(trial_id, settings,
                                                           task.space.names, draw,
                                                           1e-9 * start),
                               joints=task.controlled_joints)

    def _release(self) -> None:
        with self.io.lock:
            self.io.controller = None
        self.io.record(None)

    def recover(self) -> None:
        """After a lost trial: nothing runs on its own here; wait for the sim to be back
        (SessionError when it stays away for ``node_timeout``)."""
        self._release()
        timeout = self.io.config.node_timeout
        if not self.io.reset.wait_for_service(timeout_sec=timeout):
            raise SessionError(f"{self.io.reset.srv_name} did not come back in {timeout:g} s")

