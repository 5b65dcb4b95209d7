"""The learner node: fits the model from demonstration bags and serves velocities at control rate.

``ros2 run lff_learner learner`` (node name ``learner``). Interface:

- ``~/fit`` (lff_msgs/FitModel): read demonstration bags, select K by BIC, checkpoint, report.
- ``~/query_velocity`` (lff_msgs/QueryVelocity): one velocity for one state.
- ``~/start_trial`` / ``~/stop_trial`` (std_srvs/Trigger): while a trial is active and ``stream``
  is true, every JointState on ``state_topic`` yields one Float64MultiArray on ``command_topic``
  in ``joints`` order, warm-started from the previous step, until the end rule fires (the
  commanded speed stays near zero, or 1.5 x the longest demonstration passes, in the states'
  time: deterministic in a lockstep sim) or ``~/stop_trial``. The stream's end publishes one
  zero command and a ``~/trial_summary`` (lff_msgs/TrialSummary) with the reason.
- ``~/update`` (lff_msgs/UpdateModel): sample-and-merge with a trial bag or an inline trajectory.
- ``~/status`` (lff_msgs/ModelStatus, reliable, transient local): after every change.

Every fit and update is checkpointed to ``model_dir`` before it is acknowledged; a learner started
on the same ``model_dir`` resumes the newest checkpoint. Bad requests get ok=false and a message
naming the field and the expected value; the node keeps its last good model.

One single-threaded executor serves everything: rclpy's multi-threaded executor adds
milliseconds per callback, too slow for a 500 Hz stream. Fits and updates therefore refuse to run
during a trial (they would stall the stream), and take well under a second between trials.
"""
from __future__ import annotations

import math
import sys
import time
from array import array
from pathlib import Path
from typing import Any, Callable

import numpy as np
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger

from lff_msgs.msg import ModelStatus, TrialSummary
from lff_msgs.srv import FitModel, QueryVelocity, UpdateModel
from lff_teach.bags import BagError
from lff_teach.nodes.oneshot import start_node
from lff_teach.nodes.parameters import declare_table, parameter_value

from lff_learner.checkpoints import CheckpointStore
from lff_learner.dataset import build_dataset
from lff_learner.demos import load_demonstration, load_demonstrations
from lff_learner.model import METHODS, LearnedModel, fit_model
from lff_learner.policy import PolicyOptions
from lff_learner.session import TrialEndDetector, TrialEndRule, trial_seed

STATUS_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL)

#: Declared parameters: name -> (default, description). config/learner.yaml holds the same.
PARAMETERS: dict[str, tuple[Any, str]] = {
    "joints": (Parameter.Type.STRING_ARRAY,
               "joint names, the order of state and command vectors; empty: the first "
               "demonstration bag's DemoInfo.joints"),
    "method": ("dmm", "velocity policy: dmm | mean | balanced"),
    "state_topic": ("/joint_states", "sensor_msgs/JointState input (sensor-data QoS)"),
    "command_topic": ("/velocity_controller/commands",
                      "std_msgs/Float64MultiArray velocity output, `joints` order [rad/s]"),
    "k_min": (1, "smallest number of Gaussian components tried by BIC"),
    "k_max": (8, "largest number of Gaussian components tried by BIC"),
    "restarts": (5, "K-means/EM restarts per K"),
    "reg_covar": (0.0, "covariance floor of every component, a fraction of each standardised "
                       "dimension's variance; 0: the method's default (dmm 0.2, so that the "
                       "donuts have room to explore; mean and balanced 1e-6), see "
                       "lff_learner.model.DEFAULT_REG_COVAR"),
    "seed": (0, "seed of fits, updates and the DMM's random first steps"),
    "lambda_max": (3.0, "maximum donut width lambda* [conditional standard deviations]"),
    "exploration_norm": ("max_eig", "norm of the conditional variance behind the exploration "
                                    "eps: max_eig | frobenius | trace"),
    "optimizer": ("bfgs", "DMM maximiser: bfgs (with Start Check and Multi-way search, 002) | "
                          "gradient (plain gradient ascent, 000)"),
    "first_step": ("random", "first velocity of a trajectory: random (a draw from the "
                             "conditional GMM, 000 Algorithm 1) | mean (the GMR mean, 001)"),
    "multiway": ("first", "when Multi-way search runs: first (first step of a trajectory) | "
                          "always | never"),
    "alpha": (0.5, "Balanced Mean mixing ratio (weight of the first class, classes sorted)"),
    "rest_speed": (0.05, "samples slower than this at a demonstration's start and end are rest, "
                         "trimmed before fitting [rad/s]"),
    "smoothing": (0.0, "moving-average window applied to positions before differencing [s]"),
    "demo_bags": (Parameter.Type.STRING_ARRAY,
                  "demonstration bags fitted at start-up (unless a checkpoint is resumed)"),
    "reward_weighted": (False, "fit at start-up weighting each point by its demonstration's "
                               "reward (000 Sect. 4.3)"),
    "model_dir": ("~/.ros/lff_learner/models",
                  "checkpoint directory: every fit and update is saved here; the newest is "
                  "resumed at start-up"),
    "stream": (True, "publish one command per joint state while a trial is active"),
    "min_speed": (0.05, "a trial's stream ends once the commanded speed stays below this "
                        "(after having been faster than twice this) [rad/s]"),
    "settle_time": (0.2, "... for this long [s]; the stream also ends 1.5 x the longest "
                         "demonstration after its first command (001)"),
    "auto_stop": (True, "end a trial's stream by the min_speed / settle_time / 1.5 x rule; "
                        "false: stream until ~/stop_trial (an outside controller decides)"),
}

