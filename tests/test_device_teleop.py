"""A teaching-device demonstration recorded over DDS ([HDM20] Sect. IV-A).

A sim bridge (ur5, peg_in_hole_teach, 100 Hz lockstep), a teach node in device mode recording
the tip's tracked pose, and the device_teleop node moving the sim's mocap hand as the scripted
person. The bag must equal the in-process ``record_device_demonstration`` of the same kind and
seed: the same 51 poses at the same stamps (from the take's first), the same poses to the bit
(the person sees the same tip and answers in lockstep: DDS changes nothing) and the same label.
An unknown kind ends the node at start, exit 2, naming the parameter and the kinds.
"""
from __future__ import annotations

import time

import numpy as np
import pytest

from lff_common.bags import read_pose_bag
from lff_teach.device_demo import record_device_demonstration


@pytest.mark.parametrize("kind, seed", [("success", 2)])
def test_a_device_demonstration_over_dds_equals_the_in_process_one(launch, tmp_path, kind,
                                                                   seed):
    out = tmp_path / "demos"
    launch.run("lff_sim_bridge", "sim", name="device_sim", wait_node="sim_bridge",
               params={"robot": "ur5", "task": "peg_in_hole_teach", "rate": 100.0,
                       "lockstep_timeout": 2.0})
    launch.run("lff_teach", "teach", name="device_teach", wait_node="teach",
               params={"mode": "device", "output_dir": str(out)})
    began = time.monotonic()
    proc = launch.run("lff_teach", "device_teleop", name="device_teleop",
                      params={"kind": kind, "seed": seed})
    assert proc.popen.wait(60.0) == 0, proc.log_text()
    print(f"device_teleop: {time.monotonic() - began:.1f} s from start to exit")
    bag, = out.iterdir()
    dds = read_pose_bag(bag)
    reply, outcome = record_device_demonstration(kind, seed, tmp_path / "in_process")
    local = read_pose_bag(reply.bag_path)
    assert len(dds.stamps) == len(local.stamps) == 51
    np.testing.assert_allclose(dds.stamps - dds.stamps[0], local.stamps, rtol=0, atol=1e-9)
    np.testing.assert_allclose(dds.positions, local.positions, rtol=0, atol=1e-12)
    np.testing.assert_allclose(dds.quaternions, local.quaternions, rtol=0, atol=1e-12)
    assert dds.info.labelled and local.info.labelled
    assert (dds.info.success, dds.info.failure_mode, dds.info.note) == (
        local.info.success, local.info.failure_mode, local.info.note)
    assert dds.info.success == outcome.success
    assert (dds.info.kind, dds.info.task, dds.info.robot, dds.info.demonstrator) == (
        "device", "peg_in_hole", "ur5", f"scripted-device-person-{seed}")


def test_an_unknown_kind_ends_the_teleop_at_start_naming_the_parameter(launch):
    proc = launch.run("lff_teach", "device_teleop", name="device_teleop_bad",
                      params={"kind": "sideways"})
    assert proc.popen.wait(30.0) == 2
    assert "kind" in proc.log_text() and "overshoot_+x" in proc.log_text()
