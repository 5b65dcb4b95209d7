"""One trial's velocity stream: a command per joint state, and when the stream ends. ROS-free.

The learner node and the in-process sessions run the same :class:`TrialStream`: it maps a
joint state's names to the model's joints (cached per name list), answers each new state once
(a lockstep sim waiting for a command publishes its state again with the same stamp), keeps the
trial's statistics, and applies the end rule of [GB11] Sect. III in the states' own time, so a
lockstep trial is deterministic.
"""
from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

from lff_learner.envelope import Envelope
from lff_learner.policy import PolicyInfo, VelocityPolicy

@dataclass(frozen=True)
class TrialEndRule:
    """When the learner's stream of a trial stops ([GB11] Sect. III, math.md §5).

    Attributes
    ----------
    max_duration : 1.5 x the longest demonstrated motion [s]
    min_speed : the commanded speed counts as "near zero" below this [rad/s]; only once the
        commands have been faster than twice this (a trial starting from rest is not over)
    settle_time : ... and only when it stays below for this long [s]: a motion that slows for
        an instant (the hand meeting an object) is not over either
    """

    max_duration: float
    min_speed: float = 0.05
    settle_time: float = 0.2

    def __post_init__(self) -> None:
        if not (self.max_duration > 0 and math.isfinite(self.max_duration)):
            raise ValueError(f"max_duration must be > 0 s, got {self.max_duration!r}")
        if not self.min_speed > 0:
            raise ValueError(f"min_speed must be > 0 rad/s, got {self.min_speed!r}")
        if not self.settle_time >= 0:
            raise ValueError(f"settle_time must be >= 0 s, got {self.settle_time!r}")


class TrialEndDetector:
    """Feeds on (time, commanded speed) and says when and why the stream should stop."""

    def __init__(self, rule: TrialEndRule) -> None:
        self.rule = rule
        self._start: int | None = None
        self._moved = False
        self._slow_since: int | None = None
        self._settle_ns = round(rule.settle_time * 1e9)
        self._max_ns = round(rule.max_duration * 1e9)

    def update(self, stamp_ns: int, speed: float) -> str | None:
        """None while the trial goes on, else the reason to stop.

        Parameters
        ----------
        stamp_ns : stamp of the state the command answers [ns] (sim time); times are measured
            from the first one in integer nanoseconds, so a trial whose clock started elsewhere
            (the sim node's clock runs on across trials) ends at the same step
        speed : norm of the commanded velocity [rad/s]
        """
        if self._start is None:
            self._start = stamp_ns
        if speed > 2.0 * self.rule.min_speed:
            self._moved = True
        if not (self._moved and speed < self.rule.min_speed):
            self._slow_since = None
        elif self._slow_since is None:
            self._slow_since = stamp_ns
        elif stamp_ns - self._slow_since >= self._settle_ns:
            return (f"the commanded speed stayed below {self.rule.min_speed:g} rad/s for "
                    f"{self.rule.settle_time:g} s")
        if stamp_ns - self._start >= self._max_ns:
            return (f"{self.rule.max_duration:.2f} s passed (1.5 x the longest "
                    "demonstration)")
        return None


@dataclass(frozen=True)
class StreamSummary:
    """What one trial's stream did (the content of lff_msgs/TrialSummary).

    Attributes
    ----------
    commands : velocity commands computed (one per new joint state)
    skipped_states : joint states that got no command (a joint missing, non-finite positions)
    duration : span of the states answered [s] (their stamps)
    mean_exploration, max_exploration : exploration eps over the commands
    mean_iterations : optimiser iterations per command
    peak_speed : largest commanded speed (norm) [rad/s]
    stop_reason : why the stream ended
    peak_limit_fraction : largest |v_i| / velocity limit_i the policy asked for (the commands
        sent never exceed 1: larger ones were scaled down); 0 without limits
    bounded_commands : commands scaled down to the velocity limits
    max_excursion : farthest a state answered was outside the demonstrated region [rad]
    resent_commands : commands sent again for a state published again (a lockstep sim that
        had not heard the first)
    fingerprint : digest of every command computed, in order (16 hex digits): two trials with
        the same fingerprint commanded the same velocities
    """

    commands: int
    skipped_states: int
    duration: float
    mean_exploration: float
    max_exploration: float
    mean_iterations: float
    peak_speed: float
    stop_reason: str
    peak_limit_fraction: float = 0.0
    bounded_commands: int = 0
    max_excursion: float = 0.0
    resent_commands: int = 0
    fingerprint: str = ""


LEFT_REGION = "left_region"
"""The stop reason of a trial whose state left the envelope (it starts the reason's text)."""


