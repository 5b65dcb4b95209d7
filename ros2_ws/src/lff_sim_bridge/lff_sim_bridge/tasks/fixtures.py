"""The fixed geometry of a task scene, read back from the compiled model.

Scenes build their furniture (benches, walls, baskets) from box geoms of the world body; the
monitors read heights and regions from those geoms, so the scene file stays the one place that
holds the numbers.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import mujoco
import numpy as np


def _box(model: mujoco.MjModel, name: str) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper corners [m] of a box geom of the world body, shape (3,) each."""
    geom = model.geom(name)
    if geom.type != mujoco.mjtGeom.mjGEOM_BOX or geom.bodyid != 0:
        raise ValueError(f"{name}: expected a box geom of the world body (a fixture)")
    return geom.pos - geom.size, geom.pos + geom.size


def box_top(model: mujoco.MjModel, name: str) -> float:
    """The height of the top face of the fixture box geom ``name`` [m]."""
    return float(_box(model, name)[1][2])


@dataclass(frozen=True)
class Box:
    """An axis-aligned box: ``lower`` and ``upper`` corners [m], shape (3,) each."""

    lower: np.ndarray
    upper: np.ndarray

    @classmethod
    def inside(cls, model: mujoco.MjModel, walls: Sequence[str], floor: str) -> "Box":
        """The space a container of fixture box geoms encloses (a basket's inside).

        Parameters
        ----------
        model : the compiled scene
        walls : geoms bounding the space horizontally: their inner faces are its sides, the
            lowest of their tops (a basket's rim) is its top
        floor : the geom under it: its top face is the space's bottom
        """
        low, high = _box(model, floor)
        centre = 0.5 * (low + high)
        lower = np.array([-np.inf, -np.inf, high[2]])
        upper = np.array([np.inf, np.inf, np.inf])
        for name in walls:
            wall_low, wall_high = _box(model, name)
            axis = int(np.argmin(wall_high - wall_low))   # the wall's thin direction
            if wall_high[axis] <= centre[axis]:
                lower[axis] = max(lower[axis], wall_high[axis])
            else:
                upper[axis] = min(upper[axis], wall_low[axis])
            upper[2] = min(upper[2], wall_high[2])
        if not np.all(np.isfinite(lower) & np.isfinite(upper)):
            raise ValueError(f"walls: {', '.join(walls)} do not enclose a space on all sides")
        return cls(lower=lower, upper=upper)

    def contains(self, point: np.ndarray) -> bool:
        """Whether ``point`` [m], shape (3,), lies inside."""
        return self.above(point) and self.lower[2] <= point[2] <= self.upper[2]

    def above(self, point: np.ndarray) -> bool:
        """Whether ``point`` [m], shape (3,), lies over the box's footprint (any height)."""
        lower, upper = self.lower, self.upper
        return bool(lower[0] <= point[0] <= upper[0] and lower[1] <= point[1] <= upper[1])
