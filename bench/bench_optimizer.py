#!/usr/bin/env python3
"""[MRM13] Tables I-III on a NAO DMM: BFGS against gradient ascent, Start Check, Multi-way search.

Usage (from the repository root, after ``source env.sh``)::

    python bench/bench_optimizer.py             # K = 4, state -2 rad (docs/optimizer_study.md)
    python bench/bench_optimizer.py --components 2 --state -1.0
    python bench/bench_optimizer.py --plot docs/images/optimizer_study.png

The DMM: the learner's fit (its node parameters, seed 0) of all 34 shipped NAO throws
(bags/nao_basket, [MRM13]'s group 1) with K fixed to ``--components`` (4: [MRM13] Table III's
S = K = 4), conditioned at RShoulderPitch = ``--state`` [rad] (-2: the throw's start, where a
trial's first step and so the Multi-way search run). Every search is
:meth:`lff_learner.policy.DonutPolicy.maximize` with the options a column names, from the same
starts; its maxima, the minimum between them and the global maximum come from a dense grid of
log P_DMM. Printed: the three tables in [MRM13]'s shape with this model's numbers, each followed
by [MRM13]'s as printed. x is the velocity [rad/s], f = P_DMM(x | state) [s/rad]; grad f and
grad log f are at the start x0.

Row meanings: "Convergence" is Yes when the search stopped by its tolerance (not the 250
iteration cap) within 0.01 nats of the maximum of the basin it ended in (a search that stays
at a minimum does not converge); "Local/Global" names that basin ("-" when not converged);
"Iterations" are the optimiser's (for Start Check: of the winning start, with the starts it
added in brackets). Table II's "BFGS on f" columns run the same BFGS on the density itself
instead of its logarithm, the objective [MRM13] writes.
"""
from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

import numpy as np
from numba import njit

from lff_learner.inprocess import learner_config
from lff_learner.kernels import dmm_log_density_and_grad
from lff_learner.model import LearnedModel
from lff_learner.optimize import bfgs_maximize
from lff_learner.policy import BFGS_METRIC_SCALE, DonutPolicy, DonutSearch
from lff_learner.server import fit_from_bags

BAGS = Path(__file__).resolve().parents[1] / "bags" / "nao_basket"
#: Half-width of the grid of log P_DMM around the components' centres [conditional std]; its step.
GRID_REACH, GRID_STEP = 10.0, 1e-4
#: A search "converged" when it ends within this of its basin's maximum [nats].
AT_MAXIMUM = 0.01
#: Maxima this close to the highest are global too [nats].
TIE = 1e-6
#: Table I's starts: the global maximum shifted by these many conditional standard deviations.
TABLE1_OFFSETS = (-0.5, 0.1, 0.5)
#: Where Table II starts in the far tail: the local maximum plus this many standard deviations.
TAIL_OFFSET = 6.0
PLAIN = {"multiway": "never", "start_check": False}

