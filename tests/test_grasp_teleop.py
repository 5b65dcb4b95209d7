"""Teleoperated grasp demonstrations recorded by the teach node over DDS.

A sim bridge (baxter, grasp_cuboid, 100 Hz lockstep), a teach node recording the teleoperator's
decision-rate joint states and its actions, and the grasp_teleop node for two seeds. The bags
must read as grasp demonstrations whose states, actions and labels equal the same operators'
in-process episodes (the loop is lockstep: DDS changes nothing), and whose label is the sim's.
"""
from __future__ import annotations

import numpy as np

from lff_learner.irl.demos import load_grasp_demos
from lff_sim_bridge.grasping import GraspEnv
from lff_teach.teleoperator import Teleoperator


def test_teleoperated_grasps_recorded_by_the_teach_node_equal_the_in_process_ones(launch,
                                                                                 tmp_path):
    out = tmp_path / "demos"
    launch.run("lff_sim_bridge", "sim", name="grasp_sim", wait_node="sim_bridge",
               params={"robot": "baxter", "task": "grasp_cuboid", "rate": 100.0,
                       "lockstep_timeout": 2.0})
    launch.run("lff_teach", "teach", name="grasp_teach", wait_node="teach",
               params={"robot": "baxter", "output_dir": str(out),
                       "state_topic": "/grasp_teleop/joint_states",
                       "action_topic": "/lff/grasp_action"})
    proc = launch.run("lff_teach", "grasp_teleop", name="grasp_teleop",
                      params={"object": "cuboid", "seed": 3, "count": 2})
    assert proc.popen.wait(240.0) == 0, proc.log_text()
    demos = load_grasp_demos(out, "cuboid")
    assert len(demos) == 2
    env = GraspEnv("cuboid")
    for demo, seed in zip(demos, (3, 4)):
        record = env.rollout(Teleoperator("cuboid", seed))
        np.testing.assert_allclose(demo.actions, np.array(record.actions), atol=1e-12)
        np.testing.assert_allclose(demo.states, np.array(record.states), atol=1e-9)
        assert demo.success == record.outcome.success
        assert demo.failure_mode == record.outcome.failure_mode
