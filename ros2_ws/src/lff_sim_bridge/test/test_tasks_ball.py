"""The monitors' helpers: fixture geometry (lff_sim_bridge.tasks.fixtures) and the ball tracker
(lff_sim_bridge.tasks.ball), on small hand-made scenes with hand-computed answers."""
import math

import mujoco
import numpy as np
import pytest

from lff_sim_bridge.tasks.ball import REST_SPEED, SETTLE_TIME, BallTracker
from lff_sim_bridge.tasks.fixtures import Box, box_top

# A 0.2 x 0.1 box container, walls 0.05 high (0.04 on the near side) on a 0.01 floor, and a
# ball dropped from 0.5 m beside it onto the ground plane.
SCENE = """<mujoco>
  <option timestep="0.002"/>
  <worldbody>
    <geom name="ground" type="plane" size="2 2 0.1"/>
    <geom name="floor" type="box" pos="1 0 0.005" size="0.12 0.07 0.005"/>
    <geom name="near" type="box" pos="0.89 0 0.02" size="0.01 0.07 0.02"/>
    <geom name="far" type="box" pos="1.11 0 0.025" size="0.01 0.07 0.025"/>
    <geom name="left" type="box" pos="1 0.06 0.025" size="0.12 0.01 0.025"/>
    <geom name="right" type="box" pos="1 -0.06 0.025" size="0.12 0.01 0.025"/>
    <body name="ball" pos="0 0 0.5">
      <freejoint/>
      <geom name="ball" type="sphere" size="0.02" mass="0.02"/>
    </body>
    <body name="post" pos="0.5 0 0.2">
      <geom name="post" type="box" size="0.05 0.05 0.05"/>
    </body>
  </worldbody>
</mujoco>
"""


@pytest.fixture(scope="module")
def model():
    return mujoco.MjModel.from_xml_string(SCENE)


def test_a_container_of_fixture_boxes_encloses_its_inner_faces(model):
    inside = Box.inside(model, ["near", "far", "left", "right"], "floor")
    np.testing.assert_allclose(inside.lower, [0.90, -0.05, 0.01])
    np.testing.assert_allclose(inside.upper, [1.10, 0.05, 0.04])   # the lowest rim: the near wall
    assert inside.contains(np.array([1.0, 0.0, 0.02]))
    assert not inside.contains(np.array([1.0, 0.0, 0.045]))
    assert inside.above(np.array([1.0, 0.0, 0.3])) and not inside.above(np.array([1.2, 0, 0]))
    assert box_top(model, "far") == pytest.approx(0.05)


def test_fixtures_must_be_world_boxes_that_enclose_a_space(model):
    with pytest.raises(ValueError, match="do not enclose a space on all sides"):
        Box.inside(model, ["near", "far", "left"], "floor")
    with pytest.raises(ValueError, match="post: expected a box geom of the world body"):
        box_top(model, "post")
    with pytest.raises(ValueError, match="ground: expected a box geom of the world body"):
        box_top(model, "ground")


def test_tracker_sees_the_descent_the_first_touch_and_the_rest(model):
    data = mujoco.MjData(model)
    tracker = BallTracker(model, "ball", launcher=["post"], heights=[0.3, 0.1])
    g = -model.opt.gravity[2]
    times = {}
    while data.time < 1.5:
        mujoco.mj_step(model, data)
        tracker.update(data)
        for height in (0.3, 0.1):
            if tracker.descent(height) is not None:
                times.setdefault(height, data.time)
        if tracker.resting(data):
            break
    dt = model.opt.timestep
    for height in (0.3, 0.1):
        # Free fall from 0.5 m under semi-implicit Euler: z_n = 0.5 - g dt^2 n (n + 1) / 2; the
        # tracker sees the first n with z_n <= h one step later (after mj_step, xpos is that of
        # the step's start).
        n = math.ceil((math.sqrt(1 + 8 * (0.5 - height) / (g * dt**2)) - 1) / 2)
        assert times[height] == pytest.approx((n + 1) * dt, abs=1e-9)
        assert abs(times[height] - math.sqrt(2 * (0.5 - height) / g)) < 2 * dt
        assert height - g * dt * times[height] <= tracker.descent(height)[2] <= height
    touch = tracker.first_touch
    assert touch.geom == "ground" and touch.position[2] == pytest.approx(0.02, abs=0.01)
    assert tracker.moved and tracker.resting(data)
    assert np.linalg.norm(data.qvel[:3]) < REST_SPEED
    assert tracker.descent(0.2) is None   # not watched


def test_tracker_ignores_its_launcher_and_needs_motion_to_rest(model):
    data = mujoco.MjData(model)
    data.qpos[:3] = [0.5, 0.0, 0.27]   # resting on the post, which is the launcher
    tracker = BallTracker(model, "ball", launcher=["post"])
    for _ in range(round(2 * SETTLE_TIME / model.opt.timestep)):
        mujoco.mj_step(model, data)
        tracker.update(data)
    assert tracker.first_touch is None
    assert not tracker.moved and not tracker.resting(data)
