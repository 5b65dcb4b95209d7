"""The learner: a model served to clients, fitted, updated and checkpointed. ROS-free.

:class:`ModelServer` is what the learner node serves over DDS and what an in-process session
talks to directly: it fits from demonstration bags, answers one-off velocity queries, opens a
:class:`~lff_learner.stream.TrialStream` per trial, merges trials (sample-and-merge) and
checkpoints every model it serves before it acknowledges it. Every request that cannot be
served gets ``ok=False`` and a message naming the field and the expected value; the last good
model stays.

Random streams: the trial streams' first steps, the updates' draws and the queries each draw
from :func:`~lff_learner.session.trial_seed` of the model's fit seed, its update count and the
trials started on it, so a learner that was restarted on its checkpoints, or rebuilt by a fit
and the same updates, continues with the same draws.
"""
from __future__ import annotations

import dataclasses
import math
import threading
import time
from dataclasses import dataclass
from os import PathLike
from typing import Any, Callable, Protocol, Sequence

import numpy as np

from lff_common.bags import BagError
from lff_common.worker import WorkerError
from lff_learner.checkpoints import CheckpointStore
from lff_learner.config import LEARNER
from lff_learner.dataset import build_dataset
from lff_learner.demos import load_trajectories, load_trajectory
from lff_learner.envelope import Envelope, Limits
from lff_learner.model import LearnedModel, fit_model
from lff_learner.policy import PolicyInfo
from lff_learner.session import trial_seed
from lff_learner.stream import LEFT_REGION, StreamSummary, TrialEndRule, TrialStream
from lff_sim_bridge.robot import ROBOT_NAMES

#: The options of the DMM, Balanced Mean and PoWER policies a learner config carries.
POLICY_OPTIONS = ("lambda_max", "exploration_norm", "optimizer", "first_step", "multiway",
                  "alpha", "power_best", "power_sigma_floor")


class Logger(Protocol):
    """Where the server says what happened (an rclpy logger or a :class:`logging.Logger`)."""

    def info(self, message: str) -> object: ...

    def warning(self, message: str) -> object: ...


@dataclass(frozen=True)
class ModelSummary:
    """The served model's state (the content of lff_msgs/ModelStatus).

    Attributes
    ----------
    fitted : False until a model was fitted or resumed (the other numbers are then 0 or NaN)
    method, joints : the model's, or the config's while none is fitted
    n_components, n_points, total_weight, log_likelihood, bic, n_updates : of the model
    checkpoint : the file holding it ("" when none)
    max_trial_duration : 1.5 x the longest demonstrated motion [s] (NaN when not fitted)
    reward_weighted : updates need a reward
    sources : the demonstrations fitted, then the trials merged, in order
    message : what happened last
    """

    fitted: bool
    method: str
    joints: tuple[str, ...]
    n_components: int
    n_points: int
    total_weight: float
    log_likelihood: float
    bic: float
    n_updates: int
    checkpoint: str
    max_trial_duration: float
    reward_weighted: bool
    sources: tuple[str, ...]
    message: str


@dataclass(frozen=True)
class Answer:
    """A request's outcome: ``ok``, what the server says about it, and whether a refusal was the
    server's own failure (``failed``: the checkpoint could not be written) rather than the
    request's (bad input)."""

    ok: bool
    message: str
    failed: bool = False


