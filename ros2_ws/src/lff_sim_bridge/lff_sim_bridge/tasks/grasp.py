"""Baxter grasp ([XLZ19] Sect. V): grasp a cuboid or a mug on a table and lift it.

The scene (``models/grasp.xml``): Baxter with its electric grippers before a table (top 0.76 m)
with a cuboid (0.05 x 0.05 x 0.10 m, 0.2 kg) and a mug (70 mm, 0.10 m tall, 0.25 kg, handle
towards +x). The task's target stands at the table's centre (:data:`TARGET_XY`), the other
object at the table's far corner (:data:`PARKED_XY`). The right arm starts in
:data:`START_POSE`: the gripper 0.25 m above and behind the target, pointing straight down,
fingers open (100 mm), closing across the world's y. Nothing is randomised.

The right arm's 7 joints and its two fingers are commanded (velocities); how a 4-D action of
[XLZ19] becomes those commands, and the episode around it, is :mod:`lff_sim_bridge.grasping`.

The verdict, judged physically once per control period ([XLZ19]: "the actual evaluation is
done by a physics engine"):

- ``collision``: any part of the robot touches the table or the other object;
- ``tipped``: the target tilts :data:`TILT` or more from upright, or leaves the table's
  top without being held (knocked over, pushed off);
- success: the target is *held* (touching both finger pads), clear of the table, raised
  :data:`LIFT` above where it stood, and stays so for :data:`HOLD_TIME`: the grasp survived the
  lift of the grasp check (:func:`lff_sim_bridge.grasping.GraspEpisode.validate` raises the
  wrist 0.10 m in 1 s, then holds);
- ``missed``: the wrist has risen :data:`RISE` above the lowest point it reached while the
  target was never touched by both pads, and the target is not raised;
- ``slipped``: the target was held at some time, but the wrist rose :data:`RISE` and the
  target is down again (on the table, not held) for :data:`SETTLE` s;
- ``timeout`` (the Simulation's): no verdict within :attr:`GraspTask.timeout` (100 decision
  steps of 0.1 s, then the grasp check).

``reward`` is NaN (the task defines none; [XLZ19] Eq. 15's evaluation reward is
``lff_learner.irl.ground_truth``'s).
"""
from __future__ import annotations

import math
from types import MappingProxyType

import mujoco
import numpy as np

from ..task import Outcome, Task, register_task
from .fixtures import box_top

OBJECTS = ("cuboid", "mug")
"""The objects of the grasp scene, in the order the task names list them."""
TARGET_XY = (0.72, -0.46)
"""Where the target stands on the table (the table's centre) [m]."""
PARKED_XY = (0.95, -0.20)
"""Where the other object stands (the table's far corner) [m]."""
ARM = ("right_s0", "right_s1", "right_e0", "right_e1", "right_w0", "right_w1", "right_w2")
FINGERS = ("r_gripper_l_finger_joint", "r_gripper_r_finger_joint")
START_POSE = MappingProxyType(dict(zip(
    ARM, (0.0651, -0.8240, 0.2221, 1.4529, -0.1834, 0.9624, -0.4504))))
"""The right arm's start [rad]: gripper site at (0.62, -0.62, 1.10) m, pointing down, its y
axis along the world's (solved once with :class:`~lff_sim_bridge.kinematics.ResolvedRate`)."""
TILT = math.radians(30.0)
LIFT = 0.05
"""[m] how far the target must be raised ..."""
HOLD_TIME = 1.0
"""... and for how long [s], held, for a success."""
RISE = 0.08
"""[m] the wrist above its lowest point: the grasp check's lift is under way."""
SETTLE = 0.3
"""[s] a target down and not held after the rise has slipped."""
PADS = ("right_gripper_l_finger", "right_gripper_r_finger")
WRIST_SITE = "right_gripper"


def _since(start: float | None, holds: bool, time: float) -> float | None:
    if not holds:
        return None
    return time if start is None else start