# [MRM13]'s tables as printed: columns of (method, convergence, local/global, iterations, x0,
# grad f(x0), x_max, f(x_max)).
PAPER = {
    "I": [("BFGS", "Yes", "", "4", "-0.02", "", "-0.0029", "114.23"),
          ("Grad. Asc.", "No", "", "250", "-0.02", "", "-0.0029", "114.23"),
          ("BFGS", "Yes", "", "2", "0", "", "-0.0029", "114.23"),
          ("Grad. Asc.", "Yes", "", "194", "0", "", "-0.0029", "114.23"),
          ("BFGS", "Yes", "", "5", "0.02", "", "-0.0029", "114.23"),
          ("Grad. Asc.", "No", "", "250", "0.02", "", "-0.0029", "114.23")],
    "II": [("BFGS", "No", "-", "1", "-0.25", "0", "-0.25", "0"),
           ("BFGS + SC", "Yes", "G", "4 (8)", "-0.031", "1.25", "-0.0029", "114.23"),
           ("BFGS", "Yes", "L", "2", "-0.063", "-2.48E-19", "-0.053", "-1.47E-17"),
           ("BFGS + SC", "Yes", "G", "5 (3)", "-0.034", "0.027", "-0.0029", "114.23"),
           ("BFGS", "Yes", "L", "5", "-0.114", "0", "-0.10", "-1.73E-84"),
           ("BFGS + SC", "Yes", "G", "3 (5)", "0.006", "-197.3", "-0.0029", "114.23")],
    "III": [("BFGS", "No", "-", "1", "-0.07", "0", "-0.07", "0"),
            ("BFGS", "Yes", "G", "5", "-0.038", "7.29E-6", "-0.0029", "114.23"),
            ("MW 1", "Yes", "L", "2", "-0.063", "-2.48E-19", "-0.053", "-1.47E-17"),
            ("MW 2", "Yes", "G", "3", "-0.0062", "2597.8", "-0.0029", "114.23"),
            ("MW 3", "Yes", "G", "2", "-0.001", "-2026.36", "-0.0029", "114.23"),
            ("MW 4", "Yes", "G", "5", "0.024", "0.24", "-0.0029", "114.23")],
}
ROWS = ("Method", "Convergence", "Local/Global", "Iterations", "x0 [rad/s]", "grad f(x0)",
        "grad log f(x0)", "x_max [rad/s]", "f(x_max) [s/rad]", "log f(x_max)")
PAPER_ROWS = ("Method", "Convergence", "Local/Global", "Iterations", "x0", "grad f(x0)", "x_max",
              "f(x_max)")


@dataclasses.dataclass(frozen=True)
class Landscape:
    """The DMM at the state on a dense grid, standardised velocity units.

    Attributes
    ----------
    maxima, minima : positions of the grid's local maxima and minima (sorted)
    peak : log P_DMM at each maximum
    """

    maxima: np.ndarray
    minima: np.ndarray
    peak: np.ndarray

    @property
    def best(self) -> int:
        return int(np.argmax(self.peak))

    def is_global(self, i: int) -> bool:
        """Maximum i is as high as the highest (equal peaks: a single donut's two maxima)."""
        return bool(self.peak[i] >= self.peak.max() - TIE)

    def basin(self, z: float) -> int:
        """Index of the maximum whose basin holds z (the minima separate the basins)."""
        return int(np.searchsorted(self.minima, z))