class ModelServer:
    """The learner's model, its checkpoints and its trial streams.

    Parameters
    ----------
    config : a config of :data:`lff_learner.config.LEARNER`
    log : where fits, updates and problems are reported
    compute : runs the work of a fit or an update, ``compute(function, *args)`` (default: in
        the calling thread; the learner node: in a worker process, so that seconds of EM do not
        hold the interpreter lock the 500 Hz stream needs)
    """

    def __init__(self, config: Any, log: Logger,
                 compute: Callable[..., Any] | None = None) -> None:
        self.config = config
        self.log = log
        self.compute = compute or run_here
        self.store = CheckpointStore(config.model_dir) if config.model_dir else None
        self.model: LearnedModel | None = None
        self._served_envelope: Envelope | None = None  # the model's (:meth:`_envelope`)
        self.checkpoint = ""
        self.stream: TrialStream | None = None
        self.lock = threading.RLock()
        """Held while the model or the trial changes, and by a node while it streams a
        command: fits and updates compute outside it, in another thread than the stream."""
        self._trials_on_model = 0

    # -- state ---------------------------------------------------------------------------------

    @property
    def trial_active(self) -> bool:
        return self.stream is not None

    def summary(self, message: str) -> ModelSummary:
        """The served model's state, with ``message``."""
        model = self.model
        if model is None:
            return ModelSummary(False, self.config.method, tuple(self.config.joints), 0, 0, 0.0,
                                math.nan, math.nan, 0, "", math.nan, False, (), message)
        return ModelSummary(True, model.method, model.joints, model.n_components,
                            model.n_points, model.total_weight, model.log_likelihood, model.bic,
                            model.n_updates, self.checkpoint, model.max_rollout_duration,
                            model.reward_weighted, model.sources, message)

    def start_up(self) -> Answer:
        """Resume the newest readable checkpoint, else fit ``demo_bags`` when given."""
        path, model, problems = self.store.latest() if self.store is not None else (None, None,
                                                                                     [])
        for problem in problems:
            self.log.warning(f"skipped: {problem}")
        if model is not None:
            self._install(model, str(path))
            return Answer(True, f"resumed {model.method} model from {path} (K="
                                f"{model.n_components}, {model.n_updates} updates)")
        c = self.config
        if c.demo_bags:
            answer = self.fit(list(c.demo_bags), c.method, list(c.joints), c.k_min, c.k_max,
                              c.restarts, c.seed, c.reward_weighted)
            return answer if answer.ok else Answer(False, f"start-up fit failed: "
                                                          f"{answer.message}")
        return Answer(True, "no model fitted yet: call ~/fit with demonstration bags")

    # -- fit -----------------------------------------------------------------------------------

    def fit(self, bags: Sequence[str | PathLike[str]], method: str, joints: Sequence[str],
            k_min: int, k_max: int, restarts: int, seed: int, reward_weighted: bool,
            failure_modes: Sequence[str] | None = None) -> Answer:
        """Fit a model of ``method`` on demonstration bags, select K by BIC, checkpoint it.

        Values are checked as the LEARNER table checks its parameters (a bad one is refused
        with the parameter's name). ``failure_modes``: one label per bag replacing the bag's
        (a failure of that mode); None: the bags' own labels. The joints' limits come from
        the ``velocity_limits`` parameter, else the model of the ``robot`` parameter, else of
        the robot the demonstrations name; a fit without any is refused. The work runs in
        ``compute`` (the node's worker process)."""
        if self.trial_active:
            return Answer(False, "a trial is active: call ~/stop_trial before fitting")
        if not bags:
            return Answer(False, "bag_paths is empty: give demonstration bags")
        try:
            checked = LEARNER.replace(self.config, prefix="", method=method, k_min=k_min,
                                      k_max=k_max, restarts=restarts, seed=seed)
        except ValueError as exc:
            return Answer(False, str(exc))
        t0 = time.monotonic()
        try:
            model = self.compute(fit_from_bags, [str(b) for b in bags], list(joints),
                                 failure_modes, dataclasses.asdict(checked), reward_weighted)
        except (BagError, ValueError) as exc:
            return Answer(False, f"fit failed: {exc}")
        except WorkerError as exc:
            return Answer(False, f"fit failed: {exc}", failed=True)
        with self.lock:
            if self.trial_active:
                return Answer(False, "a trial started while fitting: the fit is dropped")
            checkpoint, error = self._commit(model)
        if error:
            return Answer(False, f"fit done but the checkpoint could not be written: {error}",
                          failed=True)
        return Answer(True, f"fitted {method} on {len(bags)} bag(s), {model.n_points} points, "
                            f"joints {', '.join(model.joints)}: K={model.n_components} by BIC "
                            f"over {k_min}..{k_max} x {restarts} restarts in "
                            f"{time.monotonic() - t0:.2f} s; checkpoint {checkpoint or 'none'}")

    # -- update --------------------------------------------------------------------------------

    def update(self, *, bag_path: str = "", positions: Sequence[float] = (), n_joints: int = 0,
               dt: float = 0.0, stamps: Any = None, success: bool = False,
               failure_mode: str = "", reward: float = math.nan, weight: float = 0.0,
               source: str = "") -> Answer:
        """Merge one trial (sample-and-merge, K held) and checkpoint the new model.

        Parameters
        ----------
        bag_path : a trial bag; or, when empty, an inline trajectory:
        positions : row-major (T x n_joints) joint positions [rad], or (T, D) with ``stamps``
        n_joints : columns of ``positions`` (the model's joint count)
        dt : sample period of the inline trajectory [s] (unless ``stamps`` are given)
        stamps : (T,) stamps [s] of an in-process trial, instead of ``dt``
        success, failure_mode : the trial's label (balanced: the class)
        reward : trial reward in [0, 1]; NaN: unweighted
        weight : multiplier of the trial's point weights (human grades); 0 means 1
        source : the name recorded for an inline trajectory (default "inline trajectory <n>")
        """
        model = self.model
        if model is None:
            return Answer(False, "no model is fitted: call ~/fit before ~/update")
        if self.trial_active:
            return Answer(False, "a trial is active: call ~/stop_trial before updating")
        if not bag_path:
            points = np.asarray(positions, dtype=float)
            if stamps is None:
                if n_joints != model.n_dims:
                    return Answer(False, f"n_joints must be {model.n_dims} (joints "
                                         f"{', '.join(model.joints)}), got {n_joints}")
                if points.size == 0 or points.size % model.n_dims:
                    return Answer(False, f"positions must be a row-major (T x {model.n_dims}) "
                                         f"trajectory, got {points.size} values")
                if not dt > 0:
                    return Answer(False, f"dt must be > 0 s for an inline trajectory, got "
                                         f"{dt}")
                points, stamps = points.reshape(-1, model.n_dims), float(dt)
            source = source or f"inline trajectory {model.n_updates + 1}"
        else:
            points, source = None, bag_path
        try:
            updated = self.compute(merge_trial, model, bag_path, points, stamps, dict(
                success=success, failure_mode=failure_mode, reward=reward,
                weight=weight if weight != 0 else 1.0, random_state=self._seed("update"),
                source=source))
        except (BagError, ValueError) as exc:
            return Answer(False, f"update rejected: {exc}")
        except WorkerError as exc:
            return Answer(False, f"update not applied: {exc}", failed=True)
        with self.lock:
            if self.trial_active or self.model is not model:
                return Answer(False, "a trial started (or another model came) while updating: "
                                     "the update is dropped")
            checkpoint, error = self._commit(updated)
        if error:
            return Answer(False, f"update not applied: the checkpoint could not be written: "
                                 f"{error}", failed=True)
        record = updated.last_update
        rewarded = "" if math.isnan(record["reward"]) else f", reward {record['reward']:.3f}"
        mode = f", {record['failure_mode']}" if record["failure_mode"] else ""
        return Answer(True, f"merged {record['n_points']} points of {source} "
                            f"({'success' if record['success'] else 'failure'}{mode}{rewarded}, "
                            f"weight {record['weight']:g}) into class {record['class'] or 'all'};"
                            f" update {updated.n_updates}; checkpoint {checkpoint or 'none'}")

    # -- queries -------------------------------------------------------------------------------

    def query(self, position: Sequence[float], previous: Sequence[float] = ()
              ) -> tuple[Answer, np.ndarray | None, PolicyInfo | None]:
        """One velocity for one state: (answer, velocity, info), velocity and info None when
        not ok.

        Stateless: every query gets a fresh policy, warm-started from ``previous`` (the
        caller's own last answer; empty: the first step of a trajectory, whose first guess is
        drawn from the model's query stream, the same for every caller). A state outside the
        envelope is refused; the velocity is bounded by the joints' velocity limits."""
        model = self.model
        if model is None:
            return Answer(False, "no model is fitted: call ~/fit with demonstration bags "
                                 "first"), None, None
        n = model.n_dims
        state = np.asarray(position, dtype=float)
        last = np.asarray(previous, dtype=float)
        if state.shape != (n,):
            return Answer(False, f"position must hold {n} values, one per joint "
                                 f"({', '.join(model.joints)}), got {state.size}"), None, None
        if last.size not in (0, n):
            return Answer(False, f"previous must be empty or hold {n} values, got "
                                 f"{last.size}"), None, None
        if not (np.isfinite(state).all() and np.isfinite(last).all()):
            return Answer(False, f"position and previous must be finite, got "
                                 f"{state.tolist()} and {last.tolist()}"), None, None
        refused = self._unservable()
        if refused is not None:
            return refused, None, None
        envelope = self._envelope()
        outside = envelope.outside(state)
        if outside is not None:
            return Answer(False, f"{LEFT_REGION}: {outside}"), None, None
        velocity, info = model.policy(self._seed("query")).velocity(state,
                                                                     last if last.size else None)
        if not np.isfinite(velocity).all():
            return Answer(False, f"the policy gave a non-finite velocity at {state.tolist()}"), \
                None, None
        return Answer(True, ""), envelope.bound(velocity)[0], info

    # -- trials --------------------------------------------------------------------------------

    def start_trial(self, on_skip: Callable[[Callable[[], str]], None] | None = None
                    ) -> Answer:
        """Open the trial's stream (``stream`` false: a trial without commands)."""
        with self.lock:
            return self._start_trial(on_skip)

    def _start_trial(self, on_skip: Callable[[Callable[[], str]], None] | None) -> Answer:
        model, c = self.model, self.config
        if model is None:
            return Answer(False, "no model is fitted: call ~/fit first")
        if self.trial_active:
            return Answer(False, "a trial is already active")
        refused = self._unservable()
        if refused is not None:
            return refused
        policy = model.policy(self._seed("trial"))
        self._trials_on_model += 1
        rule = TrialEndRule(max_duration=model.max_rollout_duration, min_speed=c.min_speed,
                            settle_time=c.settle_time) if c.auto_stop else None
        self.stream = TrialStream(policy, model.joints, rule, on_skip, self._envelope())
        if not c.stream:
            return Answer(True, "trial started (stream is false: no commands)")
        return Answer(True, f"trial started: streaming {model.method} velocities for "
                            f"{', '.join(model.joints)}")

    def stop_trial(self, reason: str = "stopped by ~/stop_trial"
                   ) -> tuple[Answer, StreamSummary | None]:
        """Close the trial's stream; its summary (the end rule's reason if it had ended)."""
        with self.lock:
            stream = self.stream
            if stream is None:
                return Answer(False, "no trial is active"), None
            self.stream = None
            summary = stream.stop(reason)
        return Answer(True, f"trial stopped after {summary.commands} commands over "
                            f"{summary.duration:.3f} s ({summary.stop_reason}); mean "
                            f"exploration {summary.mean_exploration:.3f}, peak speed "
                            f"{summary.peak_speed:.3f} rad/s"), summary

    # -- helpers -------------------------------------------------------------------------------

    def _unservable(self) -> Answer | None:
        """Why the model cannot drive the robot, or None (a model saved without limits or a
        demonstrated region, by an older version)."""
        if self.model.limits is None or self.model.region is None:
            return Answer(False, "the model has no limits or demonstrated region for its "
                                 "joints: fit it again")
        return None

    def _envelope(self) -> Envelope:
        # Built once per model (the parameters are read-only): queries at 100 Hz would
        # otherwise build it each time, in the loop that serves the stream.
        if self._served_envelope is None:
            self._served_envelope = self.model.envelope(self.config.region_margin)
        return self._served_envelope

    def _seed(self, purpose: str) -> int:
        model = self.model
        return trial_seed(model.seed, purpose, model.n_updates,
                          self._trials_on_model if purpose == "trial" else 0)

    def _install(self, model: LearnedModel, checkpoint: str) -> None:
        self.model = model
        self._served_envelope = None
        self.checkpoint = checkpoint
        self._trials_on_model = 0

    def _commit(self, model: LearnedModel) -> tuple[str, OSError | None]:
        """Checkpoint ``model`` (when checkpointing) and serve it; on a failed write keep the
        last good model. Returns the checkpoint's path ("" when none), or ("", the error)."""
        checkpoint = ""
        if self.store is not None:
            try:
                checkpoint = str(self.store.save(model))
            except OSError as exc:
                return "", exc
        self._install(model, checkpoint)
        return checkpoint, None


