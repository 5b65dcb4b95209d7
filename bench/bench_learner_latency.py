#!/usr/bin/env python3
"""Round-trip latency of the learner node's stream at 500 Hz and 1 kHz, against a trivial echo
node, with fits and queries running beside the stream.

Usage (after ``source env.sh``)::

    python bench/bench_learner_latency.py                  # 500 Hz and 1 kHz, 10 s per case
    python bench/bench_learner_latency.py --rates 1000 --seconds 5 --no-load
    python bench/bench_learner_latency.py --priority 50    # stream, echo and pinger SCHED_FIFO
    python bench/bench_learner_latency.py --rounds 3 --seconds 5   # cases in turn, pooled
    LFF_BENCH_LOAD=queries python bench/bench_learner_latency.py   # only the queries as load

A separate process (the pinger) publishes sensor_msgs/JointState on /joint_states at the rate
(absolute deadlines) and timestamps each std_msgs/Float64MultiArray reply on
/velocity_controller/commands with the middleware's reception time (so the pinger's own executor,
waiting for a core under the load, is not charged to the node it measures). Measured one after the other, at each rate:

(a) the echo node, a node that copies the positions to the command topic: the floor that rclpy
    and DDS set on this machine (replies carry the sequence number, so matching is exact);
(a') unless --no-load, the same echo beside the load below, which a learner that streams
    nothing (it listens on another topic) serves: what the load costs any node on the 2 cores
    (the fit's worker process takes one core, the query clients' process much of the other);
(b) the learner node streaming DMM velocities, K = 8, from a model fitted on
    - D = 1: the shipped FlipUp demonstrations (bags/flipup/), states replayed from them;
    - D = 7: two synthetic 7-joint WAM demonstrations (too little / too much), written to bags;
    with the load (unless --no-load): a third process starts a long fit (K 18-20 x 20
    restarts, seconds of EM) just before the trial and runs two clients of ~/query_velocity at
    about 100 Hz each all through the measurement.
    A learner reply carries no sequence number, so each is matched to the state whose command
    it is: the benchmark repeats the learner's work in process (the same fit, the same policy,
    first_step mean so that no random draw is involved) and matches each reply to the first
    state after the last matched one whose command, from the previous reply's warm start, it
    equals (to 1e-9 relative; the closest one when none does, counted and printed). Matching replies in order instead charges every drop to all
    later replies (one period each): that is what this benchmark did before, and its "the
    stream falls 0.43 s behind under load" was 213 drops x 2 ms.

The pinger keeps its heap out of the collector while it times, and a state whose period it
missed (the process stalled; 20-30 ms stalls were seen) is not sent late: sending the backlog
at once overflowed the receivers' 5-deep queues, which this benchmark had counted as the
nodes' drops. Such states are printed and left out of the counts.

Printed per case: replies, drops (states sent without a reply, as the pinger counts them, and as
the learner's ~/status counts them from its publisher's sequence numbers), p50 / p99 / max round trip
[ms], and the ratios learner/echo of p50 and p99, against the echo alone and the loaded echo;
with the load, for each case and round, how many queries per second the load's clients got
answered while the states were sent and their round trip (a learner holds a query that would
delay the next state until that state is answered, which lowers the clients' rate a little).
Targets: no drops, learner p99 within 1.25 x the echo's p99. The machine is shared: compare
numbers from the same run, and with ``--rounds`` the cases take turns, so that a busier minute
of the host falls on all of them rather than on whichever case ran in it. ``--priority N`` runs
the learner's stream thread and its middleware's threads (its ``stream_priority``), the echo's
likewise and the pinger (the robot driver's side) under SCHED_FIFO N (:mod:`lff_common.realtime`; where that is refused, each says
so and runs at normal priority).
"""
from __future__ import annotations

import argparse
import gc
import json
import math
import os
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

from lff_common.bags.sets import training_set

