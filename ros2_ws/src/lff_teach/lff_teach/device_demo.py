"""One teaching-device demonstration ([HDM20] Sect. IV-A): the ``peg_in_hole_teach`` scene, the
scripted :class:`~lff_teach.device_person.DevicePerson` moving its mocap hand, and the teach
node's :class:`~lff_teach.teach_session.TeachSession` in device mode recording the tip's
tracked pose at ``sample_rate`` (5 Hz), labelled with the task monitor's verdict.

:class:`DeviceDemonstration` is the demonstration period by period (the person's hand for each
state, the states' stamps, what the take holds, the label), shared by the two ways to run it:

- :func:`record_device_demonstration`, in one process and reproducible from the seed
  (``tools/make_bags.py`` makes the shipped bags so): the Simulation and the teach session
  called directly, the poses serialised to CDR by the bag store's type store, as rclpy would;
- the ``device_teleop`` node (:mod:`lff_teach.nodes.device_teleop`), over DDS: the sim node's
  tracked pose in, the hand's pose out on its mocap topic, the teach node recording.

ROS-free.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lff_common.bags import POSE_STAMPED_TYPE, pose_stamped_message
from lff_common.bags.messages import NANOSECONDS
from lff_common.bags.typestore import typestore
from lff_sim_bridge.sim import Simulation, period_times
from lff_sim_bridge.task import Outcome
from lff_sim_bridge.tasks.peg_in_hole import HOLE_AXIS, HOLE_TOP, START_TIP, PegInHoleTeach
from lff_teach.config import TEACH
from lff_teach.device_person import DevicePerson
from lff_teach.teach_session import Reply, TeachSession, sample_due

SIM_RATE = 100.0
"""The teaching scene's control rate [Hz]: the person's hand moves and the pose is tracked at
this rate; the teach session keeps every 20th pose (5 Hz)."""
DURATION = 10.0
"""One demonstration [s] ([HDM20])."""
SCENE = PegInHoleTeach.name
"""The sim's task: the teaching scene."""
TASK = "peg_in_hole"
"""DemoInfo.task of the demonstrations: the task the robot learns."""


@dataclass(frozen=True)
class DeviceLabel:
    """The label of a demonstration (LabelDemo's fields)."""

    success: bool
    failure_mode: str
    note: str


class DeviceDemonstration:
    """One scripted demonstration of ``kind``, period by period.

    State ``k`` (k = 0 .. :attr:`periods`) is the scene ``k`` control periods after its reset
    (``peg_in_hole_teach`` at its own timestep), stamped :meth:`stamp_ns` from the reset's;
    after each state but the last the person moves the hand (:meth:`hand_pose`) and the scene
    steps one period with the UR5 held still.

    Parameters
    ----------
    kind : one of :data:`~lff_teach.device_person.DEVICE_KINDS`
    seed : the person's variability (an int >= 0)
    rate : the sim's control rate [Hz]
    duration : the demonstration [s]
    """

    def __init__(self, kind: str, seed: int, *, rate: float = SIM_RATE,
                 duration: float = DURATION) -> None:
        self.kind, self.seed, self.rate = kind, seed, float(rate)
        self.person = DevicePerson(kind, (*HOLE_AXIS, HOLE_TOP), START_TIP, seed)
        self.periods = int(round(duration * self.rate))
        """Control periods of the demonstration (its last state's index)."""
        self.times = period_times(self.periods, self.rate, PegInHoleTeach.timestep)
        """The scene's time at each state [s], shape (periods + 1,): the person's clock."""
        self.demonstrator = f"scripted-device-person-{seed}"
        """DemoInfo.demonstrator."""
        self.note = f"scripted person aiming at {kind} (seed {seed})"
        """DemoInfo.note of the take."""

    def stamp_ns(self, k: int) -> int:
        """State ``k``'s stamp after the reset's [ns]."""
        return round(k * NANOSECONDS / self.rate)

    def hand_pose(self, k: int, tip: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Where the person moves the hand after seeing state ``k``'s tracked tip [m], shape (3,):
        position [m], shape (3,), and quaternion (w, x, y, z), shape (4,), for the next period.

        The person's clock is the scene's time (:attr:`times`, MuJoCo's summed timesteps),
        which a person over DDS, who sees only stamps, has from the period count: to the bit
        what the person in process reads off the Simulation (the contacts make the
        demonstration that sensitive: ``k / rate`` instead moved the tip by up to 1.5 mm).
        """
        return self.person.hand_pose(self.times[k] + 1.0 / self.rate,
                                     np.asarray(tip, dtype=float), 1.0 / self.rate)

    def samples(self, sample_rate: float) -> int:
        """The poses a teach session keeps of the states at ``sample_rate`` [Hz]."""
        kept, last = 0, None
        for k in range(self.periods + 1):
            if sample_due(last, self.stamp_ns(k), sample_rate):
                kept, last = kept + 1, self.stamp_ns(k)
        return kept

    def label(self, outcome: Outcome) -> DeviceLabel:
        """The label the sim's verdict gives: success, or the kind aimed at (a success aimed
        at but not judged so: the monitor's failure mode)."""
        return DeviceLabel(success=outcome.success, failure_mode=(
            "" if outcome.success else self.kind if self.kind != "success"
            else outcome.failure_mode), note=f"the sim: {outcome.note}")


def record_device_demonstration(kind: str, seed: int, output_dir: str | Path, *,
                                sample_rate: float = 5.0) -> tuple[Reply, Outcome]:
    """Demonstrate ``kind`` with the device and record it into a new bag under ``output_dir``.

    Returns
    -------
    reply : the labelling's reply (``bag_path`` the bag; ok=false if it could not be kept)
    outcome : the task monitor's verdict on the demonstration
    """
    demo = DeviceDemonstration(kind, seed)
    task = PegInHoleTeach()
    sim = Simulation(task.robot, task, control_rate=demo.rate)
    session = TeachSession(TEACH.config({"mode": "device", "output_dir": str(output_dir),
                                         "task": TASK, "sample_rate": sample_rate,
                                         "demonstrator": demo.demonstrator}))
    started = session.start(note=demo.note, wall_time=float(seed))
    if not started.ok:
        raise ValueError(started.message)
    store = typestore()
    hold = np.zeros(len(sim.controlled_joints))
    for k in range(demo.periods + 1):
        tip, quaternion = sim.tracked_pose()
        stamp_ns = demo.stamp_ns(k)
        cdr = store.serialize_cdr(pose_stamped_message(tip, quaternion,
                                                       stamp=stamp_ns / NANOSECONDS),
                                  POSE_STAMPED_TYPE)
        session.on_pose(bytes(cdr), stamp_ns)
        if k == demo.periods:
            break
        sim.set_mocap(task.hand_body, *demo.hand_pose(k, tip))
        sim.step(hold)
    outcome = sim.outcome()
    end_ns = demo.stamp_ns(demo.periods)
    stopped = session.stop(end_ns, until_ns=end_ns)
    if not stopped.ok:
        return stopped, outcome
    label = demo.label(outcome)
    reply = session.label(success=label.success, failure_mode=label.failure_mode,
                          note=label.note, now=end_ns / NANOSECONDS)  # no paths: shipped
    return reply, outcome
