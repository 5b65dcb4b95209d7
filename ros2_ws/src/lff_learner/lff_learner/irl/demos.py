"""Grasp demonstrations as (state, action) sequences, from the teach node's bags.

A grasp bag (``tools/make_bags.py``, ``lff_teach``'s grasp teleoperator and teach node) holds
``/joint_states`` at the decision instants (the arm's 7 joints and the gripper's 2 fingers),
``/lff/grasp_action`` (sensor_msgs/JointState named ``a_x a_y a_z a_t``: the 4-D action taken
at each of those instants in its position field, stamped with the state it answers) and the DemoInfo label. :func:`read_grasp_bag` turns it into
a :class:`GraspDemo`: the 9-D states by forward kinematics, the actions as recorded, checked:

- every action finite and in [-1, 1], one per state but the last, stamps matching;
- the label present, for this task (``grasp_<object>``, robot ``baxter``);
- consistent with the physics: a demonstration labelled a success must end with the fingers
  stopped on something (neither fully open nor shut).

Anything else is a :class:`GraspBagError` naming the bag and the reason; nothing is changed on
disk. :func:`load_grasp_demos` reads a directory and reports every refused bag at once.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from lff_common.bags import BagError, read_demo_bag
from lff_sim_bridge.grasping import (ACTION_DIM, ACTION_NAMES, STATE_DIM, check_action,
                                     grasp_state)
from lff_sim_bridge.kinematics import Kinematics
from lff_sim_bridge.tasks.grasp import ARM, FINGERS, OBJECTS

ACTION_TOPIC = "/lff/grasp_action"
"""The bag topic of the demonstrator's actions (sensor_msgs/msg/JointState, a stamped named
vector)."""
OPEN_MARGIN = 0.003
"""[m] finger joints within this of a limit count as fully open or shut."""


class GraspBagError(ValueError):
    """A grasp bag that cannot be used: ``path`` and ``reason``."""

    def __init__(self, path: Path | str, reason: str) -> None:
        super().__init__(f"{path}: {reason}")
        self.path, self.reason = Path(path), reason


@dataclass(frozen=True, eq=False)
class GraspDemo:
    """One grasp attempt.

    Attributes
    ----------
    states : (T + 1, 9) [m]
    actions : (T, 4) in [-1, 1]
    success : the label
    failure_mode : the failure's kind; "" on success
    name : where it came from (a bag path, a seed)
    """

    states: np.ndarray
    actions: np.ndarray
    success: bool
    failure_mode: str = ""
    name: str = ""

    def __post_init__(self) -> None:
        s = np.asarray(self.states, dtype=float)
        a = np.asarray(self.actions, dtype=float)
        if s.ndim != 2 or s.shape[1] != STATE_DIM or a.ndim != 2 or a.shape[1] != ACTION_DIM \
                or s.shape[0] != a.shape[0] + 1 or a.shape[0] < 1:
            raise ValueError(f"{self.name}: expected states (T + 1, {STATE_DIM}) and actions "
                             f"(T, {ACTION_DIM}) with T >= 1, got {s.shape} and {a.shape}")
        if not np.all(np.isfinite(s)):
            raise ValueError(f"{self.name}: states must be finite")
        for k, action in enumerate(a):
            check_action(action, f"{self.name}: action of step {k}")
        object.__setattr__(self, "states", s)
        object.__setattr__(self, "actions", a)

    def __len__(self) -> int:
        return self.actions.shape[0]


def read_grasp_bag(path: Path | str, object: str,
                   kinematics: Kinematics | None = None) -> GraspDemo:
    """The :class:`GraspDemo` of one bag (module docstring); GraspBagError when refused."""
    if object not in OBJECTS:
        raise ValueError(f"object: the grasp scene has no object {object!r}; it has "
                         f"{', '.join(OBJECTS)}")
    try:
        bag = read_demo_bag(path)
        stamps, joints = bag.select(list(ARM + FINGERS))
    except BagError as exc:
        raise GraspBagError(path, exc.reason) from None
    info = bag.info
    task = f"grasp_{object}"
    if info is None or not info.labelled:
        raise GraspBagError(path, "not labelled (no DemoInfo, or labelled=false)")
    if info.task != task or info.robot != "baxter":
        raise GraspBagError(path, f"labelled for task {info.task!r} on {info.robot!r}, not "
                                  f"{task!r} on 'baxter'")
    messages = bag.other.get(ACTION_TOPIC, [])
    if not messages:
        raise GraspBagError(path, f"no messages on {ACTION_TOPIC}")
    actions, action_stamps = [], []
    for k, (_, msg) in enumerate(messages):
        if list(msg.name) != list(ACTION_NAMES):
            raise GraspBagError(path, f"{ACTION_TOPIC} message {k} names {list(msg.name)}, "
                                      f"expected {list(ACTION_NAMES)}")
        try:
            actions.append(check_action(np.asarray(msg.position, dtype=float),
                                        f"{ACTION_TOPIC} message {k}"))
        except ValueError as exc:
            raise GraspBagError(path, str(exc)) from None
        action_stamps.append(msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9)
    if len(stamps) != len(actions) + 1:
        raise GraspBagError(path, f"{len(stamps)} states for {len(actions)} actions: expected "
                                  "one state more than actions (truncated?)")
    wrong = np.flatnonzero(~np.isclose(action_stamps, stamps[:-1], rtol=0.0, atol=1e-6))
    if wrong.size:
        k = int(wrong[0])
        raise GraspBagError(path, f"the actions' stamps are not those of the states they "
                                  f"answer: {wrong.size} of {len(actions)} differ, the first, "
                                  f"action {k}, stamped {action_stamps[k]:.9f} s for state {k} "
                                  f"stamped {stamps[k]:.9f} s")
    kin = kinematics or Kinematics("baxter")
    full = kin.robot.home.copy()
    idx = kin.robot.indices(list(ARM + FINGERS))
    states = []
    for row in joints:
        full[idx] = row
        states.append(grasp_state(kin, full))
    fingers = joints[-1, -2:]
    lower, upper = kin.robot.lower[idx[-2:]], kin.robot.upper[idx[-2:]]
    shut = fingers[0] <= lower[0] + OPEN_MARGIN and fingers[1] >= upper[1] - OPEN_MARGIN
    wide = fingers[0] >= upper[0] - OPEN_MARGIN and fingers[1] <= lower[1] + OPEN_MARGIN
    if info.success and (shut or wide):
        raise GraspBagError(path, f"labelled a success, but its last state has the gripper "
                                  f"{'shut on nothing' if shut else 'fully open'}: mislabelled?")
    return GraspDemo(np.array(states), np.array(actions), info.success, info.failure_mode,
                     str(path))


def load_grasp_demos(directory: Path | str, object: str) -> list[GraspDemo]:
    """Every bag under ``directory`` (sorted by name); a GraspBagError listing every refused
    bag and why when any is refused (none is skipped silently)."""
    root = Path(directory)
    paths = sorted(p.parent for p in root.glob("*/metadata.yaml"))
    if not paths:
        raise GraspBagError(root, "no bags (directories with a metadata.yaml) here")
    kin = Kinematics("baxter")
    demos, problems = [], []
    for path in paths:
        try:
            demos.append(read_grasp_bag(path, object, kin))
        except GraspBagError as exc:
            problems.append(str(exc))
    if problems:
        raise GraspBagError(root, f"{len(problems)} of {len(paths)} bags refused:\n  "
                                  + "\n  ".join(problems))
    return demos


def split_demos(demos: Sequence[GraspDemo], total: int, ratio: tuple[int, int],
                rng: np.random.Generator) -> tuple[list[GraspDemo], list[GraspDemo]]:
    """A training set of ``total`` demonstrations with |D|:|F| = ``ratio``, drawn from
    ``demos`` by ``rng``: (successes, failures).

    Raises
    ------
    ValueError
        Fewer successes or failures than the split needs.
    """
    d_share, f_share = ratio
    n_fail = round(total * f_share / (d_share + f_share))
    n_success = total - n_fail
    successes = [d for d in demos if d.success]
    failures = [d for d in demos if not d.success]
    if n_success > len(successes) or n_fail > len(failures):
        raise ValueError(f"total: {total} demonstrations at {d_share}:{f_share} need "
                         f"{n_success} successes and {n_fail} failures; there are "
                         f"{len(successes)} and {len(failures)}")
    pick = lambda pool, n: [pool[i] for i in sorted(rng.choice(len(pool), n, replace=False))]
    return pick(successes, n_success), pick(failures, n_fail)
