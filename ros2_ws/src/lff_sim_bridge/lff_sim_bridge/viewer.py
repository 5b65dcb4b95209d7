"""MuJoCo's interactive viewer on a running Simulation (needs a display).

The viewer shares the Simulation's model and data: it draws whatever the Simulation stepped last,
and a mouse drag (double-click a link, then Ctrl + right-drag) applies a perturbation force to
the link, which is how a person guides the teach joints by hand. The caller keeps stepping the
Simulation and calls :meth:`SimulationViewer.sync` after each step (or at display rate).
"""
from __future__ import annotations

import mujoco
import mujoco.viewer

from .sim import Simulation


class SimulationViewer:
    """A passive MuJoCo viewer window on ``sim``.

    Parameters
    ----------
    sim : the Simulation to show
    """

    def __init__(self, sim: Simulation) -> None:
        self._handle = mujoco.viewer.launch_passive(sim.model, sim.data)

    def sync(self) -> bool:
        """Show the current state and pass the user's perturbation on to the data.

        Returns
        -------
        bool
            False once the user has closed the window (nothing is synced then).
        """
        if not self._handle.is_running():
            return False
        self._handle.sync()
        return True

    def close(self) -> None:
        """Close the window."""
        self._handle.close()