ROOT = Path(__file__).resolve().parent.parent
WAM_JOINTS = ["wam/base_yaw_joint", "wam/shoulder_pitch_joint", "wam/shoulder_yaw_joint",
              "wam/elbow_pitch_joint", "wam/wrist_yaw_joint", "wam/wrist_pitch_joint",
              "wam/palm_yaw_joint"]


REPLY_QUEUE = 2000
"""The pinger's queue of replies: 2 s at 1 kHz."""


def load_kinds() -> list[str]:
    """What the load runs: ``LFF_BENCH_LOAD`` (``fit``, ``queries`` or both, comma-separated;
    default both), for a breakdown of what the load costs the stream."""
    return os.environ.get("LFF_BENCH_LOAD", "fit,queries").split(",")


# -- the two node processes of the benchmark ----------------------------------------------------

def run_echo(priority: int) -> None:
    """The floor: copy each JointState's positions to a Float64MultiArray at once (its thread
    and the middleware's under SCHED_FIFO ``priority`` when > 0, as the learner's stream is
    given; its start-up heap out of the collector, as the learner's)."""
    from lff_common.realtime import native_threads, set_stream_priority

    before = native_threads()
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.qos import qos_profile_sensor_data
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray

    rclpy.init()
    node = rclpy.create_node("echo")
    pub = node.create_publisher(Float64MultiArray, "/velocity_controller/commands",
                                qos_profile_sensor_data)
    out = Float64MultiArray()

    def on_state(msg: JointState) -> None:
        out.data = msg.position
        pub.publish(out)

    node.create_subscription(JointState, "/joint_states", on_state, qos_profile_sensor_data)
    # as every node program of the project does (lff_common.ros.startup.start_node): a full
    # collection of this heap took 5.5 ms, which the learner does not pay either
    gc.freeze()
    scheduling = set_stream_priority(priority, native_threads() - before)[1]
    if scheduling:
        print(f"echo thread: {scheduling}", flush=True)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    rclpy.try_shutdown()


def run_pinger(joints: list[str], states_file: str, seconds: float, result_file: str,
               start_trial: bool, rate: float, priority: int) -> None:
    """Publish states at ``rate``, record when each reply arrives (every thread of the process
    under SCHED_FIFO ``priority`` when > 0: the robot driver's side)."""
    from lff_common.realtime import set_thread_priority

    scheduling = set_thread_priority(priority)[1]  # before any thread starts: all inherit it
    if scheduling:
        print(f"pinger: {scheduling}", flush=True)
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray
    from std_srvs.srv import Trigger

    states = np.load(states_file)
    rclpy.init()
    node = rclpy.create_node("pinger")
    # (arrival [s, system clock], the command): the middleware's reception time, and a deep
    # queue, so that this process's own executor waiting for a core under the load neither
    # delays nor drops a reply (at depth 5 it dropped replies the learner had sent)
    replies: list[tuple[float, list[float]]] = []
    node.create_subscription(
        Float64MultiArray, "/velocity_controller/commands",
        lambda m, info: replies.append((info["received_timestamp"] * 1e-9, m.data.tolist())),
        QoSProfile(depth=REPLY_QUEUE, reliability=ReliabilityPolicy.BEST_EFFORT))
    pub = node.create_publisher(JointState, "/joint_states", qos_profile_sensor_data)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    threading.Thread(target=executor.spin, daemon=True).start()
    deadline = time.monotonic() + 30
    while pub.get_subscription_count() < 1 or node.count_publishers(
            "/velocity_controller/commands") < 1:
        if time.monotonic() > deadline:
            raise SystemExit("pinger: no peer discovered in 30 s")
        time.sleep(0.01)
    if start_trial:
        client = node.create_client(Trigger, "/learner/start_trial")
        client.wait_for_service(timeout_sec=30)
        done = threading.Event()
        client.call_async(Trigger.Request()).add_done_callback(lambda _f: done.set())
        done.wait(30)
    time.sleep(0.5)  # let discovery settle on both sides before timing starts
    replies.clear()
    msg = JointState(name=joints)
    n = int(seconds * rate)
    period_ns = round(1e9 / rate)
    sent = np.empty(n)
    late = np.zeros(n, dtype=bool)
    # no full collection of this process's heap in the timed loop (~ms each)
    gc.freeze()
    gc.disable()
    t0 = time.perf_counter() + 0.01
    for i in range(n):
        target = t0 + i / rate
        while (now := time.perf_counter()) < target:
            if target - now > 0.0003:
                time.sleep(target - now - 0.0002)
        sent[i] = time.time_ns() * 1e-9  # the clock of the replies' reception times
        if now - target > 1.0 / rate:
            # this process stalled past the state's period: a driver sends its current state,
            # not a backlog (a burst of them would overflow the receiver's 5-deep queue)
            late[i] = True
            continue
        state = states[i % len(states)]
        msg.position = [float(i), *state[1:]] if not start_trial else state.tolist()
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod((i + 1) * period_ns,
                                                                1_000_000_000)
        pub.publish(msg)
    gc.enable()
    time.sleep(0.2)
    arrivals = list(replies)
    counted = None
    if start_trial:  # what the learner itself counted, in its status after the trial
        from lff_msgs.msg import ModelStatus
        from lff_common import interfaces
        from lff_common.ros.qos import profile
        statuses = []
        node.create_subscription(ModelStatus, "/learner/status", statuses.append,
                                 profile(interfaces.STATUS_QOS))
        stop = node.create_client(Trigger, "/learner/stop_trial")
        done = threading.Event()
        stop.call_async(Trigger.Request()).add_done_callback(lambda _f: done.set())
        done.wait(30)
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and not any("trial ended" in s.message
                                                      for s in statuses):
            time.sleep(0.05)
        counted = next((s.dropped_states for s in reversed(statuses)
                        if "trial ended" in s.message), None)
    rclpy.try_shutdown()
    Path(result_file).write_text(json.dumps({"sent": sent.tolist(), "late": late.tolist(),
                                             "replies": arrivals, "learner_dropped": counted}))


