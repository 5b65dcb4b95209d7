"""UR5 peg-in-hole with a compliant wrist ([HDM20] Sect. IV), and its teaching scene.

``peg_in_hole`` (:class:`PegInHole`): the UR5 (every joint controlled, by a Cartesian servo in
the controller: :mod:`lff_sim_bridge.kinematics`) carries a passive 5-DOF compliant wrist, a
parallel gripper and a 10 mm flat-ended peg (``models/soft_wrist.xml``, attached to the flange
site ``tool0`` by :meth:`PegInHole.edit_scene`) above a block with a round hole without chamfer
(the bore: :func:`add_bore`). A trial starts with the peg vertical, its tip 20 mm above the block
and 30 mm to -y of the hole's axis (the demonstrations' start), and lasts :attr:`timeout` (10 s,
one demonstration's length in [HDM20]). The task monitor:

- success: the peg's tip within :attr:`PegInHole.depth_tolerance` (2 mm) of the hole's bottom
  (inserted to depth: 18 of the 20 mm), inside the hole's radius; the verdict comes at once;
- ``left_workspace``: the tip more than :data:`WORKSPACE` from the hole's bottom in x or y, or
  higher than its z bound (a controller that runs away is stopped by the monitor too);
- ``not_inserted`` at the timeout, the note giving the tip's x-y-z error.

:meth:`PegInHole.error` is the x-y-z error [m] of the tip from the hole's bottom (the quantity of
[HDM20] Fig. 7). The tracked site is ``peg_tip`` (the motion capture of [HDM20] measured the
gripper's pose, the wrist being under-actuated).

``peg_in_hole_teach`` (:class:`PegInHoleTeach`): the same hole with the teaching device (a
copy of the gripper and peg on a free body, held by a mocap hand through a soft weld) and the
UR5 turned away; tracked site ``device_tip``; judged by the same monitor.

Clearance. [HDM20] had 15 um (radial or diametral is not said) between a 10 mm peg and its
hole. :attr:`PegInHole.clearance` is the radial clearance of this simulation: 0.1 mm by
default (0.2 mm diametral), the tightest with which MuJoCo's soft contacts insert a peg here
stably; ``tools/peg_clearance.py`` measures it (lff_sim_bridge README, "Peg in hole").
"""
from __future__ import annotations

import math
from types import MappingProxyType

import mujoco
import numpy as np

from lff_sim_bridge.task import Outcome, Task, register_task
from lff_sim_bridge.assets import model_path

HOLE_AXIS = (0.5, 0.11)
"""The hole's axis, x and y in the world [m] (the scene files' number)."""
HOLE_TOP = 0.13
"""The block's top face, the hole's mouth [m]."""
HOLE_DEPTH = 0.02
"""The hole's depth [m]: its bottom is the floor plate's top face at 0.11."""
PEG_RADIUS = 0.005
"""The peg's radius [m] (soft_wrist.xml)."""
PEG_LENGTH = 0.05
"""The peg's length [m] (soft_wrist.xml; the teaching device's peg is the same): its top is
this far above its tip along the tracked frame's z axis."""
BORE_WEDGES = 32
"""Convex wedges around the bore: the polygon's corners lie 0.5 % of the radius (25 um)
outside the hole's circle."""
BORE_OUTER = 0.06
"""The block's radius around the hole [m]."""
WORKSPACE = (0.05, 0.05, 0.08)
"""Bounds [m] of the tip's offset from the hole's bottom in x, y (either side) and z (above)."""
FLANGE_TO_TIP = 0.19
"""How far the peg's tip hangs below the flange (tool0) with the wrist at rest [m]."""
HOLE_BOTTOM = (HOLE_AXIS[0], HOLE_AXIS[1], HOLE_TOP - HOLE_DEPTH)
"""The centre of the hole's bottom [m]: the tip's goal."""
START_TIP = (0.5, 0.08, 0.15)
"""Where the peg's tip starts [m]: 30 mm to -y of the hole's axis, 20 mm above the block."""
#: UR5 joints at the start (tool0 0.19 m above START_TIP, pointing down as at home), from
#: ArmKinematics.inverse (test_tasks_peg_in_hole.py checks it).
START_JOINTS = MappingProxyType({
    "shoulder_pan_joint": -0.0586083, "shoulder_lift_joint": -1.5275646,
    "elbow_joint": 1.7629034, "wrist_1_joint": -1.8061351, "wrist_2_joint": -1.5707963,
    "wrist_3_joint": -0.0586083})