class GraspTask(Task):
    """Grasp ``object`` (one of :data:`OBJECTS`) and lift it (module docstring).

    Raises
    ------
    ValueError
        ``object`` is not an object of the scene (the message lists them).
    """

    robot = "baxter"
    scene = "grasp.xml"
    controlled_joints = ARM + FINGERS
    initial_position = START_POSE
    timeout = 14.0
    object: str = ""

    def __init__(self, object: str | None = None) -> None:
        chosen = self.object if object is None else object
        if chosen not in OBJECTS:
            raise ValueError(f"object: the grasp scene has no object {chosen!r}; it has "
                             f"{', '.join(OBJECTS)}")
        self.object = chosen
        self.name = f"grasp_{chosen}"
        self.other = next(o for o in OBJECTS if o != chosen)
        self._ids: dict | None = None

    # -- the scene's ids -----------------------------------------------------------------------

    def _index(self, model: mujoco.MjModel) -> dict:
        if self._ids is None:
            robot_bodies = set()
            for b in range(model.nbody):
                root = b
                while model.body_parentid[root] != 0:
                    root = model.body_parentid[root]
                if model.body(root).name == "base":
                    robot_bodies.add(b)
            body = {o: model.body(o).id for o in OBJECTS}
            table = model.geom("table").id
            target_geoms = model.geom_bodyid == body[self.object]
            on_table = np.zeros((model.ngeom, model.ngeom), bool)  # [g1, g2]: target-table
            on_table[target_geoms, table] = on_table[table, target_geoms] = True
            self._ids = dict(
                robot_geoms=np.array([model.geom_bodyid[g] in robot_bodies
                                      for g in range(model.ngeom)]),
                target_geoms=target_geoms, target_on_table=on_table,
                target=body[self.object], other=body[self.other],
                table=table, floor=model.geom("floor").id,
                pads=tuple(model.geom(p).id for p in PADS),
                wrist=model.site(WRIST_SITE).id,
                table_top=box_top(model, "table"),
                joint={o: model.joint(o).id for o in OBJECTS})
        return self._ids

    # -- Task hooks ----------------------------------------------------------------------------

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData,
              rng: np.random.Generator) -> None:
        ids = self._index(model)
        for name, (x, y) in ((self.object, TARGET_XY), (self.other, PARKED_XY)):
            adr = model.jnt_qposadr[ids["joint"][name]]
            # the cuboid's frame is its centre, the mug's its bottom face
            z = ids["table_top"] + (0.05 if name == "cuboid" else 0.0)
            data.qpos[adr:adr + 7] = [x, y, z, 1.0, 0.0, 0.0, 0.0]
        mujoco.mj_kinematics(model, data)
        self._rest_z = float(data.xpos[ids["target"]][2])
        self._wrist_low = math.inf
        self._ever_held = False
        self._held_since: float | None = None
        self._down_since: float | None = None
        self._missed_since: float | None = None

    def update(self, model: mujoco.MjModel, data: mujoco.MjData) -> Outcome | None:
        ids = self._index(model)
        t = float(data.time)
        n = data.ncon
        g1, g2 = data.contact.geom1[:n], data.contact.geom2[:n]
        robot1, robot2 = ids["robot_geoms"][g1], ids["robot_geoms"][g2]
        both = np.flatnonzero(robot1 & robot2)
        if both.size:
            c = both[0]
            return self._verdict(t, "collision", f"the robot touched itself "
                                 f"({model.geom(g1[c]).name}, {model.geom(g2[c]).name})")
        mine = robot1 | robot2
        touching_pads = set()
        if mine.any():
            own = np.where(robot1, g1, g2)
            other = np.where(robot1, g2, g1)
            on_target = ids["target_geoms"][other]
            bad = np.flatnonzero(mine & ~on_target)
            if bad.size:
                c = bad[0]
                return self._verdict(t, "collision", f"{model.geom(own[c]).name} touched "
                                     f"{model.geom(other[c]).name}")
            touching_pads = set(own[mine & on_target].tolist()) & set(ids["pads"])
        target_on_table = bool(ids["target_on_table"][g1, g2].any())
        held = len(touching_pads) == 2
        self._ever_held |= held
        tilt = _tilt(data.xquat[ids["target"]])
        position = data.xpos[ids["target"]]
        raised = float(position[2]) - self._rest_z
        if tilt >= TILT:
            return self._verdict(t, "tipped", f"the {self.object} tilted {math.degrees(tilt):.0f}"
                                 f" deg ({'held' if held else 'not held'})")
        if not held and raised < -0.02:
            return self._verdict(t, "tipped", f"the {self.object} left the table top")
        lifted = held and not target_on_table and raised >= LIFT
        self._held_since = _since(self._held_since, lifted, t)
        if self._held_since is not None and t - self._held_since >= HOLD_TIME - 1e-9:
            return Outcome(success=True, time=t, note=f"held the {self.object} {raised:.3f} m "
                                                      f"up for {HOLD_TIME:g} s")
        wrist_z = float(data.site_xpos[ids["wrist"]][2])
        self._wrist_low = min(self._wrist_low, wrist_z)
        rising = wrist_z - self._wrist_low >= RISE
        down = not held and raised < 0.02
        self._down_since = _since(self._down_since, rising and down, t)
        if self._down_since is not None and t - self._down_since >= SETTLE - 1e-9:
            if self._ever_held:
                return self._verdict(t, "slipped", f"the {self.object} slipped out of the "
                                     f"fingers during the lift")
            return self._verdict(t, "missed", f"the gripper rose without the {self.object} "
                                 f"between both fingers")
        return None

    @staticmethod
    def _verdict(t: float, mode: str, note: str) -> Outcome:
        return Outcome(success=False, failure_mode=mode, time=t, note=note)


def _tilt(quat: np.ndarray) -> float:
    """The angle [rad] between a body's z axis and the world's, from its quaternion (w x y z)."""
    w, x, y, z = quat
    cos = 1.0 - 2.0 * (x * x + y * y)
    return float(math.acos(max(-1.0, min(1.0, cos))))


@register_task
class GraspCuboid(GraspTask):
    """Grasp the cuboid (``grasp_cuboid``)."""

    name = "grasp_cuboid"
    object = "cuboid"


@register_task
class GraspMug(GraspTask):
    """Grasp the mug (``grasp_mug``)."""

    name = "grasp_mug"
    object = "mug"


def grasp_task(object: str) -> GraspTask:
    """The grasp task of ``object``; ValueError naming the scene's objects for another."""
    return GraspTask(object)