class Study:
    """The model at one state and the searches on it (physical velocity units outside)."""

    def __init__(self, model: LearnedModel, state: float, max_iter: int) -> None:
        self.field = model.policy(0).field
        self.options = dataclasses.replace(model.options, max_iter=max_iter)
        self.state = np.array([state])
        self.scale = float(self.field.velocity_scale[0])
        search = self.search([[0.0]], **PLAIN)
        self.dmm = search.dmm
        self.spread = self.field.query(self.state).spread
        self.sd = float(np.sqrt(self.spread[0, 0]))
        centres = self.field.query(self.state).means[:, 0]
        z = np.arange(centres.min() - GRID_REACH * self.sd, centres.max() + GRID_REACH * self.sd,
                      GRID_STEP)
        value = self.dmm.log_density_and_grad(z[:, None])[0]
        inner = value[1:-1]
        maxima = np.flatnonzero((inner > value[:-2]) & (inner >= value[2:])) + 1
        minima = np.flatnonzero((inner < value[:-2]) & (inner <= value[2:])) + 1
        self.land = Landscape(z[maxima], z[minima], value[maxima])
        self.centres = centres

    def policy(self, **options: object) -> DonutPolicy:
        return DonutPolicy(self.field, dataclasses.replace(self.options, **options))

    def search(self, starts: object, **options: object) -> DonutSearch:
        return self.policy(**options).maximize(self.state, starts)

    def physical(self, z: float) -> float:
        return float(self.field.to_physical(np.array([z]))[0])

    def standardised(self, x: float) -> float:
        return float(self.field.to_standardised(np.array([x]))[0])

    def column(self, label: str, search: DonutSearch, x0: float, capped: bool,
               note: str = "") -> tuple[str, ...]:
        """One column: the best of the search's starts."""
        best = search.maxima.best()
        return self.describe(label, x0, float(search.maxima.x[best, 0]),
                             float(search.maxima.value[best]), search.maxima.iterations, capped,
                             note)

    def describe(self, label: str, x0: float, z_end: float, log_f: float, iterations: int,
                 capped: bool, note: str = "") -> tuple[str, ...]:
        z0 = self.standardised(x0)
        value, gradient = self.dmm.log_density_and_grad(np.array([[z0]]))
        basin = self.land.basin(z_end)
        converged = not capped and log_f >= self.land.peak[basin] - AT_MAXIMUM
        where = "-" if not converged else ("G" if self.land.is_global(basin) else "L")
        # Physical units: f = P_std / scale [s/rad], d/dx = (d/dz) / scale.
        f0 = np.exp(value[0]) / self.scale
        grad_log = gradient[0, 0] / self.scale
        return (label, "Yes" if converged else "No", where, f"{iterations}{note}", f"{x0:.4g}",
                f"{f0 * grad_log:.3g}", f"{grad_log:.3g}", f"{self.physical(z_end):.4g}",
                f"{np.exp(log_f) / self.scale:.4g}", f"{log_f - np.log(self.scale):.5g}")

    def run(self, label: str, x0: float, **options: object) -> tuple[str, ...]:
        search = self.search([[x0]], **options)
        capped = search.maxima.iterations >= self.options.max_iter
        note = ""
        if options.get("start_check") and len(search.starts) > 1:
            note = f" (+{len(search.starts) - 1} starts)"
        return self.column(label, search, x0, capped, note)


@njit
def density_and_grad(Z: np.ndarray, params: tuple) -> tuple[np.ndarray, np.ndarray]:
    """P_DMM and its gradient at velocities Z (S, D), ``params`` those of log P_DMM."""
    value, gradient = dmm_log_density_and_grad(Z, params)
    f = np.exp(value)
    return f, f.reshape(-1, 1) * gradient


def density_bfgs(study: Study, label: str, x0: float) -> tuple[str, ...]:
    """BFGS on P_DMM itself rather than log P_DMM ([MRM13]'s objective), same start, metric,
    tolerance and cap."""
    params = study.dmm.objective[1]
    z = np.array([[study.standardised(x0)]])
    f, g = density_and_grad(z, params)
    found = bfgs_maximize(density_and_grad, params, z, f, g, BFGS_METRIC_SCALE * study.spread,
                          ftol=study.options.ftol, max_iter=study.options.max_iter)
    end = float(found.x[0, 0])
    return study.describe(label, x0, end, float(study.dmm.log_density_and_grad(found.x)[0][0]),
                          found.iterations, found.iterations >= study.options.max_iter)


def table_one(study: Study, learning_rates: tuple[float, ...]) -> list[tuple[str, ...]]:
    """BFGS and gradient ascent from the same starts around the global maximum: gradient ascent
    as the project runs it (``optimizer="gradient"``: its step, its own stopping test), then with
    each step size in ``learning_rates`` stopped by BFGS's test (its tolerance scaled so that it
    stops where g^T (c Sbar) g / 2 <= ftol, the decrement BFGS starts with, c the policy's
    BFGS_METRIC_SCALE)."""
    top = study.land.maxima[study.land.best]
    ftol = study.options.ftol
    columns = []
    for offset in TABLE1_OFFSETS:
        x0 = study.physical(top + offset * study.sd)
        columns.append(study.run("BFGS", x0, **PLAIN))
        columns.append(study.run("Grad. Asc.", x0, optimizer="gradient", **PLAIN))
        for a in learning_rates:
            columns.append(study.run(f"GA a={a:g}*", x0, optimizer="gradient", learning_rate=a,
                                     ftol=a * ftol / BFGS_METRIC_SCALE, **PLAIN))
    return columns