class TrialStream:
    """One trial's stream of velocity commands.

    Parameters
    ----------
    policy : the trial's policy (a fresh one per trial, seeded by the caller)
    joints : the model's joints, the order of the commands
    end_rule : when the stream ends by itself; None: only :meth:`stop` ends it
    on_skip : called for each joint state that gets no command, with a function that describes
        it (the node logs it, throttled: the description is only made when logged)
    envelope : where the model may act (:mod:`lff_learner.envelope`): a state outside ends the
        stream (:data:`LEFT_REGION`), commands are scaled to the velocity limits; None: no
        bounds (a library rollout)

    Notes
    -----
    A state whose stamp equals the last one answered is a lockstep sim publishing its state
    again because it did not hear the command: it gets the same command again. A stamp that goes
    back in time (a restarted sim or robot driver) ends the stream: its trial is not this one.
    """

    def __init__(self, policy: VelocityPolicy, joints: Sequence[str],
                 end_rule: TrialEndRule | None = None,
                 on_skip: Callable[[Callable[[], str]], None] | None = None,
                 envelope: Envelope | None = None) -> None:
        self.policy = policy
        self.joints = tuple(joints)
        self.envelope = envelope
        self.ended: str | None = None
        self.summary: StreamSummary | None = None
        self._detector = TrialEndDetector(end_rule) if end_rule is not None else None
        self._on_skip = on_skip
        self._index_cache: dict[tuple[str, ...], np.ndarray | None] = {}
        self._previous: np.ndarray | None = None
        self._command: np.ndarray | None = None
        self._last_stamp: int | None = None
        self._commands = self._skipped = self._bounded = self._resent = 0
        self._first = self._last = None
        self._eps_sum = self._eps_max = self._iter_sum = self._peak = 0.0
        self._fraction = self._excursion = 0.0
        self._digest = hashlib.blake2b(digest_size=8)

    def command(self, names: Sequence[str], positions: Any, stamp_ns: int) -> np.ndarray | None:
        """The velocity command [rad/s] (D,) for one joint state, or None when it gets none.

        Parameters
        ----------
        names : the state's joint names
        positions : its positions, one per name (a sequence or buffer of float64)
        stamp_ns : its stamp [ns]; stamp 0 (a publisher without stamps) is always answered

        Returns None once the stream has ended (``ended`` says why: the end rule, a state
        outside the envelope, a non-finite velocity, a clock going back), and for a state
        lacking a joint or holding non-finite positions (counted as skipped).
        """
        if self.ended is not None:
            return None
        index = self._joint_index(tuple(names))
        if index is None or len(positions) != len(names):
            self._skip(lambda: "without " + (", ".join(j for j in self.joints if j not in names)
                                             or "a position per name"))
            return None
        if stamp_ns and self._last_stamp:
            if stamp_ns == self._last_stamp:
                self._resent += 1
                return self._command
            if stamp_ns < self._last_stamp:
                self.stop(f"the states' clock went back from {self._last_stamp} to {stamp_ns} "
                          "ns: the sim or robot restarted, this is not the trial's state")
                return None
        state = np.asarray(positions, dtype=float)[index]
        if not np.isfinite(state).all():
            self._skip(lambda: f"with non-finite positions {state.tolist()}")
            return None
        self._last_stamp = stamp_ns
        envelope = self.envelope
        if envelope is not None:
            excursion, outside = envelope.check(state)
            self._excursion = max(self._excursion, excursion)
            if outside is not None:
                self.stop(f"{LEFT_REGION}: {outside}")
                return None
        velocity, info = self.policy.velocity(state, self._previous)
        self._previous = velocity
        if not np.isfinite(velocity).all():
            self.stop(f"the policy gave a non-finite velocity {velocity.tolist()} at "
                      f"{state.tolist()}")
            return None
        command = velocity
        if envelope is not None:
            command, fraction = envelope.bound(velocity)
            self._fraction = max(self._fraction, fraction)
            self._bounded += fraction > 1.0
        self._command = command
        self._digest.update(command.tobytes())
        speed = math.sqrt(float(command @ command))
        self._add(stamp_ns, speed, info)
        if self._detector is not None:
            reason = self._detector.update(stamp_ns, speed)
            if reason is not None:
                self.stop(reason)
        return command

    def stop(self, reason: str) -> StreamSummary:
        """End the stream (if it has not ended) and return its summary."""
        if self.summary is None:
            self.ended = reason
            n = max(self._commands, 1)
            self.summary = StreamSummary(
                commands=self._commands, skipped_states=self._skipped,
                duration=1e-9 * (self._last - self._first) if self._first is not None else 0.0,
                mean_exploration=self._eps_sum / n, max_exploration=self._eps_max,
                mean_iterations=self._iter_sum / n, peak_speed=self._peak, stop_reason=reason,
                peak_limit_fraction=self._fraction, bounded_commands=self._bounded,
                max_excursion=self._excursion, resent_commands=self._resent,
                fingerprint=self._digest.hexdigest())
        return self.summary

    @property
    def skipped(self) -> int:
        """Joint states that got no command so far."""
        return self._skipped

    def _joint_index(self, names: tuple[str, ...]) -> np.ndarray | None:
        index = self._index_cache.get(names, False)
        if index is False:
            where = {n: i for i, n in enumerate(names)}
            index = None if any(j not in where for j in self.joints) else \
                np.array([where[j] for j in self.joints], dtype=np.intp)
            if len(self._index_cache) > 64:
                self._index_cache.clear()
            self._index_cache[names] = index
        return index

    def _skip(self, describe: Callable[[], str]) -> None:
        self._skipped += 1
        if self._on_skip is not None:
            self._on_skip(describe)

    def _add(self, stamp_ns: int, speed: float, info: PolicyInfo) -> None:
        if self._first is None:
            self._first = stamp_ns
        self._last = stamp_ns
        self._commands += 1
        self._eps_sum += info.exploration
        self._eps_max = max(self._eps_max, info.exploration)
        self._iter_sum += info.iterations
        self._peak = max(self._peak, speed)