def run_load(bags: list[str], seconds: float, state: list[float], query_log: str) -> None:
    """What runs beside the stream: a long fit started just before the trial, and two
    ~/query_velocity clients at about 100 Hz each, asking for the first step of a trajectory
    (the search with Multi-way starts, the dearest query) at ``state``. Each answered query's
    (end [s, system clock], round trip [s]) goes to ``query_log`` (JSON) when the load ends."""
    import rclpy
    from rclpy.executors import MultiThreadedExecutor

    from lff_common.ros.calls import PeerError, call
    from lff_msgs.srv import FitModel, QueryVelocity

    rclpy.init()
    node = rclpy.create_node("load")
    executor = MultiThreadedExecutor(num_threads=3)
    executor.add_node(node)
    threading.Thread(target=executor.spin, daemon=True).start()
    fit = node.create_client(FitModel, "/learner/fit")
    end = time.monotonic() + seconds + 5.0

    def long_fit() -> None:
        try:
            call(fit, FitModel.Request(bag_paths=bags, k_min=18, k_max=20, restarts=20),
                 seconds + 120.0)
        except PeerError:
            pass

    def queries(k: int) -> None:
        client = node.create_client(QueryVelocity, "/learner/query_velocity")
        client.wait_for_service(timeout_sec=30)
        while time.monotonic() < end:
            sent = time.perf_counter()
            try:
                reply = call(client, QueryVelocity.Request(position=state, previous=[]), 1.0)
            except PeerError:
                continue
            if not reply.ok:
                raise SystemExit(f"the load's query was refused: {reply.message}")
            answered.append((time.time(), time.perf_counter() - sent))
            time.sleep(0.01)

    kinds = load_kinds()
    threads = ([threading.Thread(target=long_fit, daemon=True)] if "fit" in kinds else []) + \
        [threading.Thread(target=queries, args=(k,), daemon=True) for k in range(2)
         if "queries" in kinds]
    for thread in threads:
        thread.start()
    answered: list[tuple[float, float]] = []
    print("load running", flush=True)
    try:
        while time.monotonic() < end:
            time.sleep(0.1)
    except KeyboardInterrupt:  # the benchmark stops the load when the pinger is done
        pass
    finally:
        Path(query_log).write_text(json.dumps(answered))
    rclpy.try_shutdown()


