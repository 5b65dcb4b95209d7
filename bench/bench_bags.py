"""Bag I/O and skeleton pipeline timings: prints figures, asserts nothing.

- BagRecorder.write of rclpy-serialised JointState messages (7 joints with positions,
  velocities, efforts), the teach node's 500 Hz path, per call;
- BagRecorder.write_message of the same content built with the type store, per call;
- read_demo_bag of the resulting 10 s, 500 Hz bag;
- one synthetic throw: generation, and tracking + refinement to RShoulderPitch.

Run: ``source env.sh && python bench/bench_bags.py``. Numbers taken while other work uses the
CPU are noisy.
"""
from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

from lff_common.bags import (JOINT_STATE_TYPE, JOINT_STATES_TOPIC, BagRecorder,
                            joint_state_message, read_demo_bag)
from lff_teach.refinement import RefinementError, refine_skeleton_throw
from lff_teach.synthetic_skeleton import N_ACTORS, N_REPETITIONS, throw_over_head

RATE = 500
SECONDS = 10
JOINTS = [f"wam/joint_{k}" for k in range(7)]


def percentiles(label: str, samples_ns: list[int]) -> None:
    us = np.asarray(samples_ns) / 1e3
    print(f"{label:<44} p50 {np.percentile(us, 50):8.1f} us  p99 {np.percentile(us, 99):8.1f} us"
          f"  max {us.max():8.1f} us  (n={us.size})")


def record(path: Path, raw: bool) -> list[int]:
    rng = np.random.default_rng(0)
    samples = []
    with BagRecorder(path) as bag:
        bag.add_topic(JOINT_STATES_TOPIC, JOINT_STATE_TYPE)
        for k in range(RATE * SECONDS):
            values = rng.normal(size=(3, 7))
            stamp_ns = k * 1_000_000_000 // RATE
            if raw:
                msg = JointState(name=JOINTS, position=values[0].tolist(),
                                 velocity=values[1].tolist(), effort=values[2].tolist())
                msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, 10**9)
                data = serialize_message(msg)  # what the node gets from its subscription
                start = time.perf_counter_ns()
                bag.write(JOINT_STATES_TOPIC, stamp_ns, data)
            else:
                msg = joint_state_message(JOINTS, values[0], velocities=values[1],
                                          efforts=values[2], stamp=stamp_ns / 1e9)
                start = time.perf_counter_ns()
                bag.write_message(JOINT_STATES_TOPIC, stamp_ns, msg)
            samples.append(time.perf_counter_ns() - start)
        start = time.perf_counter_ns()
    print(f"{'close (' + ('raw' if raw else 'message') + ')':<44} "
          f"{(time.perf_counter_ns() - start) / 1e6:8.1f} ms")
    return samples


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        percentiles("BagRecorder.write (rclpy CDR, 7 joints)", record(Path(tmp) / "raw", True))
        percentiles("BagRecorder.write_message (type store)", record(Path(tmp) / "msg", False))
        reads = []
        for _ in range(5):
            start = time.perf_counter()
            demo = read_demo_bag(Path(tmp) / "raw")
            reads.append(time.perf_counter() - start)
        print(f"{'read_demo_bag, 5000 msgs x 7 joints':<44} median "
              f"{np.median(reads) * 1e3:8.1f} ms  ({len(demo.joint_states)} rows)")
    generate, refine = [], []
    for actor in range(N_ACTORS):
        for repetition in range(N_REPETITIONS):
            start = time.perf_counter()
            frames = throw_over_head(actor, repetition, seed=2013)
            middle = time.perf_counter()
            try:
                refine_skeleton_throw(frames)
            except RefinementError:
                pass
            generate.append(middle - start)
            refine.append(time.perf_counter() - middle)
    print(f"{'throw_over_head, one throw':<44} mean {np.mean(generate) * 1e3:8.2f} ms")
    print(f"{'refine_skeleton_throw, one throw':<44} mean {np.mean(refine) * 1e3:8.2f} ms")


if __name__ == "__main__":
    main()