# -- the work of fits and updates: module functions, so that they can run in another process ---

def fit_from_bags(bags: list[str], joints: list[str], failure_modes: Sequence[str] | None,
                  values: dict[str, Any], reward_weighted: bool) -> LearnedModel:
    """Read the bags and fit the model of the LEARNER parameter ``values`` (method, K range,
    restarts, seed, dataset settings, policy options, limits)."""
    config = LEARNER.config(values)
    demos, joints = load_trajectories(bags, joints or None, failure_modes)
    dataset = build_dataset(demos, smoothing=config.smoothing, rest_speed=config.rest_speed)
    return fit_model(dataset, joints, config.method,
                     k_range=range(config.k_min, config.k_max + 1), n_init=config.restarts,
                     random_state=config.seed, reward_weighted=reward_weighted,
                     reg_covar=config.reg_covar or None, floor_from=config.floor_from,
                     point_weights=config.point_weights,
                     limits=resolve_limits(config, joints, dataset.robots),
                     **{k: getattr(config, k) for k in POLICY_OPTIONS})


def merge_trial(model: LearnedModel, bag_path: str, positions: np.ndarray | None,
                stamps: Any, fields: dict[str, Any]) -> LearnedModel:
    """``model`` with one trial merged: from its bag, or its (T, D) positions and stamps."""
    if bag_path:
        trial, _ = load_trajectory(bag_path, model.joints)
        positions, stamps = trial.positions, trial.stamps
    return model.update(positions, stamps, **fields)


