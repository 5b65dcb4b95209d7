"""Pictures of a learning session: demonstrations and trials in state-velocity space, the way the
seeds show them ([GB12] Fig. 1 and 5): joint angle on the x axis, joint velocity on the y axis, the
failed demonstrations dashed, every trial a line, the success highlighted. ROS-free.
"""
from __future__ import annotations

from os import PathLike
from pathlib import Path
from typing import Any, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .demos import load_trajectory  # noqa: E402
from .session import TrialRecord  # noqa: E402


def state_velocity(positions: np.ndarray, stamps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(T-1, D) states and single-step velocities [rad/s] of a trajectory ([GB11] Sect. IV)."""
    return positions[:-1], np.diff(positions, axis=0) / np.diff(stamps)[:, None]


def plot_session(demo_bags: Sequence[str | PathLike[str]], trials: Sequence[TrialRecord],
                 path: str | PathLike[str], *, title: str = "") -> Path:
    """Write a PNG of the demonstrations and trials of a session.

    Parameters
    ----------
    demo_bags : the demonstration bags (their DemoInfo names the joints)
    trials : the session's trials, in order (their bags hold the trajectories)
    path : the PNG to write
    title : a heading, e.g. "flipup, dmm"

    Returns
    -------
    the path written

    Raises
    ------
    BagError, ValueError
        a bag cannot be read
    """
    loaded = [load_trajectory(b) for b in demo_bags]
    joints = loaded[0][1]
    # each bag read and differenced once, for every joint's axis
    demo_curves = [(demo, state_velocity(demo.positions, demo.stamps)) for demo, _ in loaded]
    trial_curves = []
    for record in trials:
        trial, _ = load_trajectory(record.bag_path, joints)
        trial_curves.append((record, state_velocity(trial.positions, trial.stamps)))
    n = len(joints)
    fig, axes = plt.subplots(1, n, figsize=(6.4 * min(n, 3), 4.8), squeeze=False)
    cmap = plt.get_cmap("viridis")
    failures = sum(not r.success for r in trials)
    for j, ax in enumerate(axes[0]):
        for demo, (x, v) in demo_curves:
            label = f"demonstration: {demo.failure_mode or ('success' if demo.success else 'failure')}"
            ax.plot(x[:, j], v[:, j], "--", lw=1.8, label=label if j == 0 else None)
        for k, (record, (x, v)) in enumerate(trial_curves):
            if record.success:
                ax.plot(x[:, j], v[:, j], color="tab:green", lw=3.0, zorder=5,
                        label=f"trial {record.trial_id}: success" if j == 0 else None)
            else:
                ax.plot(x[:, j], v[:, j], color=cmap(k / max(len(trials) - 1, 1)), lw=1.0,
                        alpha=0.8, label=(f"{failures} failed trial(s), first dark, last light"
                                          if j == 0 and k == 0 else None))
        ax.set_xlabel(f"{joints[j]} angle [rad]")
        ax.set_ylabel(f"{joints[j]} velocity [rad/s]")
        ax.grid(alpha=0.3)
    axes[0][0].legend(loc="best", fontsize=8)
    return save_session_figure(fig, path, trials, title)


def save_session_figure(fig: Any, path: str | PathLike[str], trials: Sequence[TrialRecord],
                        title: str) -> Path:
    """Title a session's figure with its outcome and write it as a PNG at ``path``."""
    outcome = next((f"success at trial {r.trial_id}" for r in trials if r.success),
                   f"no success in {len(trials)} trials")
    fig.suptitle(f"{title}: {outcome}" if title else outcome)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
