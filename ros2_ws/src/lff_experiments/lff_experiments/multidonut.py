"""``multidonut``: [GB12] Table 2, trials to success of the parameter-space models per player.

Each job is one parameter-space learning session in process
(:func:`lff_learner.inprocess.run_session`, method ``multidonut``: the same session runner,
learner and world as the trial manager's, without DDS): one of the seven models of [GB12]
Sect. 7 (:data:`lff_learner.paramspace.models.MODEL_NAMES`, model 5 with both weightings) is
built from one shipped player's failed attempts at one platform (``bags/<platform>/player_<P>``:
the mini-golf tasks in their MuJoCo Simulation, and the abstract 4-D platform), and draws one
theta per trial until a trial succeeds or the budget is spent. The replication seeds are the
"random restarts" of [GB12]: each job's session seed comes from the job's own seed
(``SeedSequence(S, spawn_key=(i,))``), so every restart draws its own thetas.

The table: one row per platform and player ("S (7)": the player and their attempts, the
successful one included, as [GB12] Table 2 writes them), one column per model, the mean trials
to success over the restarts; a session that spent its budget counts as the budget, and the
``censored`` column lists the models that did so (and in how many restarts). Below each
platform's players, a row of the models' mean rank over that platform's players (1: fewest
trials); at the end the mean rank over every platform and player, and the number of (platform,
player) pairs each model was best at. The figure shows the table as one heat map per platform.

Options: ``platforms``, ``players``, ``models`` (comma-separated), ``golf_trials`` and
``abstract_trials`` (the trial budgets: a golf trial is a MuJoCo shot, 0.1-0.4 s; an abstract
trial is arithmetic, about a millisecond), ``weights`` (models 6 and 7's weighting of the
attempts, ``linear`` by default: [GB12] leaves it open, math.md §6.4), ``bags`` (where the
players' bags are; default the project's ``bags/``). Default: 2 restarts. Job keys are ``<platform>-<player>-<model>-s<seed>``.
"""
from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any, Iterator

import numpy as np

from .experiment import Experiment, ExperimentError, JobResult, Option, Reduction
from .registry import register
from .table import Table

PLATFORMS = ("golf_wavy", "golf_arctan", "golf_wavy_2d", "golf_arctan_2d", "abstract_4d")
PLAYERS = "S,G,M,J,K,D"
#: The models of the table, [GB12] Sect. 7's order (model 5 twice: linear, exponential).
MODELS = ("positive", "fixed", "incremental", "growing", "weighted_linear",
          "weighted_exponential", "last", "variable")


def default_bags() -> Path:
    """The project's shipped bags: ``$LFF_ROOT/bags``, else the source tree's."""
    root = os.environ.get("LFF_ROOT")
    return Path(root) / "bags" if root else Path(__file__).resolve().parents[4] / "bags"


def run_job(params: dict, rng_seed: np.random.SeedSequence) -> dict:
    """One session (module notes).

    Parameters
    ----------
    params : dict
        ``platform``, ``player``, ``model``, ``bag`` (the player's bag), ``seed`` (the restart,
        for the table), ``max_trials`` and ``weights`` (models 6 and 7's weighting).
    rng_seed : numpy.random.SeedSequence
        The job's seed: the session's seed is drawn from it, and the session's draws come
        from that (the learner's streams).

    Returns
    -------
    dict
        ``trials`` (to the first success, or the budget), ``success``, ``attempts`` (the
        player's, the success included), ``seconds`` (the session's CPU time) and
        ``message``.
    """
    from lff_common.bags import read_attempts_bag
    from lff_learner.inprocess import run_session
    from lff_learner.paramspace.models import ModelOptions

    class Quiet:
        def info(self, message: str) -> None:
            pass

        def warning(self, message: str) -> None:
            pass

    start = time.process_time()
    result = run_session(params["platform"], "multidonut", [params["bag"]],
                         seed=int(rng_seed.generate_state(1)[0]),
                         max_trials=params["max_trials"], model=params["model"],
                         model_options=ModelOptions(weights=params["weights"]), log=Quiet())
    if not result.records:
        raise RuntimeError(f"the session did not run: {result.message}")
    return {"trials": len(result.records), "success": bool(result.first_success),
            "attempts": len(read_attempts_bag(params["bag"]).attempts),
            "seconds": time.process_time() - start, "message": result.message}


def _names(text: str, option: str, known: tuple[str, ...] | None = None) -> list[str]:
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names or len(set(names)) != len(names):
        raise ExperimentError(f"option {option!r} must list distinct names, got {text!r}")
    unknown = [n for n in names if known is not None and n not in known]
    if unknown:
        raise ExperimentError(f"option {option!r}: unknown {', '.join(unknown)}; expected some "
                              f"of {', '.join(known)}")
    return names


def make_jobs(options: dict[str, Any], seeds: list[int]) -> Iterator[tuple[str, dict]]:
    """One job per platform, player, model and restart seed."""
    bags = Path(options["bags"]) if options["bags"] else default_bags()
    if options["weights"] not in ("linear", "exponential"):
        raise ExperimentError(f"option 'weights' must be linear or exponential, got "
                              f"{options['weights']!r}")
    for name in ("golf_trials", "abstract_trials"):
        if options[name] < 1:
            raise ExperimentError(f"option {name!r} must be >= 1, got {options[name]}")
    for platform in _names(options["platforms"], "platforms", PLATFORMS):
        budget = options["abstract_trials" if platform == "abstract_4d" else "golf_trials"]
        for player in _names(options["players"], "players"):
            bag = bags / platform / f"player_{player}"
            if not (bag / "metadata.yaml").is_file():
                raise ExperimentError(f"no bag of player {player} at {platform}: {bag} (make "
                                      "them with tools/make_bags.py --tasks players)")
            for model in _names(options["models"], "models", MODELS):
                for seed in seeds:
                    yield (f"{platform}-{player}-{model}-s{seed}",
                           {"platform": platform, "player": player, "model": model,
                            "bag": str(bag.resolve()), "seed": seed, "max_trials": budget,
                            "weights": options["weights"]})