WRIST_PREFIX = "wrist/"
"""The prefix of soft_wrist.xml's names in the scene (joints wrist/x ..., site wrist/peg_tip)."""
#: The wrist's root frame against tool0, a quaternion (w, x, y, z) (-90 deg about tool0's y):
#: world-aligned (z up) at the start pose.
WRIST_MOUNT_QUAT = (math.sqrt(0.5), 0.0, -math.sqrt(0.5), 0.0)


def add_bore(spec: mujoco.MjSpec, clearance: float, *, wedges: int = BORE_WEDGES) -> None:
    """Build the hole's block around the bore: ``wedges`` convex prisms (meshes) of the world.

    Each wedge spans 2 pi / wedges of the circle from the bore to :data:`BORE_OUTER`, from
    the hole's bottom to its top; its inner face is tangent to the circle of radius
    ``PEG_RADIUS + clearance``.

    Parameters
    ----------
    spec : the scene
    clearance : radial clearance between the peg and the hole [m], > 0
    wedges : how many (>= 8)
    """
    if not (math.isfinite(clearance) and clearance > 0.0):
        raise ValueError(f"clearance: expected a positive radial clearance in m, got {clearance}")
    if wedges < 8:
        raise ValueError(f"wedges: expected at least 8, got {wedges}")
    half = math.pi / wedges
    inner = (PEG_RADIUS + clearance) / math.cos(half)
    outer = BORE_OUTER / math.cos(half)
    bottom = HOLE_TOP - HOLE_DEPTH
    for k in range(wedges):
        corners = []
        for angle in (2 * k * half - half, 2 * k * half + half):
            c, s = math.cos(angle), math.sin(angle)
            corners += [(inner * c, inner * s), (outer * c, outer * s)]
        vertices = [v for x, y in corners for v in (x, y, -HOLE_DEPTH / 2)] + \
                   [v for x, y in corners for v in (x, y, HOLE_DEPTH / 2)]
        mesh = spec.add_mesh()
        mesh.name = f"bore_{k}"
        mesh.uservert = vertices
        geom = spec.worldbody.add_geom()
        geom.name = f"bore_{k}"
        geom.type = mujoco.mjtGeom.mjGEOM_MESH
        geom.meshname = mesh.name
        geom.pos = [HOLE_AXIS[0], HOLE_AXIS[1], bottom + HOLE_DEPTH / 2]
        geom.rgba = [0.45, 0.5, 0.55, 1.0]
        geom.friction = [0.3, 0.005, 0.0001]


def contact_options(spec: mujoco.MjSpec) -> None:
    """Contact settings the tight fit needs (MuJoCo's multi-contact convex collisions, on by
    default, give a flat peg end on a flat face several contacts): an elliptic friction cone and a high impedance ratio (no creep of a
    stuck peg), and contacts stiffer than MuJoCo's default (solref 0.004 s: the peg pressed
    at 10 N sinks about 20 um, a fifth of the clearance)."""
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 10.0
    spec.option.o_solref = [0.004, 1.0]
    spec.option.o_solimp = [0.95, 0.99, 0.0005, 0.5, 2.0]
    spec.option.enableflags |= mujoco.mjtEnableBit.mjENBL_OVERRIDE