def table_two(study: Study) -> list[tuple[str, ...]]:
    """BFGS and BFGS + Start Check from flat starts and starts on the local side."""
    land = study.land
    local = [i for i in range(len(land.maxima)) if not land.is_global(i)]
    starts = []
    if len(land.minima):
        starts.append(("dip", land.minima[np.argmin(abs(land.minima - land.maxima[land.best]))]))
    mean = study.field.query(study.state).mean[0]
    starts.append(("E~", mean))
    if local:
        side = np.sign(land.maxima[local[0]] - land.maxima[land.best])
        starts.append(("local", land.maxima[local[0]] + 0.3 * side * study.sd))
        starts.append(("tail", land.maxima[local[0]] + TAIL_OFFSET * side * study.sd))
    columns = []
    for name, z0 in starts:
        x0 = study.physical(z0)
        columns.append(study.run(f"BFGS [{name}]", x0, **PLAIN))
        columns.append(study.run(f"BFGS + SC [{name}]", x0, multiway="never", start_check=True))
        columns.append(density_bfgs(study, f"BFGS on f [{name}]", x0))
    return columns


def table_three(study: Study) -> list[tuple[str, ...]]:
    """BFGS from a flat and from the mean start; Multi-way from the K component centres."""
    land = study.land
    columns = []
    if len(land.minima):
        dip = land.minima[np.argmin(abs(land.minima - land.maxima[land.best]))]
        columns.append(study.run("BFGS [dip]", study.physical(dip), **PLAIN))
    mean = study.physical(study.field.query(study.state).mean[0])
    columns.append(study.run("BFGS [E~]", mean, **PLAIN))
    centres = [study.physical(c) for c in study.centres]
    for k, x0 in enumerate(centres, 1):
        columns.append(study.run(f"MW {k}", x0, **PLAIN))
    # The Multi-way search itself: all K centres at once, the best kept (the policy's batch),
    # without and with Start Check (the policy's default: a centre is where its own donut is flat).
    for label, check in (("MW", False), ("MW + SC", True)):
        together = study.search(np.array(centres)[:, None], multiway="never", start_check=check)
        best = together.maxima.best()
        x0 = study.physical(float(together.starts[best, 0]))
        capped = together.maxima.iterations >= study.options.max_iter
        columns.append(study.column(f"{label} (S = {len(centres)})", together, x0, capped))
    return columns


