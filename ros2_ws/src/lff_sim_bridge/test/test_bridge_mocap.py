"""Mocap poses into the sim bridge (SimBridge.mocap, the sim node's /lff/mocap): the teaching
scene's hand moves before the next step exactly as Simulation.set_mocap moves it in process; in
lockstep an accepted pose clocks the sim; a pose the scene cannot take is refused with a warning
naming the message's field and what it expects, and nothing moves."""
from __future__ import annotations

import math

import numpy as np
import pytest

from lff_sim_bridge.bridge import SimBridge
from lff_sim_bridge.config import PARAMETERS
from lff_sim_bridge.sim import Simulation
from lff_sim_bridge.tasks.peg_in_hole import PegInHoleTeach

RATE = 100.0
HAND = (0.5, 0.085, 0.265)
TILT = (math.cos(0.05), math.sin(0.05), 0.0, 0.0)


class Log:
    def __init__(self) -> None:
        self.warnings: list[str] = []

    def info(self, message: str) -> None:
        pass

    def warning(self, message: str) -> None:
        self.warnings.append(message)

    error = warning


@pytest.fixture
def bridge():
    made = []

    def make(**params) -> SimBridge:
        stamps: list[int] = []
        log = Log()
        b = SimBridge(PARAMETERS.config({"robot": "ur5", "task": "peg_in_hole_teach",
                                         "rate": RATE, "lockstep_timeout": 30.0, **params}),
                      lambda stamp, _state: stamps.append(stamp), lambda _end: None, log)
        b.stamps, b.log = stamps, log
        made.append(b)
        b.start()
        return b

    yield make
    for b in made:
        b.stop()


def in_process(steps: int) -> Simulation:
    task = PegInHoleTeach()
    sim = Simulation(task.robot, task, control_rate=RATE)
    for _ in range(steps):
        sim.set_mocap(task.hand_body, HAND, TILT)
        sim.step(None)
    return sim


def test_a_pose_moves_the_hand_and_steps_one_period_in_lockstep(bridge):
    b = bridge()
    for _ in range(3):
        b.mocap("hand", HAND, TILT)
    assert len(b.stamps) == 1 + 3 and not b.log.warnings
    tip, quaternion = b.tracked_pose()
    expected = in_process(3).tracked_pose()
    np.testing.assert_array_equal(tip, expected[0])
    np.testing.assert_array_equal(quaternion, expected[1])


def test_without_mocap_steps_the_pose_waits_for_the_next_command(bridge):
    b = bridge(mocap_steps=False)
    b.mocap("hand", HAND, TILT)
    assert len(b.stamps) == 1                                  # the start state only
    b.command([0.0])
    assert len(b.stamps) == 2
    np.testing.assert_array_equal(b.tracked_pose()[0], in_process(1).tracked_pose()[0])


@pytest.mark.parametrize("body, position, quaternion, field, expected", [
    ("nobody", HAND, TILT, "header.frame_id", "expected one of: hand"),
    ("device", HAND, TILT, "header.frame_id", "expected one of: hand"),   # a free body
    ("hand", (0.5, math.nan, 0.26), TILT, "pose.position", "must be finite"),
    ("hand", HAND, (1.0, math.inf, 0.0, 0.0), "pose.orientation", "must be finite"),
    ("hand", HAND, (0.0, 0.0, 0.0, 0.0), "pose.orientation", "expected a unit quaternion"),
])
def test_a_pose_the_scene_cannot_take_is_refused_by_field_and_nothing_moves(
        bridge, body, position, quaternion, field, expected):
    b = bridge()
    before = b.tracked_pose()[0]
    b.mocap(body, position, quaternion)
    assert len(b.stamps) == 1                                  # no step
    warning, = b.log.warnings
    assert warning.startswith(f"mocap ignored ({field}") and expected in warning
    assert "nothing moved" in warning
    b.command([0.0])                                           # the hand stayed where it was
    np.testing.assert_allclose(b.tracked_pose()[0], before, atol=1e-4)
    b.mocap("hand", HAND, TILT)                                # and the bridge goes on
    assert len(b.stamps) == 3
