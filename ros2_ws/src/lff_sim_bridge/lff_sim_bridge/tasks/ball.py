"""What the two ball-throwing monitors share: following a free ball through its flight.

:class:`BallTracker` watches a free-joint ball once per control period: the first contact it
makes with anything but its launcher (where a throw is judged, [GB12] Sect. 4.3), the first time
it comes down through a given height (where it crosses a basket's rim), and how long it has
been nearly still.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import mujoco
import numpy as np

from ..task import Outcome
from .fixtures import Box

REST_SPEED = 0.05
"""A ball slower than this is "nearly still" [m/s]."""
MOVING_SPEED = 0.3
"""A ball faster than this has been set in motion [m/s]."""
SETTLE_TIME = 0.2
"""How long a ball must lie nearly still to have come to rest [s]."""


@dataclass(frozen=True)
class Touch:
    """A ball's contact: the geom it touched and the ball's centre then [m], shape (3,)."""

    geom: str
    position: np.ndarray


class BallTracker:
    """Follows the free ball ``ball`` (a body with a free joint and one geom) through one trial.

    Parameters
    ----------
    model : the compiled scene
    ball : the ball's body name
    launcher : bodies whose geoms do not count as the ball's first contact (the hand or
        catapult that throws it), plus any geom names listed
    heights : heights [m] at which to record the ball's first descent (:meth:`descent`)
    """

    def __init__(self, model: mujoco.MjModel, ball: str, launcher: Sequence[str] = (),
                 heights: Sequence[float] = ()) -> None:
        body = model.body(ball)
        self.body = body.id
        self.dof = int(model.jnt_dofadr[body.jntadr[0]])
        self.geom = int(body.geomadr[0])
        # counts[g]: whether touching geom g is the ball's first contact
        self._counts = np.ones(model.ngeom, dtype=bool)
        self._counts[self.geom] = False
        for name in launcher:
            if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name) >= 0:
                launcher_body = model.body(name)
                first = int(launcher_body.geomadr[0])
                self._counts[first:first + int(launcher_body.geomnum[0])] = False
            else:
                self._counts[model.geom(name).id] = False
        self._model = model
        self.first_touch: Touch | None = None
        self.moved = False
        self._still_since: float | None = None
        self._heights = tuple(float(h) for h in heights)
        self._descents: dict[float, np.ndarray] = {}
        self._previous_z: float | None = None

    def position(self, data: mujoco.MjData) -> np.ndarray:
        """The ball's centre [m], shape (3,) (a copy)."""
        return data.xpos[self.body].copy()

    def update(self, data: mujoco.MjData) -> None:
        """Take in the state after one control period."""
        time = float(data.time)
        position = data.xpos[self.body]
        speed = math.hypot(*data.qvel[self.dof:self.dof + 3])
        self.moved = self.moved or speed > MOVING_SPEED
        if self.first_touch is None and data.ncon:
            pairs = data.contact.geom                       # (ncon, 2) geom ids
            others = pairs[(pairs == self.geom).any(axis=1)].sum(axis=1) - self.geom
            touched = others[self._counts[others]]
            if touched.size:
                self.first_touch = Touch(geom=self._model.geom(int(touched[0])).name,
                                         position=position.copy())
        if self._previous_z is not None:
            for height in self._heights:
                if height not in self._descents and self._previous_z > height >= position[2]:
                    self._descents[height] = position.copy()
        self._previous_z = float(position[2])
        if speed >= REST_SPEED:
            self._still_since = None
        elif self._still_since is None:
            self._still_since = time

    def descent(self, height: float) -> np.ndarray | None:
        """Where the ball first came down through ``height`` [m] (one of the heights watched),
        shape (3,); None while it has not."""
        return self._descents.get(float(height))

    def resting(self, data: mujoco.MjData) -> bool:
        """Whether the ball, once set in motion, has come to rest (nearly still for
        :data:`SETTLE_TIME`)."""
        return (self.moved and self._still_since is not None
                and float(data.time) - self._still_since >= SETTLE_TIME - 1e-9)

    def update_towards(self, data: mujoco.MjData, basket: Box) -> Outcome | None:
        """:meth:`update`, then the success once the ball has come to rest inside ``basket``
        (the region between a basket's walls); None otherwise."""
        self.update(data)
        if self.resting(data) and basket.contains(self.position(data)):
            return Outcome(success=True, reward=1.0, time=float(data.time),
                           note="the ball came to rest in the basket")
        return None
