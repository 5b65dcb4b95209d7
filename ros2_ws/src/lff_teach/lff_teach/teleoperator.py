"""Scripted teleoperators of the Baxter grasp, in place of [XLZ19]'s VR operators.

A person with a VR controller steers the gripper to where they think a stable grasp is and
closes it; they aim a little off, their hand wavers, and some grasps fail. A scripted operator
does the same through the 4-D action of :mod:`lff_sim_bridge.grasping`, from the 9-D state:

1. *approach*: the wrist to a pre-grasp point :data:`PREGRASP_HEIGHT` above the grasp point
   the operator aims at, fingers opening;
2. *descend* to that grasp point;
3. *close*: fingers closing, the wrist held, until the grasp has closed (the episode ends).

Each phase's wrist action is a saturated proportional pull ``clip(gain (p* - p) / WRIST_SPEED)``
plus the operator's tremor (an Ornstein-Uhlenbeck process per axis). What a demonstration
aims at is drawn once from its seed (:class:`OperatorStyle`): the grasp point's offset from the
object's axis (normal in x and y, ``sigma_xy``) and height (``sigma_z``), the gain (how briskly
they move) and the tremor. The failures come from the physics alone: a grasp too high slips off
the top, one too low touches the table, one off to the side knocks the object over or closes
on an edge.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lff_common import validation
from lff_sim_bridge.grasping import WRIST_SPEED
from lff_sim_bridge.tasks.grasp import TARGET_XY

GRASP_HEIGHT = {"cuboid": 0.91, "mug": 0.905}
"""[m] the wrist's height for a grasp whose pads close 40-45 mm below the object's top (the
fingers' ends then 5 cm above the table)."""
PREGRASP_HEIGHT = 0.08
"""[m] above the grasp point, where the descent starts."""
REACHED = 0.012
"""[m] a phase's target counts as reached within this distance."""


@dataclass(frozen=True)
class OperatorStyle:
    """How one operator's demonstrations vary (each demonstration draws its own from a seed).

    Attributes
    ----------
    sigma_xy : [m] standard deviation of the aimed grasp point across the object's axis
    sigma_z : [m] ... and of its height
    gain : [1/s] proportional gain of the wrist's pull, drawn in [gain_low, gain_high]
    tremor : RMS of the tremor added to each wrist action (normalised units)
    tremor_time : [s] correlation time of the tremor
    """

    sigma_xy: float = 0.012
    sigma_z: float = 0.02
    gain_low: float = 1.5
    gain_high: float = 3.0
    tremor: float = 0.15
    tremor_time: float = 0.3

    def __post_init__(self) -> None:
        for name in ("sigma_xy", "sigma_z", "tremor"):
            validation.positive(getattr(self, name), name, allow_zero=True)
        for name in ("gain_low", "gain_high", "tremor_time"):
            validation.positive(getattr(self, name), name)
        if self.gain_low > self.gain_high:
            raise ValueError(f"gain_low must be <= gain_high, got {self.gain_low} and "
                             f"{self.gain_high}")


STYLES = {"cuboid": OperatorStyle(sigma_xy=0.018, sigma_z=0.028),
          "mug": OperatorStyle(sigma_xy=0.012, sigma_z=0.024)}
"""The operators of each object (the spread that gives about [XLZ19]'s success rates)."""


@dataclass(frozen=True)
class GraspPlan:
    """What one demonstration aims at: the grasp point [m] (3,), the gain [1/s], its seed."""

    grasp_point: np.ndarray
    gain: float
    seed: int

    def describe(self) -> str:
        x, y, z = self.grasp_point
        return (f"scripted operator, seed {self.seed}: grasp at ({x:.3f}, {y:.3f}, {z:.3f}) m, "
                f"gain {self.gain:.2f} /s")


class Teleoperator:
    """A policy ``(state, step) -> action`` aiming at one :class:`GraspPlan`.

    Parameters
    ----------
    object : ``"cuboid"`` or ``"mug"``
    seed : this demonstration's seed (the plan and the tremor)
    style : the operator's variability (default: :data:`STYLES` of the object)
    decision_period : [s] between two actions (the tremor's time step)
    """

    def __init__(self, object: str, seed: int, style: OperatorStyle | None = None,
                 decision_period: float = 0.1) -> None:
        if object not in GRASP_HEIGHT:
            raise ValueError(f"object: no operator for {object!r}; expected one of "
                             f"{', '.join(GRASP_HEIGHT)}")
        style = style or STYLES[object]
        rng = validation.random_state(seed)
        offset = rng.normal(0.0, [style.sigma_xy, style.sigma_xy, style.sigma_z])
        point = np.array([*TARGET_XY, GRASP_HEIGHT[object]]) + offset
        self.plan = GraspPlan(point, float(rng.uniform(style.gain_low, style.gain_high)),
                              int(seed))
        self._rng = rng
        self._decay = float(np.exp(-decision_period / style.tremor_time))
        self._tremor_scale = style.tremor * float(np.sqrt(1.0 - self._decay ** 2))
        self._tremor = rng.normal(0.0, style.tremor, 3)
        self.phase = "approach"

    def __call__(self, state: np.ndarray, step: int) -> np.ndarray:
        wrist = np.asarray(state[:3])
        grasp = self.plan.grasp_point
        pregrasp = grasp + [0.0, 0.0, PREGRASP_HEIGHT]
        if self.phase == "approach" and np.linalg.norm(pregrasp - wrist) < REACHED:
            self.phase = "descend"
        if self.phase == "descend" and np.linalg.norm(grasp - wrist) < REACHED:
            self.phase = "close"
        target = {"approach": pregrasp, "descend": grasp, "close": wrist}[self.phase]
        self._tremor = self._decay * self._tremor + self._tremor_scale * self._rng.normal(size=3)
        pull = self.plan.gain * (target - wrist) / WRIST_SPEED
        wrist_action = np.clip(pull + self._tremor * (self.phase != "close"), -1.0, 1.0)
        fingers = -1.0 if self.phase == "close" else 1.0
        return np.array([*wrist_action, fingers])
