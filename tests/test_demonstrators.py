"""The scripted demonstrators over DDS, and the sim bridge's guide-driven lockstep in-process.

Kinesthetic: a sim bridge in teach mode (lockstep, the FlipUp shoulder passive), a teach node on
sim time and the demonstrator, all under names of their own. What the tests check comes from
outside the demonstrator: the sim's own verdicts (its /lff/trial_outcome, heard by the test),
the task's reference attempts and the bags the teach node wrote. Skeleton: the teach node in
skeleton mode refines what the skeleton demonstrator streamed; the test refines the same
synthetic throw in-process and compares.
"""
from __future__ import annotations

import itertools
import logging
import math
import os
from pathlib import Path

import numpy as np
import pytest
import yaml

from lff_common.processes import ProcessGroup, ros2_run
from lff_msgs.msg import TrialOutcome
from lff_msgs.srv import StopDemo
from lff_sim_bridge.bridge import SimBridge
from lff_common import interfaces
from lff_common.ros.qos import profile
from lff_sim_bridge.config import PARAMETERS as SIM_PARAMETERS
from lff_sim_bridge.task import get_task
from lff_common.bags import read_bag, read_demo_bag
from lff_teach.nodes.demonstrator import Demonstrator
from lff_teach.nodes.skeleton_demonstrator import SkeletonDemonstrator
from lff_teach.refinement import ThrowRefinement, refine_skeleton_throw
from lff_teach.synthetic_skeleton import throw_over_head

SHOULDER = "wam/shoulder_pitch_joint"
PERIOD_NS = 2_000_000
FLIPUP = get_task("flipup")
NAO = get_task("nao_basket")
CONFIG = Path(__file__).resolve().parents[1] / "ros2_ws/src/lff_teach/config"
_names = itertools.count()


def unique(prefix: str) -> str:
    return f"{prefix}_{os.getpid()}_{next(_names)}"