_SKIP_LOG_PERIOD = 2.0  # [s] between warnings about joint states that lack a joint

class LearnerNode(Node):
    def __init__(self) -> None:
        super().__init__("learner")
        declare_table(self, PARAMETERS)
        self._check_parameters()
        self._store = CheckpointStore(self._param("model_dir"))
        self._model: LearnedModel | None = None
        self._checkpoint = ""
        self._trials_on_model = 0
        # streaming state
        self._trial_active = False
        self._trial_policy = None
        self._previous: np.ndarray | None = None
        self._last_stamp: tuple[int, int] | None = None
        self._index_cache: dict[tuple[str, ...], np.ndarray | None] = {}
        self._stats = _TrialStats()
        self._end_rule: TrialEndDetector | None = None
        self._summary: TrialSummary | None = None
        self._last_skip_log = -math.inf
        # one policy for ~/query_velocity, warm-started from its own previous answer
        self._query_policy = None
        self._query_previous: np.ndarray | None = None

        self._status_pub = self.create_publisher(ModelStatus, "~/status", STATUS_QOS)
        self._summary_pub = self.create_publisher(TrialSummary, "~/trial_summary", STATUS_QOS)
        self._command_pub = self.create_publisher(
            Float64MultiArray, self._param("command_topic"), qos_profile_sensor_data)
        self._command = Float64MultiArray()
        self.create_subscription(JointState, self._param("state_topic"), self._on_state,
                                 qos_profile_sensor_data)
        self.create_service(FitModel, "~/fit", self._on_fit)
        self.create_service(QueryVelocity, "~/query_velocity", self._on_query)
        self.create_service(Trigger, "~/start_trial", self._on_start_trial)
        self.create_service(Trigger, "~/stop_trial", self._on_stop_trial)
        self.create_service(UpdateModel, "~/update", self._on_update)
        self._start_up()

    # -- parameters --------------------------------------------------------------------------

    def _param(self, name: str) -> Any:
        return parameter_value(self, name)

    def _check_parameters(self) -> None:
        """Validate the start-up parameters; a learner that cannot run says why and exits."""
        problems = []
        if self._param("method") not in METHODS:
            problems.append(f"method must be one of {', '.join(METHODS)}, got "
                            f"{self._param('method')!r}")
        k_min, k_max = self._param("k_min"), self._param("k_max")
        if not 1 <= k_min <= k_max:
            problems.append(f"k_min and k_max must satisfy 1 <= k_min <= k_max, got {k_min} and "
                            f"{k_max}")
        if self._param("restarts") < 1:
            problems.append(f"restarts must be >= 1, got {self._param('restarts')}")
        if not 0.0 <= self._param("reg_covar") < 1.0:
            problems.append(f"reg_covar must be in [0, 1) (0: the method's default), got "
                            f"{self._param('reg_covar')}")
        for check in (self._policy_options,
                      lambda: TrialEndRule(1.0, self._param("min_speed"),
                                           self._param("settle_time"))):
            try:
                check()
            except ValueError as exc:
                problems.append(str(exc))
        if problems:
            raise ValueError("; ".join(problems))

    def _policy_options(self) -> dict[str, Any]:
        options = {name: self._param(name) for name in
                   ("lambda_max", "exploration_norm", "optimizer", "first_step", "multiway",
                    "alpha")}
        PolicyOptions.from_dict(options)  # validates
        return options

    def _log(self, ok: bool, message: str) -> None:
        # Two call sites: rclpy refuses one call site logging at two severities.
        if ok:
            self.get_logger().info(message)
        else:
            self.get_logger().error(message)

    # -- start-up: resume or fit -------------------------------------------------------------

    def _start_up(self) -> None:
        resumed = self._store.latest()
        if resumed is not None:
            path, model, problems = resumed
            for problem in problems:
                self.get_logger().warning(f"skipped an unreadable checkpoint: {problem}")
            self._install(model, str(path))
            message = (f"resumed {model.method} model from {path} (K={model.n_components}, "
                       f"{model.n_updates} updates)")
            self.get_logger().info(message)
            self._publish_status(message)
            return
        bags = self._param("demo_bags")
        if bags:
            ok, message = self._fit(bags, self._param("method"), self._param("joints"),
                                    self._param("k_min"), self._param("k_max"),
                                    self._param("restarts"), self._param("seed"),
                                    self._param("reward_weighted"))
            self._log(ok, message)
            self._publish_status(message if ok else f"start-up fit failed: {message}")
            return
        self._publish_status("no model fitted yet: call ~/fit with demonstration bags")
        self.get_logger().info("learner ready; no model fitted yet (call ~/fit)")

    # -- model bookkeeping -------------------------------------------------------------------

    def _install(self, model: LearnedModel, checkpoint: str) -> None:
        self._model = model
        self._index_cache.clear()  # the new model's joints may be others
        self._checkpoint = checkpoint
        self._trials_on_model = 0
        self._query_policy = model.policy(self._rng_seed("query"))
        self._query_previous = None

    def _rng_seed(self, purpose: str) -> int:
        """A seed from the `seed` parameter, the purpose, the model's update count and the
        trials started on this model: a resumed or rebuilt learner continues the same random
        streams (a trial run again after a lost attempt repeats it exactly), and a trial that
        could not be merged is followed by a different one."""
        n = self._model.n_updates if self._model is not None else 0
        return trial_seed(self._param("seed"), purpose, n,
                          self._trials_on_model if purpose == "trial" else 0)

    def _commit(self, model: LearnedModel) -> tuple[str, OSError | None]:
        """Checkpoint ``model`` and serve it; on a failed write keep the last good model.

        Returns the checkpoint's path, or ("", the error)."""
        try:
            checkpoint = str(self._store.save(model))
        except OSError as exc:
            return "", exc
        self._install(model, checkpoint)
        return checkpoint, None

    def _status(self, message: str) -> ModelStatus:
        status = ModelStatus()
        status.header.stamp = self.get_clock().now().to_msg()
        status.message = message
        model = self._model
        if model is None:
            status.method = self._param("method")
            status.joints = list(self._param("joints"))
            status.fitted = False
            status.log_likelihood = status.bic = status.max_trial_duration = math.nan
            return status
        status.method = model.method
        status.joints = list(model.joints)
        status.fitted = True
        status.n_components = model.n_components
        status.n_points = model.n_points
        status.total_weight = model.total_weight
        status.log_likelihood = model.log_likelihood
        status.bic = model.bic
        status.n_updates = model.n_updates
        status.checkpoint = self._checkpoint
        status.max_trial_duration = model.max_rollout_duration
        status.reward_weighted = model.reward_weighted
        status.merged_bags = list(model.sources)
        return status

    def _publish_status(self, message: str) -> ModelStatus:
        status = self._status(message)
        self._status_pub.publish(status)
        return status

    # -- ~/fit -------------------------------------------------------------------------------

    def _fit(self, bags: list[str], method: str, joints: list[str], k_min: int, k_max: int,
             restarts: int, seed: int, reward_weighted: bool) -> tuple[bool, str]:
        if self._trial_active:
            return False, "a trial is active: call ~/stop_trial before fitting"
        if method not in METHODS:
            return False, f"method must be one of {', '.join(METHODS)}, got {method!r}"
        if not 1 <= k_min <= k_max:
            return False, f"k_min and k_max must satisfy 1 <= k_min <= k_max, got {k_min}, {k_max}"
        if restarts < 1:
            return False, f"restarts must be >= 1, got {restarts}"
        t0 = time.monotonic()
        try:
            demos, joints = load_demonstrations(bags, joints or None)
            dataset = build_dataset(demos, smoothing=self._param("smoothing"),
                                    rest_speed=self._param("rest_speed"))
            model = fit_model(dataset, joints, method, k_range=range(k_min, k_max + 1),
                              n_init=restarts, random_state=seed,
                              reward_weighted=reward_weighted,
                              reg_covar=self._param("reg_covar") or None,
                              **self._policy_options())
        except (BagError, ValueError) as exc:
            return False, f"fit failed: {exc}"
        checkpoint, error = self._commit(model)
        if error:
            return False, f"fit done but the checkpoint could not be written: {error}"
        message = (f"fitted {method} on {len(demos)} bag(s), {model.n_points} points, joints "
                   f"{', '.join(joints)}: K={model.n_components} by BIC over {k_min}..{k_max} x "
                   f"{restarts} restarts in {time.monotonic() - t0:.2f} s; checkpoint "
                   f"{checkpoint}")
        return True, message

    def _on_fit(self, request: FitModel.Request, response: FitModel.Response
                ) -> FitModel.Response:
        if not request.bag_paths:
            response.ok, response.message = False, "bag_paths is empty: give demonstration bags"
        else:
            response.ok, response.message = self._fit(
                list(request.bag_paths), request.method or self._param("method"),
                list(request.joints) or list(self._param("joints")),
                request.k_min or self._param("k_min"), request.k_max or self._param("k_max"),
                request.restarts or self._param("restarts"), request.seed,
                request.reward_weighted)
        self._log(response.ok, response.message)
        response.status = self._publish_status(response.message) if response.ok \
            else self._status(response.message)
        return response

    # -- ~/query_velocity --------------------------------------------------------------------

    def _on_query(self, request: QueryVelocity.Request,
                  response: QueryVelocity.Response) -> QueryVelocity.Response:
        model = self._model
        if model is None:
            response.ok = False
            response.message = "no model is fitted: call ~/fit with demonstration bags first"
            return response
        position = np.asarray(request.position, dtype=float)
        if position.shape != (model.n_dims,):
            response.ok = False
            response.message = (f"position must hold {model.n_dims} values, one per joint "
                                f"({', '.join(model.joints)}), got {len(position)}")
            return response
        if not np.isfinite(position).all():
            response.ok = False
            response.message = f"position must be finite, got {position.tolist()}"
            return response
        previous = None if request.reset else self._query_previous
        velocity, info = self._query_policy.velocity(position, previous)
        self._query_previous = velocity
        response.ok, response.message = True, ""
        response.velocity = velocity.tolist()
        response.mean_velocity = info.mean_velocity.tolist()
        response.exploration = float(info.exploration)
        response.iterations = int(info.iterations)
        return response

    # -- trials and streaming ----------------------------------------------------------------

    def _on_start_trial(self, request: Trigger.Request, response: Trigger.Response
                        ) -> Trigger.Response:
        if self._model is None:
            response.success, response.message = False, "no model is fitted: call ~/fit first"
        elif self._trial_active:
            response.success, response.message = False, "a trial is already active"
        else:
            # None unless streaming: the 500 Hz path then returns at once.
            self._trial_policy = self._model.policy(self._rng_seed("trial")) \
                if self._param("stream") else None
            self._trials_on_model += 1
            self._previous = None
            self._last_stamp = None
            self._stats = _TrialStats()
            self._end_rule = TrialEndDetector(TrialEndRule(
                max_duration=self._model.max_rollout_duration,
                min_speed=self._param("min_speed"), settle_time=self._param("settle_time"))
            ) if self._param("auto_stop") else None
            self._summary = None
            self._trial_active = True
            response.success = True
            response.message = (f"trial started: streaming {self._model.method} velocities for "
                                f"{', '.join(self._model.joints)}" if self._param("stream")
                                else "trial started (stream is false: no commands)")
        self.get_logger().info(response.message)
        return response

    def _on_stop_trial(self, request: Trigger.Request, response: Trigger.Response
                       ) -> Trigger.Response:
        if not self._trial_active:
            response.success, response.message = False, "no trial is active"
            return response
        self._trial_active = False
        summary = self._summary or self._end_stream("stopped by ~/stop_trial")
        response.success = True
        response.message = (f"trial stopped after {summary.commands} commands over "
                            f"{summary.duration:.3f} s ({summary.stop_reason}); mean exploration "
                            f"{summary.mean_exploration:.3f}, peak speed "
                            f"{summary.peak_speed:.3f} rad/s")
        self.get_logger().info(response.message)
        return response

    def _skip(self, describe: Callable[[], str]) -> None:
        """A joint state that gets no command: counted, and logged at most every 2 s
        (``describe`` says what was wrong with it, called only when logging)."""
        self._stats.skipped += 1
        now = time.monotonic()
        if now - self._last_skip_log > _SKIP_LOG_PERIOD:
            self._last_skip_log = now
            self.get_logger().warning(
                f"joint state {describe()} (expected joints {', '.join(self._model.joints)}): no "
                f"command sent ({self._stats.skipped} skipped so far)")

    def _end_stream(self, reason: str) -> TrialSummary:
        """Stop streaming, leave the robot still and say what the trial's stream did."""
        self._trial_policy = None
        # The last command a controller holds is zero.
        self._command.data = array("d", bytes(8 * self._model.n_dims))
        self._command_pub.publish(self._command)
        self._summary = self._stats.message(self.get_clock().now().to_msg(), reason)
        self._summary_pub.publish(self._summary)
        return self._summary

    def _joint_index(self, names: tuple[str, ...]) -> np.ndarray | None:
        """Indices of `joints` in a JointState's names (cached per name list), None when one is
        missing."""
        index = self._index_cache.get(names, False)
        if index is False:
            where = {n: i for i, n in enumerate(names)}
            joints = self._model.joints
            index = None if any(j not in where for j in joints) else \
                np.array([where[j] for j in joints], dtype=np.intp)
            if len(self._index_cache) > 64:
                self._index_cache.clear()
            self._index_cache[names] = index
        return index

    def _on_state(self, msg: JointState) -> None:
        """The 500 Hz path: one command per joint state while a trial is active."""
        policy = self._trial_policy
        if policy is None:
            return
        index = self._joint_index(tuple(msg.name))
        if index is None or len(msg.position) != len(msg.name):
            self._skip(lambda: "without " + (", ".join(
                j for j in self._model.joints if j not in msg.name) or "a position per name"))
            return
        stamp = (msg.header.stamp.sec, msg.header.stamp.nanosec)
        if stamp == self._last_stamp and stamp != (0, 0):
            return  # a state published again (a lockstep sim waiting): answered already
        self._last_stamp = stamp
        state = np.frombuffer(msg.position, dtype=float)[index]
        if not np.isfinite(state).all():
            self._skip(lambda: f"with non-finite positions {state.tolist()}")
            return
        velocity, info = policy.velocity(state, self._previous)
        self._previous = velocity
        command = array("d")
        command.frombytes(velocity.tobytes())
        self._command.data = command
        self._command_pub.publish(self._command)
        t = stamp[0] + 1e-9 * stamp[1]
        speed = math.sqrt(float(velocity @ velocity))
        self._stats.add(t, speed, info)
        if self._end_rule is None:
            return
        reason = self._end_rule.update(t, speed)
        if reason is not None:
            self._end_stream(reason)
            self.get_logger().info(f"trial stream ended: {reason}")

    # -- ~/update ----------------------------------------------------------------------------

    def _on_update(self, request: UpdateModel.Request, response: UpdateModel.Response
                   ) -> UpdateModel.Response:
        response.ok, response.message = self._update(request)
        self._log(response.ok, response.message)
        response.status = self._publish_status(response.message) if response.ok \
            else self._status(response.message)
        return response

    def _update(self, request: UpdateModel.Request) -> tuple[bool, str]:
        model = self._model
        if model is None:
            return False, "no model is fitted: call ~/fit before ~/update"
        if self._trial_active:
            return False, "a trial is active: call ~/stop_trial before updating"
        try:
            if request.bag_path:
                trial, _ = load_demonstration(request.bag_path, model.joints)
                positions, stamps, source = trial.positions, trial.stamps, request.bag_path
            else:
                if request.n_joints != model.n_dims:
                    return False, (f"n_joints must be {model.n_dims} (joints "
                                   f"{', '.join(model.joints)}), got {request.n_joints}")
                flat = np.asarray(request.positions, dtype=float)
                if flat.size == 0 or flat.size % model.n_dims:
                    return False, (f"positions must be a row-major (T x {model.n_dims}) "
                                   f"trajectory, got {flat.size} values")
                if not request.dt > 0:
                    return False, f"dt must be > 0 s for an inline trajectory, got {request.dt}"
                positions, stamps = flat.reshape(-1, model.n_dims), float(request.dt)
                source = f"inline trajectory {model.n_updates + 1}"
            weight = request.weight if request.weight > 0 else 1.0
            updated = model.update(positions, stamps, success=request.success,
                                   failure_mode=request.failure_mode, reward=request.reward,
                                   weight=weight, random_state=self._rng_seed("update"),
                                   source=source)
        except (BagError, ValueError) as exc:
            return False, f"update rejected: {exc}"
        checkpoint, error = self._commit(updated)
        if error:
            return False, f"update not applied: the checkpoint could not be written: {error}"
        record = updated.last_update
        reward = "" if math.isnan(record["reward"]) else f", reward {record['reward']:.3f}"
        return True, (f"merged {record['n_points']} points of {source} "
                      f"({'success' if record['success'] else 'failure'}"
                      f"{', ' + record['failure_mode'] if record['failure_mode'] else ''}{reward}"
                      f", weight {record['weight']:g}) into class "
                      f"{record['class'] or 'all'}; update {updated.n_updates}; checkpoint "
                      f"{checkpoint}")


