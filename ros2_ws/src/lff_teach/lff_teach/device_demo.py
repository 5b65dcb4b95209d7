"""One teaching-device demonstration recorded in process ([HDM20] Sect. IV-A): the
``peg_in_hole_teach`` Simulation, the scripted :class:`~lff_teach.device_person.DevicePerson`
moving its mocap hand, and the teach node's own :class:`~lff_teach.teach_session.TeachSession`
in device mode recording the tip's tracked pose at ``sample_rate`` (5 Hz), labelled with the
task monitor's verdict: what the sim node, the teach node and a person would do over DDS, in one
process and reproducible from the seed (``tools/make_bags.py`` makes the shipped bags so).

ROS-free: the poses are serialised to CDR by the bag store's type store, as rclpy would.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from lff_common.bags import POSE_STAMPED_TYPE, pose_stamped_message
from lff_common.bags.messages import NANOSECONDS
from lff_common.bags.typestore import typestore
from lff_sim_bridge.sim import Simulation
from lff_sim_bridge.task import Outcome
from lff_sim_bridge.tasks.peg_in_hole import HOLE_AXIS, HOLE_TOP, START_TIP, PegInHoleTeach
from lff_teach.config import TEACH
from lff_teach.device_person import DevicePerson
from lff_teach.teach_session import Reply, TeachSession

SIM_RATE = 100.0
"""The teaching scene's control rate [Hz]: the person's hand moves and the pose is tracked at
this rate; the teach session keeps every 20th pose (5 Hz)."""
DURATION = 10.0
"""One demonstration [s] ([HDM20])."""


def record_device_demonstration(kind: str, seed: int, output_dir: str | Path, *,
                                sample_rate: float = 5.0) -> tuple[Reply, Outcome]:
    """Demonstrate ``kind`` with the device and record it into a new bag under ``output_dir``.

    Returns
    -------
    reply : the labelling's reply (``bag_path`` the bag; ok=false if it could not be kept)
    outcome : the task monitor's verdict on the demonstration
    """
    task = PegInHoleTeach()
    sim = Simulation(task.robot, task, control_rate=SIM_RATE)
    person = DevicePerson(kind, (*HOLE_AXIS, HOLE_TOP), START_TIP, seed)
    session = TeachSession(TEACH.config({"mode": "device", "output_dir": str(output_dir),
                                         "task": "peg_in_hole", "sample_rate": sample_rate,
                                         "demonstrator": f"scripted-device-person-{seed}"}))
    started = session.start(note=f"scripted person aiming at {kind} (seed {seed})",
                            wall_time=float(seed))
    if not started.ok:
        raise ValueError(started.message)
    store = typestore()
    hold = np.zeros(len(sim.controlled_joints))
    steps = int(round(DURATION * SIM_RATE))
    for step in range(steps + 1):
        tip, quaternion = sim.tracked_pose()
        stamp = step / SIM_RATE
        cdr = store.serialize_cdr(pose_stamped_message(tip, quaternion, stamp=stamp),
                                  POSE_STAMPED_TYPE)
        session.on_pose(bytes(cdr), int(round(stamp * NANOSECONDS)))
        if step == steps:
            break
        position, orientation = person.hand_pose(sim.time + 1.0 / SIM_RATE, tip,
                                                 1.0 / SIM_RATE)
        sim.set_mocap(task.hand_body, position, orientation)
        sim.step(hold)
    outcome = sim.outcome()
    stopped = session.stop(int(round(DURATION * NANOSECONDS)))
    if not stopped.ok:
        return stopped, outcome
    reply = session.label(success=outcome.success, failure_mode=(
        "" if outcome.success else kind if kind != "success" else outcome.failure_mode),
        note=f"the sim: {outcome.note}", now=DURATION)  # no paths: the bag is shipped
    return reply, outcome
