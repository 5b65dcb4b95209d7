#!/usr/bin/env python3
"""Round-trip latency of the learner node's 500 Hz stream, against a trivial echo node.

Usage (after ``source env.sh``)::

    python bench/bench_learner_latency.py              # echo, learner D=1, learner D=7; 10 s each
    python bench/bench_learner_latency.py --seconds 5

A separate process (the pinger) publishes sensor_msgs/JointState on /joint_states at 500 Hz
(absolute deadlines) and timestamps each std_msgs/Float64MultiArray reply on
/velocity_controller/commands. Measured in one run, one after the other:

(a) the echo node, a node that copies the positions to the command topic: the floor that rclpy
    and DDS set on this machine (replies carry the sequence number, so matching is exact);
(b) the learner node streaming DMM velocities, K = 8, from a model fitted on
    - D = 1: the shipped FlipUp demonstrations (bags/flipup/), states replayed from them;
    - D = 7: two synthetic 7-joint WAM demonstrations (too little / too much), written to bags.
    Learner replies are matched to states in order (one reply per state, single-threaded node).

Printed per case: replies, drops (states without a reply), p50 / p99 / max round trip [ms], and
the ratio learner/echo of p50 and p99. Targets: no drops, learner p99 within 1.5 x the echo's
p99 and under 2 ms. The machine is shared: compare numbers from the same run.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
RATE = 500.0
WAM_JOINTS = ["wam/base_yaw_joint", "wam/shoulder_pitch_joint", "wam/shoulder_yaw_joint",
              "wam/elbow_pitch_joint", "wam/wrist_yaw_joint", "wam/wrist_pitch_joint",
              "wam/palm_yaw_joint"]


# -- the two node processes of the benchmark ----------------------------------------------------

def run_echo() -> None:
    """The floor: copy each JointState's positions to a Float64MultiArray at once."""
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
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    rclpy.try_shutdown()


