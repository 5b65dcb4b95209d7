"""The grasp demonstrations of [XLZ19] Sect. V-C, made by the scripted teleoperators.

:func:`record_grasp_demonstrations` plays teleoperator seeds from ``first_seed`` on in the
in-process grasp sim (:class:`~lff_sim_bridge.grasping.GraspEnv`, grasp check included), labels
each by the sim's verdict and keeps it until each label's quota is filled ([XLZ19]: cuboid 87
successes and 33 failures, mug 76 and 44; :data:`QUOTAS`): the operators' spread
(:data:`lff_teach.teleoperator.STYLES`) gives success rates near the paper's, and the quotas
make the split exact. Every kept attempt becomes one bag (``write_demo_bag``):

| topic | what |
|---|---|
| ``/joint_states`` | the right arm's 7 joints and the gripper's 2 fingers at each decision instant (10 Hz), the last one after the last action |
| ``/lff/grasp_action`` | sensor_msgs/JointState named ``a_x a_y a_z a_t``: the action taken at each instant (its position field), stamped like the state it answers |
| ``/lff/demo_info`` | task ``grasp_<object>``, robot ``baxter``, kind ``teleoperated``, the verdict, the plan in the note |
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np

from lff_common.bags import DemoInfoData, JointStates, joint_state_message, seconds_to_ns, \
    write_demo_bag
from lff_sim_bridge.grasping import ACTION_NAMES, GraspEnv
from lff_sim_bridge.tasks.grasp import ARM, FINGERS
from lff_teach.teleoperator import Teleoperator

QUOTAS = {"cuboid": (87, 33), "mug": (76, 44)}
"""[XLZ19] Sect. V-C: (successes, failures) of the 120 demonstrations per object."""
ACTION_TOPIC = "/lff/grasp_action"
MAX_SEEDS = 2000


def record_grasp_demonstrations(object: str, out: Path, *, first_seed: int = 0,
                                quotas: tuple[int, int] | None = None,
                                log: Callable[[str], None] = print) -> dict:
    """Fill ``out`` with ``quotas`` (successes, failures) grasp bags of ``object``; returns
    counts: kept, seeds tried, the natural success rate."""
    want_success, want_failure = quotas or QUOTAS[object]
    env = GraspEnv(object)
    joints = ARM + FINGERS
    index = env.sim.robot.indices(list(joints))
    kept = {True: 0, False: 0}
    tried = successes = 0
    out.mkdir(parents=True, exist_ok=True)
    seed = first_seed
    while kept[True] < want_success or kept[False] < want_failure:
        if seed >= first_seed + MAX_SEEDS:
            raise RuntimeError(f"{object}: quotas not filled within {MAX_SEEDS} seeds")
        operator = Teleoperator(object, seed)
        record = env.rollout(operator)
        outcome = record.outcome
        tried += 1
        successes += outcome.success
        quota = want_success if outcome.success else want_failure
        if kept[outcome.success] < quota:
            stamps = np.array(record.stamps)
            positions = np.ascontiguousarray(np.array(record.positions)[:, index])
            actions = [(seconds_to_ns(t), joint_state_message(ACTION_NAMES, a, stamp=t))
                       for t, a in zip(stamps, record.actions)]
            info = DemoInfoData(
                task=env.task.name, robot="baxter", joints=joints, labelled=True,
                success=outcome.success, failure_mode=outcome.failure_mode,
                demonstrator=f"scripted-operator-{seed}", kind="teleoperated",
                note=f"{operator.plan.describe()}; the sim says "
                     f"{'success' if outcome.success else outcome.failure_mode}: {outcome.note}")
            name = f"{env.task.name}_{seed:04d}"
            write_demo_bag(out / name, JointStates(names=list(joints), stamps=stamps,
                                                   positions=positions),
                           info, extra={ACTION_TOPIC: actions})
            kept[outcome.success] += 1
            log(f"  {name}: {'success' if outcome.success else outcome.failure_mode} "
                f"({len(record.actions)} steps)")
        seed += 1
    return {"successes": kept[True], "failures": kept[False], "tried": tried,
            "success_rate": successes / tried}
