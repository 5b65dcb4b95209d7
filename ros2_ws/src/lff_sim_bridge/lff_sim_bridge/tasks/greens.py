"""The mini-golf greens ([GB12] Sect. 7, Fig. 9): height fields with a hole, as functions.

[GB12] names two fields, "wavy" and "arctan", and shows them only in a figure; their shapes here
are this project's construction from the names (docs/tasks.md shows them):

- **wavy**: an egg-crate of bumps and dips, ``h = A sin(2 pi x / Lx) sin(2 pi y / Ly)``,
  A = 12 mm, Lx = 1.4 m, Ly = 1.2 m: a ball rolling towards the hole crosses two or three
  bumps and is turned aside by each;
- **arctan**: a tier, ``h = B (2 / pi) arctan((x - x_t - k y) / w)``, B = 40 mm, x_t = 2 m,
  k = 0.35, w = 0.2 m: the green steps up 80 mm between the ball and the hole along a slanted
  edge, so a ball must be struck hard enough to climb it (too soft rolls back down) and is
  deflected sideways on the way up.

Both rise at most 6.3 % (wavy) and 13 % (on the arctan's edge), gentle enough that a ball at
rest stays put on the wavy green and wherever a ball may be placed (the green's rolling
resistance holds it below 7 %, :data:`lff_sim_bridge.tasks.golf.ROLLING_RESISTANCE`). The
green is 4 x 2 m (x from 0 to 4 m, y from -1 to 1 m); the hole, 108 mm across (a real golf
hole) and 100 mm deep, is at (2.8, 0.15) m on both, 1.6 to 2.5 m from where the ball may lie. Heights are relative to the green's level
:data:`GREEN_LEVEL` above the floor; off the green the ball falls onto the floor.

The scene's height field (``models/golf.xml``, asset ``green``) is sampled on a 1 cm grid
(401 x 201 points): :func:`fill_hfield` writes it from the function when the task is set up.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import mujoco
import numpy as np

GREEN_LENGTH, GREEN_WIDTH = 4.0, 2.0
"""The green's extent [m]: x in [0, 4], y in [-1, 1]."""
GREEN_LEVEL = 0.15
"""Height of the green's zero level above the floor [m]."""
HOLE = np.array([2.8, 0.15])
"""The hole's centre (x, y) [m]."""
HOLE_RADIUS = 0.054
"""[m]: a 108 mm golf hole."""
HOLE_DEPTH = 0.1
"""[m]"""
FIELD_BOTTOM = -0.12
"""Lowest height the height field can hold, below the hole's bottom [m]."""
FIELD_RANGE = 0.24
"""Height span of the height field [m] (the scene's hfield elevation): heights in
[FIELD_BOTTOM, FIELD_BOTTOM + FIELD_RANGE]."""


@dataclass(frozen=True)
class Green:
    """One green: its name and its surface height.

    Attributes
    ----------
    name : "wavy" or "arctan"
    surface : height [m] relative to :data:`GREEN_LEVEL` at points (x, y) [m], arrays of any
        (broadcast) shape; the hole is not part of it
    formula : the surface as text, for documentation
    """

    name: str
    surface: Callable[[np.ndarray, np.ndarray], np.ndarray]
    formula: str

    def height(self, x: np.ndarray | float, y: np.ndarray | float) -> np.ndarray:
        """The green's height [m] relative to its level, the hole included."""
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        inside = np.hypot(x - HOLE[0], y - HOLE[1]) < HOLE_RADIUS
        return np.where(inside, self.surface(HOLE[0], HOLE[1]) - HOLE_DEPTH,
                        self.surface(x, y))

    def world_height(self, x: float, y: float) -> float:
        """The surface's height above the floor at (x, y) [m], the hole left out."""
        return GREEN_LEVEL + float(self.surface(float(x), float(y)))


def _wavy(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return 0.012 * np.sin(2.0 * np.pi * np.asarray(x) / 1.4) * np.sin(
        2.0 * np.pi * np.asarray(y) / 1.2)


def _arctan(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return 0.04 * (2.0 / np.pi) * np.arctan((np.asarray(x) - 2.0 - 0.35 * np.asarray(y)) / 0.2)


GREENS = {
    "wavy": Green("wavy", _wavy, "h = 0.012 sin(2 pi x / 1.4) sin(2 pi y / 1.2)"),
    "arctan": Green("arctan", _arctan, "h = 0.04 (2 / pi) arctan((x - 2 - 0.35 y) / 0.2)"),
}
"""The two greens by name."""


def fill_hfield(model: mujoco.MjModel, green: Green, hfield: str = "green") -> None:
    """Write ``green``'s heights into the scene's height field ``hfield``.

    The height field spans the green (its geom centred on it, :data:`FIELD_BOTTOM` at the geom's
    height above :data:`GREEN_LEVEL`); MuJoCo stores heights as fractions of the elevation
    ``FIELD_RANGE``, row by row from -y to +y, each row from -x to +x.

    Raises
    ------
    ValueError
        The scene's height field does not have the green's size and range, or the green leaves
        the range.
    """
    field = model.hfield(hfield)
    rows, cols = int(field.nrow[0]), int(field.ncol[0])
    size = field.size
    if not np.allclose(size[:3], [GREEN_LENGTH / 2, GREEN_WIDTH / 2, FIELD_RANGE]):
        raise ValueError(f"{hfield}: expected size {GREEN_LENGTH / 2:g} {GREEN_WIDTH / 2:g} "
                         f"{FIELD_RANGE:g}, got {' '.join(f'{s:g}' for s in size[:3])}")
    x, y = np.meshgrid(np.linspace(0.0, GREEN_LENGTH, cols),
                       np.linspace(-GREEN_WIDTH / 2, GREEN_WIDTH / 2, rows))
    fraction = (green.height(x, y) - FIELD_BOTTOM) / FIELD_RANGE
    if fraction.min() < 0.0 or fraction.max() > 1.0:
        raise ValueError(f"{green.name}: heights leave [{FIELD_BOTTOM:g}, "
                         f"{FIELD_BOTTOM + FIELD_RANGE:g}] m")
    start = int(model.hfield_adr[field.id])
    model.hfield_data[start:start + rows * cols] = fraction.ravel()


def max_slope(green: Green, region: tuple[float, float, float, float] | None = None,
              step: float = 0.01) -> float:
    """The steepest gradient of ``green``'s surface (rise over run) on a ``step`` grid of
    ``region`` (x0, x1, y0, y1) [m] (default: the whole green)."""
    x0, x1, y0, y1 = region or (0.0, GREEN_LENGTH, -GREEN_WIDTH / 2, GREEN_WIDTH / 2)
    x, y = np.meshgrid(np.arange(x0, x1 + step / 2, step), np.arange(y0, y1 + step / 2, step))
    h = green.surface(x, y)
    gy, gx = np.gradient(h, step)
    return float(math.sqrt(float(np.max(gx**2 + gy**2))))