def run_pinger(joints: list[str], states_file: str, seconds: float, result_file: str,
               start_trial: bool) -> None:
    """Publish states at 500 Hz, record when each reply arrives."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import qos_profile_sensor_data
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray
    from std_srvs.srv import Trigger

    states = np.load(states_file)
    rclpy.init()
    node = rclpy.create_node("pinger")
    replies: list[tuple[float, float]] = []  # (arrival time, first value)
    node.create_subscription(
        Float64MultiArray, "/velocity_controller/commands",
        lambda m: replies.append((time.perf_counter(), m.data[0] if len(m.data) else 0.0)),
        qos_profile_sensor_data)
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
    n = int(seconds * RATE)
    sent = np.empty(n)
    t0 = time.perf_counter() + 0.01
    for i in range(n):
        target = t0 + i / RATE
        while (now := time.perf_counter()) < target:
            if target - now > 0.0003:
                time.sleep(target - now - 0.0002)
        state = states[i % len(states)]
        msg.position = [float(i), *state[1:]] if not start_trial else state.tolist()
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(i * 2_000_000, 1_000_000_000)
        sent[i] = time.perf_counter()
        pub.publish(msg)
    time.sleep(0.2)
    arrivals = list(replies)
    rclpy.try_shutdown()
    Path(result_file).write_text(json.dumps({"sent": sent.tolist(), "replies": arrivals}))


# -- orchestration -----------------------------------------------------------------------------

def round_trips(result: dict, exact: bool) -> tuple[np.ndarray, int]:
    """Round trips [ms] and the number of states without a reply."""
    sent = np.asarray(result["sent"])
    replies = result["replies"]
    if exact:  # the echo returns the sequence number in its first value
        seq = np.array([int(v) for _, v in replies], dtype=int)
        arrival = np.array([t for t, _ in replies])
        ok = (seq >= 0) & (seq < len(sent))
        rtt = (arrival[ok] - sent[seq[ok]]) * 1e3
        return rtt, len(sent) - len(np.unique(seq[ok]))
    arrival = np.array([t for t, _ in replies])[: len(sent)]
    return (arrival - sent[: len(arrival)]) * 1e3, len(sent) - len(arrival)


def synthetic_wam_bags(directory: Path) -> list[str]:
    from lff_common.bags import DemoInfoData, JointStates, write_demo_bag

    t = np.arange(0.0, 2.0, 1.0 / RATE)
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
    from lff_learner.demos import load_trajectories

    demos, joints = load_trajectories(bags, joints)
    return np.vstack([d.positions for d in demos]), list(joints)


def measure(case: str, group, workdir: Path, seconds: float, joints: list[str],
            states: np.ndarray, learner_params: dict | None) -> tuple[np.ndarray, int]:
    from lff_common.processes import ros2_run

    states_file = workdir / f"{case}_states.npy"
    np.save(states_file, states)
    result_file = workdir / f"{case}.json"
    if learner_params is None:
        node = group.start(f"{case}_echo", [sys.executable, __file__, "--role", "echo"])
    else:
        node = group.start(f"{case}_learner", ros2_run("lff_learner", "learner",
                                                       learner_params))
        if not node.wait_for_output("fitted", 120):
            raise SystemExit(f"{case}: the learner did not fit:\n{node.log_text()}")
    pinger = group.start(f"{case}_pinger", [
        sys.executable, __file__, "--role", "pinger", "--joints", json.dumps(joints),
        "--states", str(states_file), "--seconds", str(seconds), "--result", str(result_file),
        *([] if learner_params is None else ["--start-trial"])])
    pinger.popen.wait(seconds + 120)
    node.stop()
    if not result_file.exists():
        raise SystemExit(f"{case}: the pinger wrote no result:\n{pinger.log_text()}")
    return round_trips(json.loads(result_file.read_text()), exact=learner_params is None)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--role", choices=["bench", "echo", "pinger"], default="bench")
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--joints", default="[]")
    ap.add_argument("--states")
    ap.add_argument("--result")
    ap.add_argument("--start-trial", action="store_true")
    ap.add_argument("--flipup-bags", nargs="*", default=sorted(
        str(p.parent) for p in (ROOT / "bags" / "flipup").glob("*/metadata.yaml")))
    args = ap.parse_args()
    if args.role == "echo":
        return run_echo()
    if args.role == "pinger":
        return run_pinger(json.loads(args.joints), args.states, args.seconds, args.result,
                          args.start_trial)

    from lff_common.processes import ProcessGroup

    os.environ.setdefault("ROS_DOMAIN_ID", str(np.random.default_rng().integers(1, 100)))
    with tempfile.TemporaryDirectory() as tmp, ProcessGroup(log_dir=Path(tmp) / "logs") as group:
        workdir = Path(tmp)
        flipup = args.flipup_bags
        if not flipup:
            raise SystemExit("no FlipUp demonstrations in bags/flipup/: give --flipup-bags")
        d1_states, d1_joints = replay_states(flipup, None)
        wam_bags = synthetic_wam_bags(workdir / "wam")
        d7_states, d7_joints = replay_states(wam_bags, WAM_JOINTS)
        # auto_stop off: the stream runs the whole measurement, not one trial's length
        fixed_k = {"k_min": 8, "k_max": 8, "restarts": 3, "method": "dmm", "auto_stop": False}
        cases = [
            ("echo", d1_joints, np.column_stack([np.zeros(len(d1_states)), d1_states]), None),
            ("learner D=1", d1_joints, d1_states,
             {**fixed_k, "demo_bags": flipup, "model_dir": str(workdir / "m1")}),
            ("learner D=7", d7_joints, d7_states,
             {**fixed_k, "demo_bags": wam_bags, "model_dir": str(workdir / "m7")}),
        ]
        print(f"{args.seconds:g} s of /joint_states at {RATE:g} Hz per case; round trip to the "
              "command reply [ms]")
        print(f"{'case':<14}{'replies':>9}{'drops':>7}{'p50':>8}{'p99':>8}{'max':>8}")
        results = {}
        for case, joints, states, params in cases:
            if params is None:  # the echo gets a sequence number as an extra first joint
                joints = ["bench/seq", *joints]
            rtt, drops = measure(case.replace(" ", "_").replace("=", ""), group, workdir,
                                 args.seconds, joints, states, params)
            results[case] = rtt
            print(f"{case:<14}{len(rtt):>9}{drops:>7}{np.percentile(rtt, 50):>8.3f}"
                  f"{np.percentile(rtt, 99):>8.3f}{rtt.max():>8.3f}", flush=True)
        echo = results["echo"]
        for case in ("learner D=1", "learner D=7"):
            r = results[case]
            print(f"{case} / echo: p50 x{np.percentile(r, 50) / np.percentile(echo, 50):.2f}, "
                  f"p99 x{np.percentile(r, 99) / np.percentile(echo, 99):.2f}")


if __name__ == "__main__":
    main()
