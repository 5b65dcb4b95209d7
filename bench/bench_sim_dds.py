#!/usr/bin/env python3
"""Lockstep control-loop speed of the sim bridge node over DDS.

Usage (after ``source env.sh``)::

    python bench/bench_sim_dds.py                # 10 s, WAM, with the flipup task if registered
    python bench/bench_sim_dds.py --seconds 5 --task ""

Starts ``ros2 run lff_sim_bridge sim`` in lockstep mode at 500 Hz and, in a second process (this
script with ``--commander``), a trivial command node that answers every /joint_states message
with a zero velocity command, which is what a learner's control loop costs the sim at the least.
The commander records the arrival (wall) time and stamp of every state for ``--seconds`` and
prints them; this process prints control periods per second, the real-time factor (sim time
advanced / wall time; target: at least 1 x at 500 Hz) and the p50 / p99 / max of the wall time
between consecutive states. Timings depend on what else runs on the machine: on a shared
machine they are noisy, so compare runs made under the same load.
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from lff_common.processes import ProcessGroup, ros2_run
from lff_sim_bridge.task import task_names

RATE = 500.0  # [Hz]
COMMAND_TOPIC = "/bench/commands"
RESULT_PREFIX = "BENCH_RESULT "
STARTUP_TIMEOUT = 60.0  # [s] for both processes to find each other


def commander(seconds: float) -> None:
    """Reset the sim, answer each new state with zeros for ``seconds``; print the record."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray

    from lff_msgs.srv import ResetSim

    rclpy.init()
    node = Node("bench_commander")
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    pub = node.create_publisher(Float64MultiArray, COMMAND_TOPIC, 10)
    reset = node.create_client(ResetSim, "/sim_bridge/reset")
    if not reset.wait_for_service(timeout_sec=STARTUP_TIMEOUT):
        sys.exit("no /sim_bridge/reset service")
    deadline = time.monotonic() + STARTUP_TIMEOUT
    while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    # The reset reports the controlled joints' positions: their count is the command length.
    future = reset.call_async(ResetSim.Request(trial_id=1))
    executor.spin_until_future_complete(future, timeout_sec=STARTUP_TIMEOUT)
    command = Float64MultiArray(data=[0.0] * len(future.result().position))
    arrivals: list[float] = []
    stamps: list[int] = []

    def on_state(msg: JointState) -> None:
        stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        if stamps and stamp == stamps[-1]:
            return  # the waiting sim's re-publication: already answered
        arrivals.append(time.perf_counter())
        stamps.append(stamp)
        pub.publish(command)

    node.create_subscription(JointState, "/joint_states", on_state, 10)
    while not arrivals or arrivals[-1] - arrivals[0] < seconds:
        executor.spin_once(timeout_sec=0.1)
    print(RESULT_PREFIX + json.dumps({"arrivals": arrivals, "stamps": stamps}), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()


def report(record: dict) -> None:
    arrivals = np.array(record["arrivals"])
    stamps = np.array(record["stamps"], dtype=np.int64)
    # The first answer waits for discovery; measure from the second state on.
    arrivals, stamps = arrivals[1:], stamps[1:]
    wall = arrivals[-1] - arrivals[0]
    sim = (stamps[-1] - stamps[0]) * 1e-9
    periods = len(arrivals) - 1
    gaps = np.diff(arrivals) * 1e3
    p50, p99 = np.percentile(gaps, [50, 99])
    print(f"control periods/s {periods / wall:10.0f}")
    print(f"real-time factor  {sim / wall:10.2f}   (target >= 1 at {RATE:g} Hz)")
    print(f"step-to-step [ms] p50 {p50:.3f}  p99 {p99:.3f}  max {gaps.max():.3f}")
    print(f"over {wall:.1f} s wall, {periods} periods; stamps "
          f"{'one period apart' if np.all(np.diff(stamps) == round(1e9 / RATE)) else 'IRREGULAR'}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="measured wall time [s]")
    ap.add_argument("--task", default=None,
                    help="task scene (default: flipup if registered, else none)")
    ap.add_argument("--commander", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.commander:
        commander(args.seconds)
        return
    task = args.task if args.task is not None else ("flipup" if "flipup" in task_names()
                                                    else "")
    print(f"sim bridge over DDS, lockstep, wam, task {task or '(none)'}, {RATE:g} Hz")
    with tempfile.TemporaryDirectory() as tmp, ProcessGroup(log_dir=Path(tmp)) as group:
        sim = group.start("sim", ros2_run("lff_sim_bridge", "sim", {
            "robot": "wam", "task": task, "mode": "lockstep", "rate": RATE,
            "command_topic": COMMAND_TOPIC, "lockstep_timeout": 1.0}))
        cmd = group.start("commander", [sys.executable, __file__, "--commander",
                                        "--seconds", str(args.seconds)])
        if not cmd.wait_for_output(RESULT_PREFIX, STARTUP_TIMEOUT + args.seconds):
            sys.exit(f"no result from the commander; its log:\n{cmd.log_text(5000)}\n"
                     f"the sim's log:\n{sim.log_text(5000)}")
        line = next(ln for ln in cmd.log_text().splitlines() if ln.startswith(RESULT_PREFIX))
        report(json.loads(line[len(RESULT_PREFIX):]))


if __name__ == "__main__":
    main()
