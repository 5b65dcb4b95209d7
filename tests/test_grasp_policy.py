"""A policy learnt by BIRLF executes grasps in the simulated Baxter scene over DDS.

A short BIRLF fit in process (a few teleoperated demonstrations, 2 training episodes) saves its
policy; a sim bridge (baxter, grasp_cuboid, lockstep at 100 Hz) and the grasp_policy node run
one episode against it over DDS. The node must report the episode and the sim's verdict, and
the same policy in process must give the same verdict and step count (the loop is lockstep, so
the DDS run is the in-process run). A missing policy file is refused at start (exit 2).
"""
from __future__ import annotations

import re

import numpy as np
import pytest

from lff_learner.irl.agent import SavedPolicy
from lff_learner.irl.demos import GraspDemo
from lff_learner.irl.training import TrainConfig, train
from lff_sim_bridge.grasping import GraspEnv
from lff_teach.teleoperator import Teleoperator


@pytest.fixture(scope="module")
def policy_file(tmp_path_factory):
    env = GraspEnv("cuboid")
    demos = []
    for seed in range(6):
        record = env.rollout(Teleoperator("cuboid", seed))
        demos.append(GraspDemo(np.array(record.states), np.array(record.actions),
                               record.outcome.success, record.outcome.failure_mode, str(seed)))
    successes = [d for d in demos if d.success]
    failures = [d for d in demos if not d.success] or successes[-1:]
    path = tmp_path_factory.mktemp("policy") / "policy.pt"
    train("birlf", "cuboid", successes[:4], failures[:2], successes,
          TrainConfig(episodes=2, eval_every=1, warmup=20, clone_steps=200, updates=5,
                      policy_iteration=5), seed=3, policy_path=str(path))
    return path


def test_grasp_policy_runs_an_episode_over_dds_like_in_process(launch, policy_file):
    launch.run("lff_sim_bridge", "sim", name="grasp_sim", wait_node="sim_bridge",
               params={"robot": "baxter", "task": "grasp_cuboid", "rate": 100.0,
                       "lockstep_timeout": 2.0})
    proc = launch.run("lff_learner", "grasp_policy", name="grasp_policy",
                      params={"policy": str(policy_file), "episodes": 1})
    status = proc.popen.wait(240.0)
    log = proc.log_text()
    assert status in (0, 1), log
    line = re.search(r"episode  1\s+(\d+) steps\s+ended (\w+)\s+(SUCCESS|failure \((\w+)\))", log)
    assert line, log
    assert "of 1 grasps succeeded" in log
    record = GraspEnv("cuboid").rollout(SavedPolicy(str(policy_file)))
    assert int(line.group(1)) == len(record.actions)
    assert line.group(2) == record.end
    assert (line.group(3) == "SUCCESS") == record.outcome.success
    assert status == (0 if record.outcome.success else 1)


def test_grasp_policy_without_a_policy_file_cannot_start(launch, tmp_path):
    proc = launch.run("lff_learner", "grasp_policy", name="grasp_policy_bad",
                      params={"policy": str(tmp_path / "none.pt")})
    assert proc.popen.wait(60.0) == 2
    assert "parameter policy must name a policy file" in proc.log_text()
