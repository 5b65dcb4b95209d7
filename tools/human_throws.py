#!/usr/bin/env python3
"""How the human throws fare in the NAO basket task: the 34 usable synthetic throws, refined and
replayed.

Usage (from the repository root, after ``source env.sh``)::

    python tools/human_throws.py
    python tools/human_throws.py --end -1.3   # another throw range

The 12 actors x 3 repetitions of ``lff_teach.synthetic_skeleton`` (seed 0, with the tracker's
errors; 2 throws are too sparse to use, as in [MRM13] Sect. VI) are refined into the task's throw
range, ``ThrowRefinement(target=(task.start_position, task.end_position))``, and replayed on the
simulated NAO (``lff_teach.replay``). Printed: how many go short, in and long, and the spread of
the throws' speed where the hand lets go of the ball (``NaoBasket.release_angle``; the speed of
the refined 30 fps trajectory there) and of their peak speeds, per outcome. [MRM13] found 11 of its
34 throws in the basket.
"""
from __future__ import annotations

import argparse
from collections import defaultdict

import numpy as np

from lff_sim_bridge.sim import Simulation
from lff_sim_bridge.task import get_task
from lff_teach.refinement import RefinementError, ThrowRefinement, refine_skeleton_throw
from lff_teach.replay import replay
from lff_teach.synthetic_skeleton import N_ACTORS, N_REPETITIONS, throw_over_head


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--end", type=float, default=None,
                        help="RShoulderPitch [rad] the throws are refined to (default: the "
                             "task's end_position)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the synthetic throws")
    args = parser.parse_args(argv)
    task = get_task("nao_basket")
    if args.end is not None:
        task.end_position = args.end
    sim = Simulation(task.robot, task)
    settings = ThrowRefinement(target=(task.start_position, task.end_position))
    groups: dict[str, list[tuple[float, float]]] = defaultdict(list)
    rejected = 0
    for actor in range(N_ACTORS):
        for repetition in range(N_REPETITIONS):
            try:
                throw = refine_skeleton_throw(throw_over_head(actor, repetition, seed=args.seed),
                                              settings)
            except RefinementError:
                rejected += 1
                continue
            stamps, pitch = throw.stamps, throw.shoulder_pitch
            velocity = np.gradient(pitch, stamps)
            at_release = float(np.interp(task.release_angle, pitch, velocity))
            outcome = replay(sim, stamps, pitch)
            kind = "in" if outcome.success else outcome.failure_mode
            groups[kind].append((at_release, float(np.abs(velocity).max())))
    total = sum(len(g) for g in groups.values())
    print(f"throw range {task.start_position:g} .. {task.end_position:g} rad, release at "
          f"{task.release_angle:g} rad; {total} throws ({rejected} too sparse)")
    for kind in ("short", "in", "long"):
        speeds = np.array(groups.get(kind, [(np.nan, np.nan)]))
        count = len(groups.get(kind, []))
        print(f"  {kind:5s} {count:2d}: speed at release {np.nanmin(speeds[:, 0]):.1f} .. "
              f"{np.nanmax(speeds[:, 0]):.1f} rad/s (median {np.nanmedian(speeds[:, 0]):.1f}), "
              f"peak {np.nanmin(speeds[:, 1]):.1f} .. {np.nanmax(speeds[:, 1]):.1f} rad/s"
              if count else f"  {kind:5s}  0")


if __name__ == "__main__":
    main()