def plot(study: Study, path: Path) -> None:
    """The DMM at the state, its maxima, dip and component centres, and where plain BFGS ends
    from E~, from the dip and from each Multi-way start (arrows, start to end)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    land = study.land
    top = max(abs(land.maxima).max(), abs(study.centres).max()) + 3.0 * study.sd
    z = np.linspace(-top, top, 2001)
    f = np.exp(study.dmm.log_density_and_grad(z[:, None])[0]) / study.scale
    x = np.array([study.physical(v) for v in z])
    fig, ax = plt.subplots(figsize=(8, 4.2))
    ax.plot(x, f, color="black", lw=1.5, label="P_DMM(v | state)")
    peak = np.exp(land.peak) / study.scale
    for i, (zm, fm) in enumerate(zip(land.maxima, peak)):
        glob = land.is_global(i)
        ax.plot(study.physical(zm), fm, "*" if glob else "o", ms=12 if glob else 8,
                color="tab:green" if glob else "tab:orange",
                label="global maximum" if glob else "local maximum")
    for zd in land.minima:
        ax.axvline(study.physical(zd), color="grey", ls=":", lw=1)
    centres = [study.physical(c) for c in study.centres]
    ax.plot(centres, np.full(len(centres), peak.min() * 0.05), "^", color="tab:blue", ms=8,
            label="component centres (MW starts)")
    mean = study.physical(study.field.query(study.state).mean[0])
    starts = [("E~", mean)] + [(f"MW {k}", c) for k, c in enumerate(centres, 1)]
    if len(land.minima):
        starts.insert(0, ("dip", study.physical(land.minima[0])))
    heights = np.linspace(0.25, 0.85, len(starts)) * peak.max()
    for (name, x0), h in zip(starts, heights):
        found = study.search([[x0]], **PLAIN).maxima
        end = study.physical(float(found.x[0, 0]))
        ax.annotate("", xy=(end, h), xytext=(x0, h),
                    arrowprops={"arrowstyle": "->", "color": "tab:red"})
        ax.plot(x0, h, "|", color="tab:red", ms=10)
        ax.text(x0, h + 0.02 * peak.max(), f"{name}: {found.iterations} it", fontsize=8,
                ha="center")
    ax.set_xlabel("RShoulderPitch velocity v [rad/s]")
    ax.set_ylabel("P_DMM [s/rad]")
    ax.set_title(f"DMM of the 34 NAO throws, K = {len(centres)}, at "
                 f"{study.state[0]:g} rad; arrows: plain BFGS, start -> end")
    ax.set_ylim(0.0, peak.max() * 1.15)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def render(columns: list[tuple[str, ...]], rows: tuple[str, ...]) -> str:
    """A table with one line per row name and one column per search."""
    cells = [rows, *columns]
    widths = [max(len(v) for v in c) for c in cells]
    return "\n".join("  ".join(c[i].ljust(w) for c, w in zip(cells, widths)).rstrip()
                     for i in range(len(rows)))


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--bags", type=Path, default=BAGS, help="directory of the throws' bags")
    parser.add_argument("--components", type=int, default=4, help="K of the fit")
    parser.add_argument("--state", type=float, default=-2.0, help="RShoulderPitch [rad]")
    parser.add_argument("--seed", type=int, default=0, help="seed of the fit")
    parser.add_argument("--max-iter", type=int, default=250, help="optimiser iteration cap")
    parser.add_argument("--plot", type=Path, default=None,
                        help="also draw the DMM and the searches into this PNG")
    parser.add_argument("--learning-rates", type=float, nargs="+", default=[0.1, 0.01],
                        help="gradient-ascent steps stopped by BFGS's test (Table I's * columns)")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    bags = sorted(str(p) for p in args.bags.iterdir() if p.is_dir())
    config = learner_config(k_min=args.components, k_max=args.components, seed=args.seed)
    model = fit_from_bags(bags, [], None, dataclasses.asdict(config), False)
    study = Study(model, args.state, args.max_iter)
    land = study.land
    print(f"DMM: {len(bags)} throws, {model.n_points} points, K = {model.n_components}, "
          f"state {model.joints[0]} = {args.state:g} rad, "
          f"eps = {study.search([[0.0]], **PLAIN).exploration:.3f}")
    print("maxima [rad/s]: " + ", ".join(
        f"{study.physical(z):.4g} (log f {p - np.log(study.scale):.5g}"
        f"{', global' if i == land.best else ''})"
        for i, (z, p) in enumerate(zip(land.maxima, land.peak))))
    print("minima [rad/s]: " + ", ".join(f"{study.physical(z):.4g}" for z in land.minima))
    print("component centres mu~_k [rad/s]: "
          + ", ".join(f"{study.physical(c):.4g}" for c in study.centres))
    for name, title, columns in (
            ("I", "BFGS vs gradient ascent, the same starts",
             table_one(study, tuple(args.learning_rates))),
            ("II", "BFGS vs BFGS + Start Check from flat or local starts", table_two(study)),
            ("III", "BFGS vs Multi-way search (S = K)", table_three(study))):
        print(f"\nTable {name}: {title} (this project)")
        print(render(columns, ROWS))
        print(f"[MRM13] Table {name} as printed")
        print(render(PAPER[name], PAPER_ROWS))
    if args.plot:
        plot(study, args.plot)
        print(f"\nfigure: {args.plot}")
    print(f"\nwall time {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
