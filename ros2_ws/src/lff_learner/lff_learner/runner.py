"""A learning session ([GB12] Algorithm 1), once for every caller. ROS-free.

Fit the learner on the demonstrations, then per trial: run it in the world (reset, stream the
learner's velocities, wait for the verdict), label it, keep it (its bag), merge it into the
model, until the first success or the trial budget is spent. In parameter space ([GB12]
Sect. 6) the same loop runs one theta per trial: the world takes the trial's theta from the
learner (:class:`~lff_learner.paramspace.learner.ParameterLearner`) and runs the task's
controller with it, the record carries theta, and the learner merges a failure by it. :class:`SessionRunner` holds that
loop, the retries of a trial that was lost, resuming from a session directory, and the rule that
decides between refitting and updating the learner. It talks to three small protocols:

- :class:`Learner`: the model's state, a fit, an update (the learner node over DDS, or a
  :class:`~lff_learner.server.ModelServer` in process; in parameter space a
  :class:`~lff_learner.paramspace.learner.ParameterLearner`);
- :class:`World`: runs one trial and returns a :class:`TrialRun` that can be kept or discarded
  (the sim bridge node and a recorder over DDS, or a :class:`~lff_sim_bridge.sim.Simulation`;
  in parameter space a world that draws the trial's theta from its learner:
  :class:`~lff_learner.paramspace.world.PlatformWorld` in process,
  :class:`~lff_learner.ros.parameter_world.DdsParameterWorld` over DDS);
- :class:`Labeller`: the trial's label (the sim's verdict, or a person).

A trial that commands exactly what the previous one did (:attr:`StreamSummary.fingerprint`)
on the same model taught nothing: it is discarded before it is labelled and not counted against
the budget; :data:`MAX_REPEATS` in a row end the session (only a deterministic policy, the
``first_step`` mean, repeats itself: a random first step is drawn anew for every trial).

The trial manager node and the in-process sessions (:mod:`lff_learner.inprocess`) are these
protocols' adapters; the loop below is the only Algorithm 1 in the code base.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Protocol, Sequence

from lff_common.bags import DemoInfoData, TrialOutcomeData
from lff_common.outcome import SessionStatus
from lff_learner.server import Logger, ModelSummary
from lff_learner.session import SessionSettings, TrialRecord, update_reward
from lff_learner.stream import StreamSummary

MAX_LOSSES = 10
"""The same trial lost this many times in a row ends the session."""

MAX_REPEATS = 3
"""This many trials in a row identical to the one before, on the same model, end the session."""


class TrialLost(Exception):
    """A trial could not finish (a node went away, a call went unanswered); it runs again."""


class SessionError(Exception):
    """A session cannot go on (a bad goal, demonstrations that do not fit, a refused reset)."""


class Unmergeable(Exception):
    """The learner refused to merge a trial; the trial stays recorded and is skipped."""


class RepeatedTrial(Exception):
    """A trial commanded what the previous one did on the same model; it was discarded."""


@dataclass(frozen=True)
class Verdict:
    """What the world says about a trial that ran (its task monitor's outcome).

    Attributes
    ----------
    success, failure_mode, reward, note : the task's judgement (reward NaN when none)
    duration : from the reset to the verdict [s]
    stamp : the sim time of the verdict [s]: what the trial's motion is up to
    robot : the robot that ran it
    """

    success: bool
    failure_mode: str
    reward: float
    note: str
    duration: float
    stamp: float
    robot: str


@dataclass(frozen=True)
class Label:
    """A trial's label: the verdict's (source "auto") or a person's (source "human")."""

    success: bool
    grade: int
    reward: float
    note: str
    source: str


class TrialRun(Protocol):
    """A trial that ran and is not labelled yet."""

    verdict: Verdict
    summary: StreamSummary
    stop_reason: str
    """What ended the learner's stream (the task, the end rule, a stop)."""

    def keep(self, info: DemoInfoData, outcome: TrialOutcomeData) -> TrialRecord:
        """Store the trial with its label (close its bag); its record."""

    def discard(self) -> None:
        """Drop the trial (it runs again)."""


class Learner(Protocol):
    def status(self) -> ModelSummary | None:
        """The learner's model now; None when it cannot be reached."""

    def fit(self, settings: SessionSettings) -> ModelSummary:
        """Fit on the session's demonstrations; SessionError when refused."""

    def update(self, record: TrialRecord, reward: float) -> ModelSummary:
        """Merge one trial; Unmergeable when refused."""


class World(Protocol):
    def run_trial(self, trial_id: int, settings: SessionSettings, model: ModelSummary,
                  bag: Path | None) -> TrialRun:
        """Reset, stream and wait for the verdict of one trial, recording it into ``bag``
        (None: in memory); TrialLost when it could not finish."""

    def recover(self) -> None:
        """After a lost trial: stop what may still run, wait for the nodes to be back."""


class Labeller(Protocol):
    def label(self, trial_id: int, verdict: Verdict, settings: SessionSettings) -> Label:
        """The trial's label (TrialLost when the session was cancelled while waiting)."""


class AutoLabeller:
    """The sim's task monitor labels every trial."""

    def label(self, trial_id: int, verdict: Verdict, settings: SessionSettings) -> Label:
        return Label(verdict.success, 0, verdict.reward, verdict.note, "auto")


class TrialStore(Protocol):
    """Where a session's trials are kept (:class:`~lff_learner.session.SessionDirectory`,
    or :class:`MemoryStore`)."""

    path: Path | None
    plot_path: Path | None

    def open(self, settings: SessionSettings) -> bool: ...

    def discard_partials(self) -> list[Path]: ...

    def completed(self) -> list[TrialRecord]: ...

    def trial_bag(self, trial_id: int) -> Path | None: ...


class MemoryStore:
    """Trials kept in memory only: a session that cannot be resumed (experiments)."""

    path = None
    plot_path = None

    def open(self, settings: SessionSettings) -> bool:
        return False

    def discard_partials(self) -> list[Path]:
        return []

    def completed(self) -> list[TrialRecord]:
        return []

    def trial_bag(self, trial_id: int) -> None:
        return None


@dataclass(frozen=True)
class SessionResult:
    """How a session ended.

    Attributes
    ----------
    status : :class:`~lff_common.outcome.SessionStatus`
    records : every trial, resumed ones included, in order
    exploration : each trial's mean exploration eps (NaN for resumed trials and parameter-space
        trials)
    message : one line for a person
    """

    status: SessionStatus
    records: tuple[TrialRecord, ...]
    exploration: tuple[float, ...]
    message: str

    @property
    def first_success(self) -> int:
        """The first successful trial's id; 0 when none."""
        return next((r.trial_id for r in self.records if r.success), 0)


class SessionRunner:
    """Runs (or resumes) learning sessions through a learner, a world and a labeller.

    Parameters
    ----------
    learner, world, labeller : the adapters (module notes)
    log : where the session says what it does
    cancelled : polled between steps; True ends the session (status CANCELLED)
    on_trial : called with each new record and its stream's summary (progress, feedback)
    plot : called at the end with (settings, store, records) to draw the session
    """

    def __init__(self, learner: Learner, world: World, labeller: Labeller, log: Logger, *,
                 cancelled: Callable[[], bool] = lambda: False,
                 on_trial: Callable[[TrialRecord, StreamSummary], None] = lambda r, s: None,
                 plot: Callable[[SessionSettings, TrialStore, list[TrialRecord]], None]
                 | None = None) -> None:
        self.learner, self.world, self.labeller, self.log = learner, world, labeller, log
        self.cancelled, self.on_trial, self.plot = cancelled, on_trial, plot
        self._unmergeable: set[str] = set()
        self._last_trial: tuple[tuple[str, ...], str] | None = None
        # The failed trials to merge, kept incrementally (see _to_merge).
        self._failed: list[TrialRecord] = []
        self._failed_sources: list[str] = []
        self._seen: tuple[int, TrialRecord | None] = (0, None)

    def run(self, settings: SessionSettings, store: TrialStore, max_trials: int
            ) -> SessionResult:
        """Run the session to its first success, its budget or a cancellation; never raises
        for what a session can run into (status FAILED, with the reason)."""
        records: list[TrialRecord] = []
        exploration: list[float] = []
        where = f"; bags in {store.path}" if store.path is not None else ""
        try:
            resumed = store.open(settings)
            for partial in store.discard_partials():
                self.log.warning(f"{partial.name}: a trial was interrupted there; discarded, it "
                                 "runs again")
            records = store.completed()
            exploration = [math.nan] * len(records)
            self.log.info(f"{'resuming' if resumed else 'starting'} session "
                          f"{store.path or '(in memory)'}: {settings.task}, {settings.method}, "
                          f"{len(settings.demo_bags)} demonstrations, {len(records)} trials "
                          f"done, budget {max_trials}")
            self._loop(settings, store, max_trials, records, exploration)
        except (SessionError, ValueError, OSError) as exc:  # BagError is a ValueError
            message = f"session failed: {exc}"
            self.log.warning(message)
            return SessionResult(SessionStatus.FAILED, tuple(records), tuple(exploration),
                                 message)
        if self.plot is not None:
            self.plot(settings, store, records)
        result = SessionResult(SessionStatus.NO_SUCCESS, tuple(records), tuple(exploration), "")
        first = result.first_success
        if first:
            status, message = SessionStatus.SUCCEEDED, (
                f"success at trial {first} of {settings.task} ({settings.method}){where}")
        elif self.cancelled():
            status, message = SessionStatus.CANCELLED, (
                f"cancelled after {len(records)} trials{where}")
        else:
            status, message = SessionStatus.NO_SUCCESS, (
                f"no success in {len(records)} trials of {settings.task} ({settings.method})"
                f"{where}")
        self.log.info(message)
        return SessionResult(status, tuple(records), tuple(exploration), message)

    # -- the loop ------------------------------------------------------------------------------

    def _loop(self, settings: SessionSettings, store: TrialStore, max_trials: int,
              records: list[TrialRecord], exploration: list[float]) -> None:
        trial_id = len(records) + 1
        losses = repeats = 0
        succeeded = any(r.success for r in records)
        while not succeeded and trial_id <= max_trials:
            if self.cancelled():
                return
            try:
                self.sync_learner(settings, records)
                record, summary = self._trial(trial_id, settings, store)
            except TrialLost as exc:
                losses += 1
                if losses >= MAX_LOSSES:
                    raise SessionError(f"trial {trial_id} was lost {losses} times in a row, "
                                       f"last: {exc}") from exc
                if self.cancelled():
                    return
                self.log.warning(f"{exc}: trial {trial_id} is discarded if it had started, and "
                                 "runs (again) once the nodes are back")
                self.world.recover()
                continue
            except RepeatedTrial as exc:
                repeats += 1
                self.log.warning(f"{exc} ({repeats} in a row)")
                if repeats >= MAX_REPEATS:
                    raise SessionError(f"{repeats} trials in a row repeated the one before on "
                                       "an unchanged model: nothing changes the next trial "
                                       "(a first_step of mean with trials the learner cannot "
                                       "merge); use first_step random") from exc
                continue
            losses = repeats = 0
            records.append(record)
            succeeded = record.success
            exploration.append(summary.mean_exploration)
            self.on_trial(record, summary)
            trial_id += 1
        if not succeeded and records and not self.cancelled():
            try:
                self.sync_learner(settings, records)  # the last failure is merged too
            except TrialLost as exc:
                self.log.warning(f"the last trial is not merged yet ({exc}); a resumed session "
                                 "merges it")

    def _trial(self, trial_id: int, settings: SessionSettings, store: TrialStore
               ) -> tuple[TrialRecord, StreamSummary]:
        model = self.learner.status()
        if model is None or not model.fitted:
            raise TrialLost("the learner has no model")
        run = self.world.run_trial(trial_id, settings, model, store.trial_bag(trial_id))
        seen = (tuple(model.sources), run.summary.fingerprint)
        if seen[1] and seen == self._last_trial:
            run.discard()
            raise RepeatedTrial(f"trial {trial_id} commanded exactly what the trial before did "
                                "on the same model: discarded, not counted against the budget")
        self._last_trial = seen
        try:
            label = self.labeller.label(trial_id, run.verdict, settings)
        except BaseException:
            run.discard()
            raise
        verdict = run.verdict
        failure_mode = "" if label.success else verdict.failure_mode
        info = DemoInfoData(task=settings.task, robot=verdict.robot, joints=model.joints,
                            labelled=True, success=label.success, failure_mode=failure_mode,
                            reward=label.reward, demonstrator=f"{settings.method} learner",
                            kind="trial", note=label.note)
        bag = store.trial_bag(trial_id)
        outcome = TrialOutcomeData(trial_id=trial_id, task=settings.task, robot=verdict.robot,
                                   success=label.success, label_source=label.source,
                                   reward=label.reward, grade=label.grade,
                                   duration=verdict.duration,
                                   bag_path="" if bag is None else str(bag), note=label.note,
                                   failure_mode=failure_mode, stamp=verdict.stamp)
        record = run.keep(info, outcome)
        exploration = run.summary.mean_exploration
        how = ", ".join(
            ([f"parameters [{', '.join(f'{v:.4g}' for v in record.parameters)}]"]
             if record.parameters else [])
            + ([f"exploration {exploration:.3f}"] if math.isfinite(exploration) else []))
        self.log.info(f"trial {trial_id}: {'SUCCESS' if record.success else 'failure'}"
                      f"{' (' + failure_mode + ')' if failure_mode else ''}, reward "
                      f"{record.reward:.3f}, {how}, {record.duration:.2f} s; stream stopped: "
                      f"{run.stop_reason}{'; bag ' + record.bag_path if record.bag_path else ''}")
        return record, run.summary

    # -- the learner's model -------------------------------------------------------------------

    def sync_learner(self, settings: SessionSettings, records: Sequence[TrialRecord]) -> None:
        """Bring the learner to "demonstrations + every completed failed trial merged": by
        updates from its current model when that holds a prefix of it, else by a fit and the
        updates (a learner restarted on its checkpoints resumes; one that lost them, or holds
        another session's model, is rebuilt)."""
        failed, sources = self._to_merge(records)
        wanted = [*settings.demo_bags, *sources]
        status = self.learner.status()
        have = list(status.sources) if status is not None and status.fitted else []
        n_demos = len(settings.demo_bags)
        if not (status is not None and status.fitted and status.method == settings.method
                and len(have) >= n_demos and have == wanted[:len(have)]
                and status.reward_weighted == settings.reward_mode):
            status = self.learner.fit(settings)
            self.log.info(status.message)
            have = list(status.sources)
        for record in failed[len(have) - n_demos:]:
            reward = update_reward(record.reward) if settings.reward_mode else math.nan
            try:
                status = self.learner.update(record, reward)
            except Unmergeable as exc:
                self._unmergeable.add(record.source)
                self._seen = (0, None)  # the list to merge changed
                self.log.warning(f"trial {record.trial_id} is not merged: {exc}")
                continue
            self.log.info(status.message)

    def _to_merge(self, records: Sequence[TrialRecord]) -> tuple[list[TrialRecord], list[str]]:
        """The completed failed trials to merge, in order, and their sources. Kept from call to
        call and extended by the records added since, so that a session of thousands of trials
        (parameter space, [GB12] Table 2) looks at each record once, not once per trial."""
        seen, last = self._seen
        if seen > len(records) or (seen and records[seen - 1] is not last):
            self._failed, self._failed_sources, seen = [], [], 0
        for record in records[seen:]:
            if not record.success and record.source not in self._unmergeable:
                self._failed.append(record)
                self._failed_sources.append(record.source)
        self._seen = (len(records), records[-1] if records else None)
        return self._failed, self._failed_sources

