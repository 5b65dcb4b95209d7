"""A parameter-space session's picture, as [GB12] Fig. 10 draws its models: the person's attempts
(red, their success a red star) and the robot's trials (blue, first dark to last light; the
success a green star), in every pair of parameters. ROS-free.
"""
from __future__ import annotations

from itertools import combinations
from os import PathLike
from pathlib import Path
from typing import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from lff_sim_bridge.parameter_task import ParameterSpace  # noqa: E402

from ..plotting import save_session_figure  # noqa: E402
from ..session import TrialRecord  # noqa: E402
from .attempts import read_attempts  # noqa: E402


def plot_parameter_session(attempt_bags: Sequence[str | PathLike[str]], task: str,
                           space: ParameterSpace, trials: Sequence[TrialRecord],
                           path: str | PathLike[str], *, title: str = "") -> Path:
    """Write a PNG of a parameter-space session (module notes).

    Parameters
    ----------
    attempt_bags : the players' bags the model was built from
    task, space : the task and its parameter space (the plot's axes span its box)
    trials : the session's trials, in order (their ``parameters``)
    path : the PNG to write
    title : a heading, e.g. "golf_wavy, multidonut last"

    Raises
    ------
    BagError, ValueError
        a bag cannot be read, or it is of another task
    """
    attempts = read_attempts(attempt_bags, task, space)
    theta = np.array([r.parameters for r in trials if r.parameters]).reshape(-1, space.dimension)
    won = [r for r in trials if r.success and r.parameters]
    pairs = list(combinations(range(space.dimension), 2))
    columns = min(len(pairs), 3)
    rows = -(-len(pairs) // columns)
    fig, axes = plt.subplots(rows, columns, figsize=(4.2 * columns, 3.8 * rows), squeeze=False)
    shade = plt.get_cmap("Blues")(np.linspace(0.95, 0.35, max(len(theta), 1)))
    for ax, (i, j) in zip(axes.ravel(), pairs):
        ax.scatter(theta[:, i], theta[:, j], s=14, c=shade[:len(theta)],
                   label=f"robot trials ({len(theta)})")
        ax.scatter(attempts.failures[:, i], attempts.failures[:, j], s=22, c="tab:red",
                   marker="o", edgecolors="k", linewidths=0.4,
                   label=f"person's failed attempts ({len(attempts.failures)})")
        ax.plot(attempts.failures[:, i], attempts.failures[:, j], color="tab:red", lw=0.6,
                alpha=0.5)
        if len(attempts.successes):
            ax.scatter(attempts.successes[:, i], attempts.successes[:, j], s=140, c="tab:red",
                       marker="*", edgecolors="k", label="person's success")
        for record in won:
            ax.scatter([record.parameters[i]], [record.parameters[j]], s=220, c="tab:green",
                       marker="*", edgecolors="k", zorder=5,
                       label=f"trial {record.trial_id}: success")
        unit = [f" [{space.units[k]}]" if space.units[k] else "" for k in (i, j)]
        ax.set_xlabel(space.names[i] + unit[0])
        ax.set_ylabel(space.names[j] + unit[1])
        ax.set_xlim(space.lower[i], space.upper[i])
        ax.set_ylim(space.lower[j], space.upper[j])
        ax.grid(alpha=0.3)
    for ax in axes.ravel()[len(pairs):]:
        ax.axis("off")
    axes[0][0].legend(loc="best", fontsize=7)
    return save_session_figure(fig, path, trials, title)