class _PegMonitor:
    """The judging both peg tasks share: the tracked tip against the hole's bottom."""

    depth_tolerance = 0.002
    """How far above the hole's bottom [m] the tip may stop and count as inserted."""

    def error(self, model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
        """The tip's x-y-z offset from the hole's bottom [m], shape (3,)."""
        tip = data.site_xpos[model.site(self.tracked_site).id]
        return tip - data.site_xpos[model.site("hole_bottom").id]

    def judge(self, model: mujoco.MjModel, data: mujoco.MjData) -> Outcome | None:
        e = self.error(model, data)
        radial = math.hypot(e[0], e[1])
        error_mm = ", ".join(f"{v * 1e3:+.1f}" for v in e)
        if e[2] <= self.depth_tolerance and radial < PEG_RADIUS + self.clearance:
            return Outcome(success=True, time=float(data.time),
                           note=f"inserted: tip x-y-z error ({error_mm}) mm")
        if abs(e[0]) > WORKSPACE[0] or abs(e[1]) > WORKSPACE[1] or e[2] > WORKSPACE[2]:
            return Outcome(success=False, failure_mode="left_workspace", time=float(data.time),
                           note=f"the tip left the workspace at x-y-z error ({error_mm}) mm")
        if data.time >= self.timeout - 0.5 * model.opt.timestep:
            where = "in the hole" if radial < PEG_RADIUS + self.clearance and \
                e[2] < HOLE_DEPTH else "not over the hole" if radial > PEG_RADIUS else \
                "over the hole"
            return Outcome(success=False, failure_mode="not_inserted", time=float(data.time),
                           note=f"not inserted within {self.timeout:g} s ({where}): tip x-y-z "
                                f"error ({error_mm}) mm")
        return None


@register_task
class PegInHole(_PegMonitor, Task):
    """The UR5 inserting its peg (see the module docstring).

    Parameters
    ----------
    clearance : radial clearance [m]; default :attr:`clearance`
    """

    name = "peg_in_hole"
    robot = "ur5"
    scene = "peg_in_hole.xml"
    controlled_joints = tuple(START_JOINTS)
    initial_position = START_JOINTS
    timeout = 10.0
    timestep = 0.0005
    tracked_site = WRIST_PREFIX + "peg_tip"
    clearance = 0.0001

    def __init__(self, clearance: float | None = None) -> None:
        if clearance is not None:
            self.clearance = float(clearance)

    def edit_scene(self, spec: mujoco.MjSpec) -> None:
        """Attach the wrist, gripper and peg to the flange; build the bore."""
        wrist = mujoco.MjSpec.from_file(str(model_path("soft_wrist.xml")))
        frame = spec.site("tool0")
        body = wrist.body("mount")
        body.quat = list(WRIST_MOUNT_QUAT)
        frame.attach_body(body, WRIST_PREFIX, "")
        add_bore(spec, self.clearance)
        contact_options(spec)

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData,
              rng: np.random.Generator) -> None:
        """Nothing to place: the wrist starts at its springs' rest, the hole is fixed."""

    def update(self, model: mujoco.MjModel, data: mujoco.MjData) -> Outcome | None:
        return self.judge(model, data)


@register_task
class PegInHoleTeach(_PegMonitor, Task):
    """The teaching device at the hole (see the module docstring); the UR5 turned away."""

    name = "peg_in_hole_teach"
    robot = "ur5"
    scene = "peg_in_hole_teach.xml"
    controlled_joints = ("shoulder_pan_joint",)
    initial_position = MappingProxyType({"shoulder_pan_joint": math.pi / 2})
    timeout = 10.0
    timestep = 0.0005
    tracked_site = "device_tip"
    clearance = PegInHole.clearance
    hand_body = "hand"
    """The mocap body the person moves."""

    def edit_scene(self, spec: mujoco.MjSpec) -> None:
        """Build the bore (the device is in the scene file)."""
        add_bore(spec, self.clearance)
        contact_options(spec)

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData,
              rng: np.random.Generator) -> None:
        """The device back in its hand (mj_resetData put the hand at its scene pose)."""
        device = model.body("device")
        adr = model.jnt_qposadr[device.jntadr[0]]
        data.qpos[adr:adr + 3] = model.body("hand").pos
        data.qpos[adr + 3:adr + 7] = [1.0, 0.0, 0.0, 0.0]

    def update(self, model: mujoco.MjModel, data: mujoco.MjData) -> Outcome | None:
        return self.judge(model, data)