def resolve_limits(config: Any, joints: Sequence[str], robots: Sequence[str]) -> Limits:
    """The joints' limits: ``config.velocity_limits``, else the model file of
    ``config.robot``, else of the one robot the demonstrations name."""
    if config.velocity_limits:
        if len(config.velocity_limits) != len(joints):
            raise ValueError(f"velocity_limits must hold one limit per joint "
                             f"({', '.join(joints)}), got {len(config.velocity_limits)}")
        return Limits.given(joints, config.velocity_limits)
    named = sorted({r for r in robots if r})
    if not config.robot and len(named) > 1:
        raise ValueError(f"the demonstrations come from several robots ({', '.join(named)}): "
                         "set the robot parameter")
    robot = config.robot or (named[0] if named else "")
    if not robot:
        raise ValueError("no limits for the joints: the demonstrations name no robot; set the "
                         f"robot parameter ({', '.join(ROBOT_NAMES)}) or velocity_limits")
    if robot not in ROBOT_NAMES:
        raise ValueError(f"robot {robot!r} has no model here ({', '.join(ROBOT_NAMES)}): give "
                         "its velocity_limits")
    return Limits.of_robot(robot, joints)


def run_here(function: Callable[..., Any], *args: Any) -> Any:
    """Run a fit or update in the calling thread (in-process sessions)."""
    return function(*args)
