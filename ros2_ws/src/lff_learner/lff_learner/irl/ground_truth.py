"""The evaluation reward of [XLZ19] Eq. 15 (math.md §9), never shown to a learner.

    r(s) = 0.02   s in Omega_G      (the convex hull of the successful demonstrations' last
                                     frames, S_G)
           0.01   s in Omega_D\\G   (the convex hull of their other frames)
          -0.01   otherwise

The 9-D grasp state varies in fewer dimensions than nine (the gripper keeps its orientation, so
the pads move with the wrist and the two finger joints): a hull in 9-D would be flat. Each
hull is taken in the affine subspace its points span (the principal directions whose spread
exceeds :data:`SPAN_TOL`); a state is inside when it lies within :data:`OFF_TOL` of that
subspace and inside the hull there (qhull's facets, tolerance :data:`FACET_TOL`).
"""
from __future__ import annotations

from typing import Sequence

import numpy as np
from scipy.spatial import ConvexHull

SUCCESS_REWARD, DEMO_REWARD, OTHER_REWARD = 0.02, 0.01, -0.01
SPAN_TOL = 1e-3
"""[m] principal directions with a smaller standard deviation are not spanned."""
OFF_TOL = 3e-3
"""[m] a state this far from a hull's subspace is outside it."""
FACET_TOL = 1e-3
"""[m] how far outside a facet still counts as inside (rounding)."""


class Hull:
    """The convex hull of points (N, d) in the affine subspace they span."""

    def __init__(self, points: np.ndarray) -> None:
        points = np.asarray(points, dtype=float)
        self.mean = points.mean(axis=0)
        centred = points - self.mean
        _, sv, vt = np.linalg.svd(centred, full_matrices=False)
        spread = sv / np.sqrt(max(len(points) - 1, 1))
        rank = int(np.sum(spread > SPAN_TOL))
        if rank == 0 or len(points) <= rank:
            raise ValueError(f"points: {len(points)} points spanning {rank} dimensions make "
                             "no hull")
        self.basis = vt[:rank]
        self._hull = ConvexHull(centred @ self.basis.T)

    def contains(self, states: np.ndarray) -> np.ndarray:
        """(N,) bool: which of ``states`` (N, d) lie inside."""
        centred = np.atleast_2d(states) - self.mean
        local = centred @ self.basis.T
        off = np.linalg.norm(centred - local @ self.basis, axis=1)
        eq = self._hull.equations
        inside = np.all(local @ eq[:, :-1].T + eq[:, -1] <= FACET_TOL, axis=1)
        return inside & (off <= OFF_TOL)


class HullReward:
    """Eq. 15 from the successful demonstrations (each a (T + 1, 9) state array)."""

    span = SUCCESS_REWARD - OTHER_REWARD

    def __init__(self, successes: Sequence[np.ndarray]) -> None:
        if not successes:
            raise ValueError("successes: Eq. 15 needs successful demonstrations")
        self.final = Hull(np.array([s[-1] for s in successes]))
        self.rest = Hull(np.concatenate([s[:-1] for s in successes]))

    def __call__(self, states: np.ndarray) -> np.ndarray:
        """(N,) rewards of ``states`` (N, 9)."""
        states = np.atleast_2d(states)
        reward = np.full(len(states), OTHER_REWARD)
        reward[self.rest.contains(states)] = DEMO_REWARD
        reward[self.final.contains(states)] = SUCCESS_REWARD
        return reward