def stamp_ns(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


# -- the shipped defaults ------------------------------------------------------------------------

@pytest.mark.parametrize("node_class, file", [(Demonstrator, "demonstrator.yaml"),
                                              (SkeletonDemonstrator,
                                               "skeleton_demonstrator.yaml")])
def test_the_config_files_hold_the_declared_defaults(ros, node_class, file):
    node = node_class()  # in the test's own context, not spun: its parameters as declared
    try:
        declared = {name: p.value for name, p in node.get_parameters_by_prefix("").items()
                    if name not in ("use_sim_time", "start_type_description_service")}
    finally:
        node.destroy_node()
    assert yaml.safe_load((CONFIG / file).read_text())["/**"]["ros__parameters"] == declared


# -- the sim bridge's guide stepping, in-process ------------------------------------------------

@pytest.fixture
def bridge():
    """``bridge(**params)``: a started SimBridge recording the stamps it publishes."""
    made = []

    def make(**params) -> SimBridge:
        stamps = []
        b = SimBridge(SIM_PARAMETERS.config({"lockstep_timeout": 30.0, **params}),
                      lambda stamp, _state: stamps.append(stamp), lambda _end: None,
                      logging.getLogger("test_demonstrators"))
        b.stamps = stamps
        made.append(b)
        b.start()
        return b

    yield make
    for b in made:
        b.stop()


def test_teaching_the_tasks_joint_leaves_no_controlled_joint(bridge):
    b = bridge(task="flipup", teach_joints=[SHOULDER])
    assert b.controlled_joints == ()
    assert bridge(task="flipup").controlled_joints == (SHOULDER,)
    other = bridge(task="flipup", teach_joints=["wam/elbow_pitch_joint"])
    assert other.controlled_joints == (SHOULDER,)


def test_in_lockstep_each_accepted_guide_steps_one_period(bridge):
    b = bridge(task="flipup", teach_joints=[SHOULDER])
    assert b.stamps == [0]  # the start state, waiting
    for torque in (1.0, -2.0, 0.5):
        b.guide([SHOULDER], [torque])
    assert b.stamps == [0, PERIOD_NS, 2 * PERIOD_NS, 3 * PERIOD_NS]
    b.guide([SHOULDER, "wam/base_yaw_joint"], [1.0, 1.0])  # the teach joint applies: steps
    b.guide([SHOULDER], [math.nan])                        # refused whole: no step
    b.guide([SHOULDER], [1.0, 2.0])                        # length mismatch: no step
    assert b.stamps[-1] == 4 * PERIOD_NS and len(b.stamps) == 5
    b.set_paused(True)
    b.guide([SHOULDER], [1.0])                             # taken, but paused: no step
    assert len(b.stamps) == 5
    b.command([])                                          # a command steps as before
    assert len(b.stamps) == 5                              # (still paused)
    b.set_paused(False)                                    # re-publishes the current state
    b.command([])
    assert b.stamps[-2:] == [4 * PERIOD_NS, 5 * PERIOD_NS]


def test_a_guide_does_not_step_a_sim_without_teach_joints(bridge):
    b = bridge(task="flipup")
    b.guide([SHOULDER], [1.0])
    assert b.stamps == [0]


# -- kinesthetic demonstrations over DDS --------------------------------------------------------

class TeachRig:
    """A sim bridge in FlipUp teach mode and a teach node on its clock, for several runs of the
    demonstrator; the test hears the sim's verdicts itself."""

    def __init__(self, ros, root: Path) -> None:
        self.ros, self.root = ros, root
        self.sim, self.teach = unique("sim_demo"), unique("teach_demo")
        self.output_dir = root / "demos"
        self.group = ProcessGroup(log_dir=root / "logs")
        topics = {"/joint_states": f"/{self.sim}/joint_states", "/clock": f"/{self.sim}/clock",
                  "/lff/trial_outcome": f"/{self.sim}/trial_outcome"}
        self.group.start(self.sim, ros2_run("lff_sim_bridge", "sim", {
            "task": "flipup", "teach_joints": [SHOULDER], "lockstep_timeout": 2.0},
            {"__node": self.sim, **topics}))
        self.group.start(self.teach, ros2_run("lff_teach", "teach", {
            "task": "flipup", "use_sim_time": True, "joints": [SHOULDER],
            "state_topic": f"/{self.sim}/joint_states", "output_dir": str(self.output_dir)},
            {"__node": self.teach, "/clock": f"/{self.sim}/clock"}))
        self.outcomes = ros.subscribe(TrialOutcome, f"/{self.sim}/trial_outcome",
                                      profile(interfaces.OUTCOME_QOS))
        for name in (self.sim, self.teach):
            ros.wait_for_node(name)
        # Discovery has gone both ways once the teach node answers (it may see us first).
        client = ros.client(StopDemo, f"/{self.teach}/stop")
        assert "not recording" in ros.call(client, StopDemo.Request()).message

    def demonstrate(self, kind: str, seed: int, trial_id: int) -> tuple[int, str]:
        """Run the demonstrator once; (exit status, its log)."""
        name = unique("demonstrator")
        proc = self.group.start(name, ros2_run("lff_teach", "demonstrator", {
            "task": "flipup", "kind": kind, "seed": seed, "trial_id": trial_id,
            "sim_node": self.sim, "teach_node": self.teach,
            "state_topic": f"/{self.sim}/joint_states",
            "outcome_topic": f"/{self.sim}/trial_outcome"}, {"__node": name}))
        return proc.popen.wait(90.0), proc.log_text()

    def verdict(self, trial_id: int) -> TrialOutcome:
        (outcome,) = [m for m in self.outcomes.wait_for(
            predicate=lambda ms: any(m.trial_id == trial_id for m in ms), timeout=30.0)
            if m.trial_id == trial_id]
        return outcome

    def bags(self) -> list[Path]:
        return sorted(p.parent for p in self.output_dir.glob("*/metadata.yaml"))

    def close(self) -> None:
        self.group.stop_all()
        self.ros.node.destroy_subscription(self.outcomes.subscription)


@pytest.fixture(scope="module")
def flipup_runs(ros, tmp_path_factory):
    """Each FlipUp failure kind demonstrated with seed 1, then too_little with seed 1 again:
    [(kind, exit status, log, the sim's verdict, the bag)]."""
    rig = TeachRig(ros, tmp_path_factory.mktemp("flipup_demonstrations"))
    runs = []
    try:
        for trial_id, kind in enumerate((*FLIPUP.failure_modes, FLIPUP.failure_modes[0]), 1):
            before = set(rig.bags())
            status, log = rig.demonstrate(kind, seed=1, trial_id=trial_id)
            new = sorted(set(rig.bags()) - before)
            runs.append((kind, status, log, rig.verdict(trial_id) if status != 2 else None,
                         new[0] if len(new) == 1 else None))
    finally:
        rig.close()
    return runs


def test_the_demonstrator_makes_both_flipup_failures_and_the_sim_judges_them_so(flipup_runs):
    for kind, status, log, outcome, bag in flipup_runs[:2]:
        assert status == 0, log
        assert (outcome.success, outcome.failure_mode) == (False, kind)
        demo = read_demo_bag(bag)
        info = demo.info
        assert (info.labelled, info.success, info.failure_mode) == (True, False, kind)
        assert info.reward == outcome.reward and 0.0 <= info.reward <= 1.0
        assert info.joints == (SHOULDER,) and info.kind == "kinesthetic"
        stamps, positions = demo.select([SHOULDER])
        q = positions[:, 0]
        # every control period, from the start state at rest to after the verdict
        np.testing.assert_allclose(np.diff(stamps), 0.002, atol=1e-9)
        assert q[0] == pytest.approx(FLIPUP.start_position, abs=1e-9)
        assert stamps[-1] - stamps[0] > outcome.duration.sec + outcome.duration.nanosec * 1e-9
        # the hand aimed at the task's reference attempt of that kind (+-3 %, and its tracking);
        # a 0.1 s mean takes out the 8-12 Hz tremor
        velocity = demo.joint_states.velocities[:, demo.joint_states.names.index(SHOULDER)]
        speed = np.abs(np.convolve(velocity, np.full(50, 1 / 50), mode="valid"))
        assert speed.max() == pytest.approx(FLIPUP.attempt_peaks[kind], rel=0.06)


def test_one_seed_gives_the_same_demonstration_twice(flipup_runs):
    (kind, _, _, first_outcome, first), (again, status, log, outcome, second) = \
        flipup_runs[0], flipup_runs[2]
    assert kind == again and status == 0, log
    a, b = (read_bag(bag).messages["/joint_states"] for bag in (first, second))
    assert len(a) == len(b)
    # the sim's clock runs on between the runs: stamps shift by one constant, nothing else
    shift = {stamp_ns(y) - stamp_ns(x) for (_, x), (_, y) in zip(a, b)}
    assert len(shift) == 1
    for (_, x), (_, y) in zip(a, b):
        np.testing.assert_array_equal(x.position, y.position)
        np.testing.assert_array_equal(x.velocity, y.velocity)
        np.testing.assert_array_equal(x.effort, y.effort)
    assert outcome.reward == first_outcome.reward and outcome.note == first_outcome.note


def test_an_invalid_kind_ends_the_demonstrator_with_a_reason(launch):
    proc = launch.run("lff_teach", "demonstrator", name=unique("demonstrator_bad"),
                      params={"task": "flipup", "kind": "sideways", "timeout": 1.0})
    assert proc.popen.wait(30.0) == 2
    log = proc.log_text()
    assert "cannot start" in log and "sideways" in log and "too_little" in log, log


# -- the skeleton demonstrator ------------------------------------------------------------------

def test_the_skeleton_stream_reaches_the_teach_node_at_30_fps_and_refines_as_in_process(
        ros, launch, tmp_path):
    teach = unique("teach_skeleton")
    topic = f"/{teach}/skeleton"
    target = (NAO.start_position, NAO.end_position)
    launch.run("lff_teach", "teach", name=teach, wait_node=teach, remaps={"__node": teach},
               params={"mode": "skeleton", "task": "nao_basket", "skeleton_topic": topic,
                       "target_min": target[0], "target_max": target[1],
                       "output_dir": str(tmp_path / "throws")})
    client = ros.client(StopDemo, f"/{teach}/stop")
    assert "not recording" in ros.call(client, StopDemo.Request()).message
    name = unique("skeleton_demonstrator")
    proc = launch.run("lff_teach", "skeleton_demonstrator", name=name, remaps={"__node": name},
                      params={"actor": 4, "repetition": 2, "seed": 0, "topic": topic,
                              "teach_node": teach, "stamp_origin": 10.0})
    assert proc.popen.wait(60.0) == 0, proc.log_text()
    (bag,) = [p.parent for p in (tmp_path / "throws").glob("*/metadata.yaml")]
    frames = throw_over_head(3, 1, seed=0)
    received = read_bag(bag).messages["/skeleton"]
    assert len(received) == len(frames)
    stamps = np.array([stamp_ns(m) for _, m in received]) * 1e-9
    np.testing.assert_allclose(stamps, 10.0 + np.array([f.stamp for f in frames]), atol=1e-6)
    # paced at the frames' own times (30 fps): the teach node's receive times follow them (a
    # burst would have a median gap near 0; a loaded machine bunches receptions by a few ms)
    arrivals = np.array([t for t, _ in received]) * 1e-9
    assert np.median(np.diff(arrivals)) == pytest.approx(1 / 30, rel=0.25)
    assert arrivals[-1] - arrivals[0] == pytest.approx(stamps[-1] - stamps[0], rel=0.1)
    refined = refine_skeleton_throw(frames, ThrowRefinement(target=target))
    demo = read_demo_bag(bag)
    got_stamps, got = demo.select(["RShoulderPitch"])
    np.testing.assert_allclose(got_stamps, 10.0 + refined.stamps, atol=1e-6)
    np.testing.assert_allclose(got[:, 0], refined.shoulder_pitch, atol=1e-9)
    assert demo.info.demonstrator == "synthetic-actor04" and not demo.info.labelled
