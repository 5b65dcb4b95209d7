"""The teach node and the bag player over DDS: prints figures, asserts nothing.

- bag player: a 4 s, 500 Hz JointState bag played at rate 1 and 2 to a subscriber in this
  process; lateness of each message against its scheduled time (middleware reception time
  minus (start + bag offset / rate), the start taken from the first message) and the error of
  the inter-arrival times against the bag's scaled ones;
- teach node, kinesthetic: 5 s of 500 Hz JointState (7 joints) from this process, recorded
  between ~/start and ~/stop; samples published vs recorded, and the node's CPU time over the
  take.

Run: ``source env.sh && python bench/bench_teach_nodes.py``. The nodes run as separate
processes on DDS loopback; numbers taken while other work uses the CPU are noisy.
"""
from __future__ import annotations

import os
import random
import signal
import subprocess
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

from lff_common.processes import ros2_run
from lff_msgs.srv import StartDemo, StopDemo
from lff_common.bags import DemoInfoData, JointStates, read_demo_bag, write_demo_bag

RATE_HZ = 500
PLAY_SECONDS = 4
RECORD_SECONDS = 5
JOINTS = [f"wam/joint_{k}" for k in range(7)]
RELIABLE = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE)


def row(label: str, values_s: np.ndarray) -> None:
    us = np.abs(values_s) * 1e6
    print(f"{label:<44} p50 {np.percentile(us, 50):8.1f} us  p99 {np.percentile(us, 99):8.1f} us"
          f"  max {us.max():8.1f} us  (n={us.size})")


def start(command: list[str]) -> subprocess.Popen:
    return subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)


def stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
    proc.wait(20)


def cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def bench_player(node: Node, bag: Path) -> None:
    received: list[tuple[int, float]] = []
    done = threading.Event()

    def take(msg: JointState, info: dict) -> None:
        received.append((info["received_timestamp"],
                         msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9))
        if len(received) == RATE_HZ * PLAY_SECONDS:
            done.set()

    node.create_subscription(JointState, "/joint_states", take, RELIABLE)
    for rate in (1.0, 2.0):
        received.clear()
        done.clear()
        proc = start(ros2_run("lff_teach", "bag_player", {"bag": str(bag), "rate": rate,
                                                          "topics": ["/joint_states"]}))
        done.wait(60)
        stop(proc)
        arrivals = np.array([t for t, _ in received], dtype=np.int64) * 1e-9
        stamps = np.array([s for _, s in received])
        print(f"bag player, rate {rate:g}: {len(received)} of {RATE_HZ * PLAY_SECONDS} "
              f"messages, span {arrivals[-1] - arrivals[0]:.4f} s for "
              f"{(stamps[-1] - stamps[0]) / rate:.4f} s scaled")
        lateness = (arrivals - arrivals[0]) - (stamps - stamps[0]) / rate
        row(f"  lateness vs schedule (rate {rate:g})", lateness - np.median(lateness))
        row(f"  inter-arrival error (rate {rate:g})", np.diff(arrivals) - np.diff(stamps) / rate)


def bench_teach(node: Node, directory: Path) -> None:
    proc = start(ros2_run("lff_teach", "teach", {"task": "bench", "output_dir": str(directory),
                                                 "state_topic": "/bench/joint_states"}))
    try:
        publisher = node.create_publisher(JointState, "/bench/joint_states", 10)
        starter = node.create_client(StartDemo, "/teach/start")
        stopper = node.create_client(StopDemo, "/teach/stop")
        starter.wait_for_service(timeout_sec=30)
        while publisher.get_subscription_count() == 0:
            time.sleep(0.01)
        starter.call(StartDemo.Request())
        cpu_before = cpu_seconds(proc.pid)
        began = time.perf_counter()
        for k in range(RATE_HZ * RECORD_SECONDS):
            delay = began + k / RATE_HZ - time.perf_counter()
            if delay > 0:
                time.sleep(delay)
            msg = JointState(name=JOINTS, position=[0.001 * k] * 7, velocity=[0.0] * 7,
                             effort=[0.0] * 7)
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(k * 2_000_000, 10**9)
            publisher.publish(msg)
        reply = stopper.call(StopDemo.Request())
        cpu = cpu_seconds(proc.pid) - cpu_before
        recorded = len(read_demo_bag(reply.bag_path).joint_states)
        print(f"teach node, kinesthetic at {RATE_HZ} Hz, {RECORD_SECONDS} s: "
              f"{RATE_HZ * RECORD_SECONDS} published, {recorded} recorded, reply samples "
              f"{reply.samples}; node CPU {cpu:.2f} s ({100 * cpu / RECORD_SECONDS:.0f} % of a "
              f"core)")
    finally:
        stop(proc)


def main() -> None:
    # A domain of its own, so a node of someone else's run on this machine cannot answer.
    os.environ["ROS_DOMAIN_ID"] = str(random.SystemRandom().randint(101, 200))
    rclpy.init()
    node = Node("bench_teach_nodes")
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    with tempfile.TemporaryDirectory() as tmp:
        t = 1_700_000_000.0 + np.arange(RATE_HZ * PLAY_SECONDS) / RATE_HZ
        bag = write_demo_bag(Path(tmp) / "play", JointStates(
            names=JOINTS, stamps=t, positions=np.zeros((t.size, len(JOINTS)))),
            DemoInfoData(task="bench", robot="wam", joints=tuple(JOINTS)))
        bench_player(node, bag)
        bench_teach(node, Path(tmp) / "demos")
    executor.shutdown()
    spinner.join()
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
