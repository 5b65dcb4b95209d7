#!/usr/bin/env python3
"""Write (or check) every node's YAML parameter file from its declared parameter table.

    python tools/param_files.py           # rewrite ros2_ws/src/*/config/<node>.yaml
    python tools/param_files.py --check   # exit 1 naming the files that differ

Each package ships ``config/<node>.yaml`` with every parameter at its default; the tables in
``lff_*/config.py`` are the source, so a new or changed parameter lands in the YAML file by
running this. The tests run the check.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SRC = ROOT / "ros2_ws" / "src"


def tables() -> dict[Path, object]:
    """Every node's parameter file and the table it is written from."""
    from lff_learner.config import GRASP_POLICY, LEARNER, PETS, TRIAL_MANAGER
    from lff_sim_bridge.config import PARAMETERS as SIM
    from lff_teach.config import (BAG_PLAYER, DEMONSTRATOR, DEVICE_TELEOP, GRASP_TELEOP,
                                  SKELETON_DEMONSTRATOR, TEACH)

    files = {("lff_learner", "learner"): LEARNER,
             ("lff_learner", "trial_manager"): TRIAL_MANAGER,
             ("lff_learner", "pets"): PETS,
             ("lff_learner", "grasp_policy"): GRASP_POLICY,
             ("lff_sim_bridge", "sim"): SIM,
             ("lff_teach", "teach"): TEACH, ("lff_teach", "demonstrator"): DEMONSTRATOR,
             ("lff_teach", "skeleton_demonstrator"): SKELETON_DEMONSTRATOR,
             ("lff_teach", "bag_player"): BAG_PLAYER,
             ("lff_teach", "grasp_teleop"): GRASP_TELEOP,
             ("lff_teach", "device_teleop"): DEVICE_TELEOP}
    return {SRC / package / "config" / f"{executable}.yaml": table
            for (package, executable), table in files.items()}


def text(path: Path, table) -> str:
    package, executable = path.parent.parent.name, path.stem
    return table.yaml_text(
        f"Parameters of `ros2 run {package} {executable}` (node {table.node}), at their\n"
        f"defaults. Generated from the node's parameter table by tools/param_files.py.\n"
        f"  ros2 run {package} {executable} --ros-args --params-file "
        f"$(ros2 pkg prefix {package})/share/{package}/config/{path.name}\n"
        f"An empty list means \"the default\" that the description gives.")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="only compare, exit 1 on a difference")
    args = ap.parse_args()
    stale = []
    for path, table in tables().items():
        wanted = text(path, table)
        if path.is_file() and path.read_text() == wanted:
            continue
        if args.check:
            stale.append(str(path.relative_to(ROOT)))
        else:
            path.write_text(wanted)
            print(f"wrote {path.relative_to(ROOT)}")
    if stale:
        print(f"out of date (run python tools/param_files.py): {', '.join(stale)}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