def reduce(results: list[JobResult], options: dict[str, Any]) -> Reduction:
    """Trials to success per platform, player and model (module notes), and the heat maps."""
    cells: dict[tuple[str, str], dict[str, list[dict]]] = {}
    for r in results:
        p = r.job.params
        cells.setdefault((p["platform"], p["player"]), {}).setdefault(p["model"], []).append(
            {**r.result, "budget": p["max_trials"]})
    models = [m for m in MODELS if any(m in c for c in cells.values())]
    rows, ranks, wins = [], {}, {m: 0 for m in models}
    platforms = list(dict.fromkeys(k[0] for k in cells))
    means: dict[str, np.ndarray] = {}
    cut: dict[str, np.ndarray] = {}
    labels: dict[str, list[str]] = {}
    for platform in platforms:
        players = [k[1] for k in cells if k[0] == platform]
        grid = np.full((len(players), len(models)), np.nan)
        cut[platform] = np.zeros(grid.shape, dtype=bool)
        for i, player in enumerate(players):
            runs = cells[(platform, player)]
            grid[i] = [np.mean([r["trials"] for r in runs[m]]) for m in models]
            cut[platform][i] = [any(not r["success"] for r in runs[m]) for m in models]
            censored = [f"{m} {sum(not r['success'] for r in runs[m])}" for m in models
                        if any(not r["success"] for r in runs[m])]
            attempts = next(iter(runs.values()))[0]["attempts"]
            labels.setdefault(platform, []).append(f"{player} ({attempts})")
            rows.append([platform, labels[platform][-1], *grid[i].tolist(),
                         ", ".join(censored)])
            best = grid[i].min()
            for m, value in zip(models, grid[i]):
                wins[m] += bool(value == best)
        rank = np.apply_along_axis(_ranks, 1, grid)
        ranks[platform] = rank
        means[platform] = grid
        rows.append([platform, "mean rank", *rank.mean(axis=0).tolist(), ""])
    overall = np.vstack(list(ranks.values())).mean(axis=0)
    rows.append(["all", "mean rank", *overall.tolist(), ""])
    rows.append(["all", "best at (pairs)", *[wins[m] for m in models], ""])
    table = Table(["platform", "player (attempts)", *models, "censored (model runs)"], rows,
                  float_format=".4g")
    return Reduction(table, _figure(platforms, labels, models, means, cut, overall))


def _ranks(values: np.ndarray) -> np.ndarray:
    """Ranks 1.. of ``values`` (ties share their mean rank)."""
    order = values.argsort(kind="stable")
    ranks = np.empty(values.size)
    ranks[order] = np.arange(1, values.size + 1)
    for value in np.unique(values):
        tied = values == value
        ranks[tied] = ranks[tied].mean()
    return ranks


def _figure(platforms: list[str], labels: dict[str, list[str]], models: list[str],
            means: dict[str, np.ndarray], cut: dict[str, np.ndarray], overall: np.ndarray
            ) -> Any:
    """One heat map per platform; a "+" marks a mean with a session cut at its budget."""
    from matplotlib.figure import Figure  # here: the job workers never need matplotlib

    figure = Figure(figsize=(2.0 + 0.9 * len(models), 1.2 + 2.4 * len(platforms)),
                    layout="constrained")
    axes = figure.subplots(len(platforms), 1, squeeze=False)[:, 0]
    for ax, platform in zip(axes, platforms):
        grid = means[platform]
        image = ax.imshow(np.log10(grid), cmap="viridis_r", aspect="auto")
        for (i, j), value in np.ndenumerate(grid):
            ax.text(j, i, f"{value:.3g}{'+' if cut[platform][i, j] else ''}", ha="center",
                    va="center", fontsize=7,
                    color="white" if np.log10(value) > np.log10(grid).mean() else "black")
        ax.set_yticks(range(len(labels[platform])), labels[platform])
        ax.set_xticks(range(len(models)), [m.replace("_", "\n") for m in models], fontsize=7)
        ax.set_title(f"{platform}: mean trials to success (log colour; +: a restart spent "
                     "its budget)", fontsize=9)
        figure.colorbar(image, ax=ax, label="log10 trials")
    best = models[int(np.argmin(overall))]
    figure.suptitle(f"[GB12] Table 2 here: best mean rank {best} ({overall.min():.2f})",
                    fontsize=10)
    return figure


EXPERIMENT = register(Experiment(
    name="multidonut",
    description="[GB12] Table 2: trials to success of the seven parameter-space models "
                "(MultiDonut, rejection sampling) seeded by each simulated player's failed "
                "attempts, on mini-golf (MuJoCo) and the abstract 4-D platform.",
    job_function=run_job,
    make_jobs=make_jobs,
    reduce=reduce,
    options={
        "platforms": Option(",".join(PLATFORMS), "comma-separated platforms"),
        "players": Option(PLAYERS, "comma-separated shipped players"),
        "models": Option(",".join(MODELS), "comma-separated models"),
        "golf_trials": Option(25, "trial budget of a golf session (a MuJoCo shot a trial)"),
        "abstract_trials": Option(3000, "trial budget of an abstract_4d session"),
        "weights": Option("linear", "the attempts' weighting of models 6 (last) and 7 "
                                    "(variable): linear or exponential"),
        "bags": Option("", "directory of the players' bags (default: the project's bags/)"),
    },
    default_seeds=2,
))