# -- orchestration -----------------------------------------------------------------------------

MATCH_RTOL = 1e-9
"""How closely a learner reply must equal a state's command to be matched to it."""
MATCH_WINDOW = 500
"""How many states after the last matched one a reply may answer."""


def round_trips(result: dict, matcher: "ReplyMatcher | None"
                ) -> tuple[np.ndarray, np.ndarray, int]:
    """Round trips [ms], the indices of the states sent without a reply, and the number the
    pinger did not send (it was late for them); ``matcher`` None: the echo, whose replies
    return the sequence number first."""
    sent = np.asarray(result["sent"])
    late = np.asarray(result["late"], dtype=bool)
    arrival = np.array([t for t, _ in result["replies"]])
    if matcher is None:
        seq = np.array([int(v[0]) for _, v in result["replies"]], dtype=int)
    else:
        # a reply answers a state sent before it arrived
        latest = np.searchsorted(sent, arrival) - 1
        seq = np.array([matcher.match(np.asarray(v, dtype=float), last, late)
                        for (_, v), last in zip(result["replies"], latest)], dtype=int)
    ok = (seq >= 0) & (seq < len(sent))
    rtt = (arrival[ok] - sent[seq[ok]]) * 1e3
    answered = np.zeros(len(sent), dtype=bool)
    answered[seq[ok]] = True
    return rtt, np.flatnonzero(~late & ~answered), int(late.sum())


def runs(indices: np.ndarray) -> str:
    """Consecutive indices as ranges, the first five: "0-160, 2400"."""
    if not len(indices):
        return ""
    breaks = np.flatnonzero(np.diff(indices) > 1)
    starts, ends = indices[np.r_[0, breaks + 1]], indices[np.r_[breaks, len(indices) - 1]]
    text = [f"{a}" if a == b else f"{a}-{b}" for a, b in zip(starts[:5], ends[:5])]
    return ", ".join(text) + (f" and {len(starts) - 5} more runs" if len(starts) > 5 else "")


class ReplyMatcher:
    """Which state each learner reply answers, by doing the learner's work again.

    Each reply is compared with the commands of the states after the last matched one,
    computed from the previous reply's warm start. A reply equal to one of them (to
    :data:`MATCH_RTOL`) is matched exactly. One that equals none (a reply lost on the way back
    gave the learner a warm start the pinger never saw) is matched to the closest command in
    the window, counted in ``approximate``, and the search goes on from it.

    Parameters
    ----------
    params : the learner's parameters (its fit is repeated, with the same seed)
    joints, states : what the pinger sends, ``states[i % len(states)]`` as state i
    """

    def __init__(self, params: dict, joints: list[str], states: np.ndarray) -> None:
        from lff_learner.config import LEARNER
        from lff_learner.server import fit_from_bags

        config = LEARNER.config(params)
        model = fit_from_bags(list(params["demo_bags"]), joints, None, params, False)
        self.policy = model.policy(0)
        self.envelope = model.envelope(config.region_margin)
        order = [joints.index(j) for j in model.joints]
        self.states = states[:, order]
        self.next, self.approximate = 0, 0
        self.previous: np.ndarray | None = None

    def match(self, reply: np.ndarray, latest: int, unsent: np.ndarray) -> int:
        """The index of the state ``reply`` answers, at most ``latest`` and not ``unsent``
        (-1: none left)."""
        warm = self.policy.warm_start
        best = (math.inf, -1, None)
        for i in range(self.next, min(self.next + MATCH_WINDOW, latest + 1)):
            if unsent[i]:
                continue
            self.policy.resume(warm)
            velocity, _ = self.policy.velocity(self.states[i % len(self.states)], self.previous)
            command, _ = self.envelope.bound(velocity)
            error = float(np.max(np.abs(command - reply) / (1e-12 + np.abs(reply))))
            if error < best[0]:
                best = (error, i, self.policy.warm_start)
            if error <= MATCH_RTOL:
                break
        error, i, matched = best
        self.policy.resume(matched if i >= 0 else warm)
        if i < 0:
            return -1
        self.approximate += error > MATCH_RTOL
        self.previous, self.next = reply.copy(), i + 1
        return i