class _TrialStats:
    """Running summary of one trial's stream."""

    def __init__(self) -> None:
        self.commands = 0
        self.skipped = 0
        self._first = self._last = None
        self._eps_sum = self._eps_max = self._iter_sum = self._peak = 0.0

    def add(self, t: float, speed: float, info: Any) -> None:
        """One command: at state time ``t`` [s], of norm ``speed`` [rad/s]."""
        if self._first is None:
            self._first = t
        self._last = t
        self.commands += 1
        self._eps_sum += info.exploration
        self._eps_max = max(self._eps_max, info.exploration)
        self._iter_sum += info.iterations
        self._peak = max(self._peak, speed)

    def message(self, stamp: Any, stop_reason: str) -> TrialSummary:
        n = max(self.commands, 1)
        summary = TrialSummary(commands=self.commands, skipped_states=self.skipped,
                               stop_reason=stop_reason,
                               duration=(self._last - self._first) if self._first is not None
                               else 0.0,
                               mean_exploration=self._eps_sum / n, max_exploration=self._eps_max,
                               mean_iterations=self._iter_sum / n, peak_speed=self._peak)
        summary.header.stamp = stamp
        return summary


def main(args: list[str] | None = None) -> None:
    rclpy.init(args=args)
    node = start_node("learner", LearnerNode)
    if node is None:
        sys.exit(2)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