def synthetic_wam_bags(directory: Path) -> list[str]:
    from lff_common.bags import DemoInfoData, JointStates, write_demo_bag

    t = np.arange(0.0, 2.0, 1.0 / 500.0)
    paths = []
    for amplitude, mode in ((0.8, "too_little"), (1.2, "too_much")):
        s = np.clip((t - 0.2) / 1.5, 0.0, 1.0)
        shape = 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5
        lag = np.linspace(0.0, 0.1, 7)
        positions = np.stack([np.interp(t - d, t, shape) for d in lag], 1)
        positions = positions * amplitude * np.linspace(0.5, 1.0, 7)
        info = DemoInfoData(task="bench", robot="wam", joints=tuple(WAM_JOINTS), labelled=True,
                            failure_mode=mode, kind="kinesthetic", demonstrator="bench")
        paths.append(str(write_demo_bag(directory / mode, JointStates(
            WAM_JOINTS, t, positions), info)))
    return paths


def replay_states(bags: list[str], joints: list[str] | None) -> tuple[np.ndarray, list[str]]:
    """The demonstrations' moving states, rest left out (at rest consecutive states, and so
    their commands, are equal, and replies could not be told apart)."""
    from lff_learner.dataset import REST_SPEED, trajectory_points
    from lff_learner.demos import load_trajectories

    demos, joints = load_trajectories(bags, joints)
    moving = [trajectory_points(d.positions, d.stamps, rest_speed=REST_SPEED)[0] for d in demos]
    return np.vstack([m[:, :len(joints)] for m in moving]), list(joints)


def measure(case: str, group, workdir: Path, seconds: float, rate: float, joints: list[str],
            states: np.ndarray, learner_params: dict | None, load: bool, priority: int,
            load_learner: dict | None = None) -> tuple[np.ndarray, int, int | None]:
    """Round trips [ms], the pinger's drops and the learner's own count of drops.

    ``learner_params`` None: the echo, beside ``load_learner`` (the parameters of a learner that
    streams nothing, for the load to work on) when ``load``."""
    from lff_common.processes import ros2_run

    states_file = workdir / f"{case}_states.npy"
    np.save(states_file, states)
    result_file = workdir / f"{case}.json"
    query_log = workdir / f"{case}_queries.json"
    loader = learner = None
    if learner_params is not None or load:
        # the echo under load: a learner that streams nothing (it listens elsewhere) does the
        # load's fit and answers its queries, on the same machine as the echo
        params = learner_params or {**load_learner, "state_topic": "/bench/unused"}
        learner = group.start(f"{case}_learner", ros2_run("lff_learner", "learner",
                                                          {**params,
                                                           "stream_priority": priority}))
        if not learner.wait_for_output("fitted", 120):
            raise SystemExit(f"{case}: the learner did not fit:\n{learner.log_text()}")
        if load:
            loader = group.start(f"{case}_load", [
                sys.executable, __file__, "--role", "load", "--seconds", str(seconds),
                "--bags", json.dumps(list(params["demo_bags"])),
                # a state of the model the load queries (the echo's carry its sequence first)
                "--query-state", json.dumps(
                    (states[0] if learner_params is not None else states[0, 1:]).tolist()),
                "--query-log", str(query_log)])
            if not loader.wait_for_output("load running", 60):
                raise SystemExit(f"{case}: the load did not start:\n{loader.log_text()}")
            time.sleep(1.0)  # the long fit is under way before the trial starts
    echo = None
    if learner_params is None:
        echo = group.start(f"{case}_echo", [sys.executable, __file__, "--role", "echo",
                                            "--priority", str(priority)])
    pinger = group.start(f"{case}_pinger", [
        sys.executable, __file__, "--role", "pinger", "--joints", json.dumps(joints),
        "--states", str(states_file), "--seconds", str(seconds), "--result", str(result_file),
        "--rate", str(rate), "--priority", str(priority),
        *([] if learner_params is None else ["--start-trial"])])
    pinger.popen.wait(seconds + 120)
    for process in (loader, echo, learner):
        if process is not None:
            process.stop()
    if not result_file.exists():
        raise SystemExit(f"{case}: the pinger wrote no result:\n{pinger.log_text()}")
    result = json.loads(result_file.read_text())
    matcher = None if learner_params is None else ReplyMatcher(learner_params, joints, states)
    rtt, unanswered, late = round_trips(result, matcher)
    if len(unanswered):
        print(f"{case}: states without a reply: {runs(unanswered)} (of {len(result['sent'])})",
              flush=True)
    if matcher is not None and matcher.approximate:
        print(f"{case}: {matcher.approximate} of {len(rtt)} replies matched to the closest "
              "command (a lost reply changed the learner's warm start)", flush=True)
    if late:
        print(f"{case}: the pinger stalled past {late} states' periods and did not send them",
              flush=True)
    if query_log.exists():
        print(f"{case}: {query_figures(json.loads(query_log.read_text()), result['sent'])}",
              flush=True)
    return rtt, len(unanswered), result.get("learner_dropped")


def query_figures(answered: list[list[float]], sent: list[float]) -> str:
    """The load's queries answered while the states were sent: how many per second, and their
    round trip p50 / p99 (the price of answering them between states)."""
    timed = [trip for end, trip in answered if sent[0] <= end <= sent[-1]]
    if not timed:
        return "no query answered while timed"
    p50, p99 = np.percentile(np.array(timed) * 1e3, [50, 99])
    return (f"{len(timed) / (sent[-1] - sent[0]):.0f} queries/s answered while timed, round trip "
            f"p50 / p99 {p50:.2f} / {p99:.2f} ms")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--role", choices=["bench", "echo", "pinger", "load"], default="bench")
    ap.add_argument("--seconds", type=float, default=10.0, help="per case and round")
    ap.add_argument("--rounds", type=int, default=1,
                    help="measure the cases this many times in turn and pool each case's "
                         "rounds, so that all cases share the machine's changing load")
    ap.add_argument("--rates", type=float, nargs="+", default=[500.0, 1000.0])
    ap.add_argument("--rate", type=float, default=500.0)
    ap.add_argument("--no-load", action="store_true", help="nothing beside the stream")
    ap.add_argument("--priority", type=int, default=0,
                    help="SCHED_FIFO priority of the learner's stream, the echo and the pinger "
                         "(0: normal)")
    ap.add_argument("--joints", default="[]")
    ap.add_argument("--bags", default="[]")
    ap.add_argument("--query-state", default="[0.0]")
    ap.add_argument("--query-log", default=os.devnull)
    ap.add_argument("--states")
    ap.add_argument("--result")
    ap.add_argument("--start-trial", action="store_true")
    ap.add_argument("--flipup-bags", nargs="*", default=[
        str(b) for b in training_set(ROOT / "bags", "flipup")])
    args = ap.parse_args()
    if args.role == "echo":
        return run_echo(args.priority)
    if args.role == "pinger":
        return run_pinger(json.loads(args.joints), args.states, args.seconds, args.result,
                          args.start_trial, args.rate, args.priority)
    if args.role == "load":
        return run_load(json.loads(args.bags), args.seconds, json.loads(args.query_state),
                        args.query_log)

    from lff_common.processes import ProcessGroup

    os.environ.setdefault("ROS_DOMAIN_ID", str(np.random.default_rng().integers(1, 100)))
    with tempfile.TemporaryDirectory() as tmp, ProcessGroup(log_dir=Path(tmp) / "logs") as group:
        workdir = Path(os.environ.get("LFF_BENCH_DIR", tmp))
        flipup = args.flipup_bags
        if not flipup:
            raise SystemExit("no FlipUp demonstrations in bags/flipup/: give --flipup-bags")
        d1_states, d1_joints = replay_states(flipup, None)
        wam_bags = synthetic_wam_bags(workdir / "wam")
        d7_states, d7_joints = replay_states(wam_bags, WAM_JOINTS)
        # auto_stop off: the stream runs the whole measurement, not one trial's length
        fixed_k = {"k_min": 8, "k_max": 8, "restarts": 3, "method": "dmm", "auto_stop": False,
                   "first_step": "mean"}
        d1_params = {**fixed_k, "demo_bags": flipup}
        load = not args.no_load
        echo_states = np.column_stack([np.zeros(len(d1_states)), d1_states])
        # (case, joints, states, learner parameters (None: the echo), under the load)
        cases = [("echo", d1_joints, echo_states, None, False),
                 *([("echo, loaded", d1_joints, echo_states, None, True)] if load else []),
                 ("learner D=1", d1_joints, d1_states, d1_params, load),
                 ("learner D=7", d7_joints, d7_states, {**fixed_k, "demo_bags": wam_bags}, load)]
        rounds = f" x {args.rounds} rounds in turn" if args.rounds > 1 else ""
        kinds = load_kinds()
        what = " and ".join(w for k, w in (("fit", "a long fit"), ("queries", "two query clients"))
                            if k in kinds)
        beside = (f"{what} beside the learner (and beside the loaded echo)" if load
                  else "no load")
        print(f"{args.seconds:g} s of /joint_states per case{rounds}; round trip to the command "
              f"reply [ms]; {beside}")
        print(f"{'rate':>6} {'case':<14}{'replies':>9}{'drops':>7}{'counted':>9}{'p50':>8}"
              f"{'p99':>8}{'max':>8}")
        for rate in args.rates:
            results, drops, counted = {}, {}, {}
            for round_ in range(args.rounds):
                for index, (case, joints, states, params, loaded) in enumerate(cases):
                    model_dir = str(workdir / f"m{index}_{round_}_{rate:g}")
                    if params is None:  # the echo gets a sequence number as an extra first joint
                        joints = ["bench/seq", *joints]
                    else:
                        params = {**params, "model_dir": model_dir}
                    name = (f"{case.replace(' ', '_').replace('=', '').replace(',', '')}"
                            f"_{rate:g}_{round_}")
                    rtt, dropped, count = measure(name, group, workdir, args.seconds, rate,
                                                  joints, states, params, loaded,
                                                  args.priority,
                                                  {**d1_params, "model_dir": model_dir})
                    results.setdefault(case, []).append(rtt)
                    drops[case] = drops.get(case, 0) + dropped
                    if count is not None:
                        counted[case] = counted.get(case, 0) + count
            results = {case: np.concatenate(rtts) for case, rtts in results.items()}
            for case, rtt in results.items():
                print(f"{rate:>6g} {case:<14}{len(rtt):>9}{drops[case]:>7}"
                      f"{counted.get(case, '-'):>9}{np.percentile(rtt, 50):>8.3f}"
                      f"{np.percentile(rtt, 99):>8.3f}{rtt.max():>8.3f}", flush=True)
            for case in ("learner D=1", "learner D=7"):
                r = results[case]
                print(f"{rate:>6g} {case} / " + ", ".join(
                    f"{echo}: p50 x{np.percentile(r, 50) / np.percentile(results[echo], 50):.2f}"
                    f", p99 x{np.percentile(r, 99) / np.percentile(results[echo], 99):.2f}"
                    for echo in ("echo", "echo, loaded") if echo in results), flush=True)

if __name__ == "__main__":
    main()
