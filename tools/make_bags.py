#!/usr/bin/env python3
"""Regenerate the shipped demonstration bags (bags/) from fixed seeds, end to end.

Usage (after ``source env.sh``)::

    python tools/make_bags.py                 # refuses to touch an existing bags/<task>/
    python tools/make_bags.py --force         # replaces them
    python tools/make_bags.py --tasks flipup --out /tmp/bags
    python tools/make_bags.py --tasks players --force   # only the players' attempts (in process)

What it does, every node a process of its own (``ros2 run``, lff_common.processes) in a DDS
domain of its own (``--domain``; the loopback settings of env.sh):

1. WAM kinesthetic demonstrations, for ``flipup`` (10 people) and ``basket`` (3 people), each
   person (:mod:`lff_teach.people`: a profile of the scripted hand drawn from a fixed seed) one
   per failure mode: a fresh sim bridge in teach mode (lockstep, the task's joint passive) and
   a teach node on its clock (recording /joint_states, every joint at 500 Hz; DemoInfo.joints
   the task's joint); the demonstrator pushes the arm as that person aiming at that failure and
   labels the bag with the sim's verdict. A person's seeds start at ``Person.seeds``; a
   demonstration the sim judges otherwise is deleted and the person's next seed tried
   (printed); a run that could not be made (exit 2: a peer or the take incomplete) is retried
   with the same seed. The bag goes to ``<out>/<task>/<person>/<failure mode>/``: one training
   set per person.
2. The 36 synthetic throws (seed :data:`SKELETON_SEED`): a teach node in skeleton mode with
   the NAO basket's refinement target (the task's start and end positions) and the skeleton
   demonstrator, stamps from a fixed origin. A throw whose bag lacks some of the frames sent is
   streamed again. Throws the refinement rejects are not shipped (listed).
4. UR5 peg-in-hole teaching-device demonstrations ([HDM20]: 3 successful, 12 failed, 10 s each
   at 5 Hz), in process (:func:`lff_teach.device_demo.record_device_demonstration`: the
   teaching scene, the scripted person, the teach node's session in device mode), seeds from
   :data:`FIRST_SEED` on for each kind until :data:`PEG_DEMOS` of it are judged as intended
   (a success the monitor did not judge inserted, or an overshoot it did, is skipped and
   printed). ``<out>/peg_in_hole/<kind>_<n>/``.
5. Grasp demonstrations (``grasp``): 120 per object, [XLZ19]'s split (cuboid 87 successes /
   33 failures, mug 76 / 44), by the scripted teleoperators in the in-process grasp sim
   (:func:`lff_teach.grasp_demos.record_grasp_demonstrations`, seeds from 0), labelled by the
   sim's grasp check; ``<out>/grasp/<object>/grasp_<object>_<seed>``. Written with
   ``write_demo_bag`` (about 6 minutes for both objects); the teach node records the same
   through ``lff_teach``'s grasp_teleop node (tests/test_grasp_teleop.py).
3. NAO labels: each refined throw is executed by the NAO in the in-process Simulation
   (:func:`lff_teach.replay.replay`) and its bag relabelled with the verdict, failure mode and
   reward (``rewrite_demo_info``). ``<out>/nao_basket/actorNN_repR/``.
4. Players ([GB12] Sect. 7, the parameter-space platforms ``golf_wavy``, ``golf_arctan``,
   ``golf_wavy_2d``, ``golf_arctan_2d``, ``abstract_4d``): each of the six simulated players
   (:data:`lff_teach.players.PLAYERS`) tries the platform in process (the golf tasks in their
   Simulation) until they succeed; their attempts go into ``<out>/<platform>/player_<P>/``
   (a bag of attempts, :mod:`lff_common.bags.attempts`). A player's seed is the first from
   :data:`PLAYER_FIRST_SEED` at which they need at least :data:`MIN_ATTEMPTS` attempts (a
   first or second try that succeeds leaves the models one failure or none to learn from),
   printed with the number of seeds skipped.

Same seeds, same bags: the recorded messages (header stamps, values) and labels repeat; the
log times the teach node gives them (its receive times) may differ by a period.
"""
from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import replace
from typing import TYPE_CHECKING
from pathlib import Path

if TYPE_CHECKING:
    from lff_teach.people import Person

ROOT = Path(__file__).resolve().parent.parent
WAM_TASKS = ("flipup", "basket")
GRASP_OBJECTS = ("cuboid", "mug")
PLAYER_TASKS = ("golf_wavy", "golf_arctan", "golf_wavy_2d", "golf_arctan_2d", "abstract_4d")
PLAYER_FIRST_SEED = 1
MIN_ATTEMPTS = 3
"""The fewest attempts of a shipped player (at least two failures to build a model from)."""
PLAYER_SEEDS = 50
"""Seeds tried per player before giving up."""
FIRST_SEED = 1
"""Seed of the first try of every peg-in-hole demonstration kind."""
SEED_TRIES = 10
"""Seeds tried per WAM demonstration before giving up."""
RUN_TRIES = 3
"""Runs of one seed that could not be made (exit 2) before giving up."""
SKELETON_SEED = 0
STAMP_ORIGIN = 1.0
"""[s] the skeleton frames' stamps start from (reproducible stamps)."""
LOCKSTEP_TIMEOUT = 2.0
"""The sim's wall time [s] without a guide before it free-runs (the demonstrator's calls
between its pause and resume stay well inside it)."""
DEMONSTRATION_TIMEOUT = 120.0
THROWS_TIMEOUT = 600.0


def parse_args(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, default=ROOT / "bags",
                        help="where the bags go (default: %(default)s)")
    parser.add_argument("--tasks", nargs="+",
                        default=[*WAM_TASKS, "nao_basket", "peg_in_hole", "grasp",
                                 *PLAYER_TASKS],
                        choices=[*WAM_TASKS, "nao_basket", "peg_in_hole", "grasp",
                                 *PLAYER_TASKS, "players"],
                        help="what to make (default: all; players: every player platform)")
    parser.add_argument("--force", action="store_true",
                        help="replace existing <out>/<task>/ directories")
    parser.add_argument("--domain", type=int, default=100 + os.getpid() % 100,
                        help="ROS_DOMAIN_ID of the nodes (default: 100 + pid %% 100)")
    return parser.parse_args(argv)


class Runner:
    """Starts the nodes of one step in the script's DDS domain, logs under ``work/logs``."""

    def __init__(self, work: Path, domain: int) -> None:
        self.work = work
        self.env = {**os.environ, "ROS_DOMAIN_ID": str(domain)}
        self.runs = 0

    def group(self):
        from lff_common.processes import ProcessGroup

        self.runs += 1
        return ProcessGroup(log_dir=self.work / "logs" / f"{self.runs:03d}", env=self.env)


def wam_demonstration(runner: Runner, task_name: str, person: "Person", kind: str,
                      destination: Path) -> str:
    """One kinesthetic demonstration of ``person`` aiming at ``kind`` into ``destination``;
    what happened."""
    from lff_common.processes import ros2_run
    from lff_sim_bridge.task import get_task

    task = get_task(task_name)
    notes = []
    for seed in person.seeds(SEED_TRIES):
        for attempt in range(1, RUN_TRIES + 1):
            output = runner.work / "wam" / f"{task_name}_{person.name}_{kind}_{seed}_{attempt}"
            with runner.group() as group:
                group.start("sim", ros2_run("lff_sim_bridge", "sim", {
                    "task": task_name, "teach_joints": [task.joint],
                    "lockstep_timeout": LOCKSTEP_TIMEOUT}))
                group.start("teach", ros2_run("lff_teach", "teach", {
                    "task": task_name, "use_sim_time": True, "joints": [task.joint],
                    "output_dir": str(output)}))
                proc = group.start("demonstrator", ros2_run("lff_teach", "demonstrator", {
                    **person.demonstrator_parameters(task, kind), "seed": seed}))
                try:
                    status = proc.popen.wait(DEMONSTRATION_TIMEOUT)
                except subprocess.TimeoutExpired:
                    status = 2
                log = proc.log_text()
            bags = sorted(p.parent for p in output.glob("*/metadata.yaml"))
            if status == 0 and len(bags) == 1:
                destination.parent.mkdir(parents=True, exist_ok=True)
                shutil.move(str(bags[0]), destination)
                return "; ".join([*notes, f"seed {seed}: {last_line(log)}"])
            if status == 1:
                notes.append(f"seed {seed} skipped, the sim judged it otherwise "
                             f"({last_line(log)})")
                break
            notes.append(f"seed {seed} run {attempt} not made ({last_line(log)})")
    raise SystemExit(f"{task_name} {person.name} {kind}: no demonstration in {SEED_TRIES} seeds: "
                     + "; ".join(notes))


def last_line(log: str) -> str:
    """The demonstrator's verdict line (or its last line), without the log prefix."""
    lines = [line for line in log.splitlines() if "[demonstrator]" in line] or \
        log.splitlines() or ["(no output)"]
    return re.sub(r"^\[\w+\] \[[\d.]+\] \[\w+\]: ", "", lines[-1])


def stream_throws(runner: Runner, output: Path, throws: list[tuple[int, int]],
                  every: bool) -> None:
    """Stream (actor, repetition) throws (1-based) into takes under ``output``: one skeleton
    demonstrator for all 36 when ``every``, else one per throw."""
    from lff_common.processes import ros2_run
    from lff_sim_bridge.task import get_task

    task = get_task("nao_basket")
    with runner.group() as group:
        group.start("teach", ros2_run("lff_teach", "teach", {
            "mode": "skeleton", "task": task.name, "output_dir": str(output),
            "target_min": task.start_position, "target_max": task.end_position}))
        for actor, repetition in [(0, 0)] if every else throws:
            proc = group.start(f"skeleton_{actor:02d}_{repetition}", ros2_run(
                "lff_teach", "skeleton_demonstrator", {
                    "seed": SKELETON_SEED, "actor": actor, "repetition": repetition,
                    "stamp_origin": STAMP_ORIGIN}))
            try:
                status = proc.popen.wait(THROWS_TIMEOUT)
            except subprocess.TimeoutExpired:
                status = 2
            if status != 0:
                raise SystemExit(f"skeleton demonstrator (actor {actor}, repetition "
                                 f"{repetition}; 0: all): exit {status}\n{proc.log_text()}")


def throw_of(bag: Path) -> tuple[int, int]:
    """(actor, repetition), 1-based, from the DemoInfo note the skeleton demonstrator wrote."""
    from lff_common.bags import read_bag

    (_, info), = read_bag(bag).messages["/lff/demo_info"]
    found = re.search(r"actor (\d+) repetition (\d+)", info.note)
    if found is None:
        raise SystemExit(f"{bag}: DemoInfo note names no throw: {info.note!r}")
    return int(found[1]), int(found[2])


def nao_throws(runner: Runner, destination: Path) -> list[str]:
    """The 36 throws into ``destination/actorNN_repR``, labelled by the NAO's execution."""
    from lff_sim_bridge.sim import Simulation
    from lff_sim_bridge.task import get_task
    from lff_common.bags import read_bag, read_demo_bag, rewrite_demo_info
    from lff_teach.synthetic_skeleton import N_ACTORS, N_REPETITIONS, throw_over_head
    from lff_teach.replay import replay

    wanted = [(a, r) for a in range(1, N_ACTORS + 1) for r in range(1, N_REPETITIONS + 1)]
    takes: dict[tuple[int, int], Path] = {}
    for attempt in range(1, RUN_TRIES + 1):
        missing = [t for t in wanted if t not in takes]
        if not missing:
            break
        output = runner.work / "nao" / f"run{attempt}"
        stream_throws(runner, output, missing, every=len(missing) == len(wanted))
        for bag in sorted(p.parent for p in output.glob("*/metadata.yaml")):
            actor, repetition = throw_of(bag)
            sent = throw_over_head(actor - 1, repetition - 1, seed=SKELETON_SEED)
            if len(read_bag(bag).messages.get("/skeleton", [])) == len(sent):
                takes[(actor, repetition)] = bag
    lines = []
    missing = [t for t in wanted if t not in takes]
    if missing:
        raise SystemExit(f"throws never recorded whole: {missing}")
    task = get_task("nao_basket")
    sim = Simulation(task.robot, task)
    destination.mkdir(parents=True)
    for (actor, repetition), bag in sorted(takes.items()):
        name = f"actor{actor:02d}_rep{repetition}"
        contents = read_bag(bag).messages
        if not contents.get("/joint_states"):  # kept by the teach node, rejected by refinement
            (_, info), = contents["/lff/demo_info"]
            lines.append(f"{name}: not shipped: {info.note}")
            continue
        demo = read_demo_bag(bag)
        stamps, positions = demo.select([task.joint])
        outcome = replay(sim, stamps, positions[:, 0])
        verdict = "success" if outcome.success else f"failure ({outcome.failure_mode})"
        rewrite_demo_info(bag, replace(
            demo.info, labelled=True, success=outcome.success,
            failure_mode=outcome.failure_mode, reward=outcome.reward,
            note=f"{demo.info.note}; executed by the NAO in the sim: {verdict}, "
                 f"{outcome.note}"))
        shutil.move(str(bag), destination / name)
        lines.append(f"{name}: {verdict}, reward {outcome.reward:.3f}: {outcome.note}")
    return lines


def players(platform_name: str, destination: Path) -> list[str]:
    """The six players' attempts at ``platform_name`` into ``destination/player_<P>``."""
    from lff_common.bags import write_attempts_bag
    from lff_sim_bridge.platforms import get_platform
    from lff_teach.players import PLAYERS, attempts_record, play

    platform = get_platform(platform_name)
    lines = []
    for profile in PLAYERS:
        for seed in range(PLAYER_FIRST_SEED, PLAYER_FIRST_SEED + PLAYER_SEEDS):
            attempts = play(profile, platform, seed)
            if len(attempts) >= MIN_ATTEMPTS:
                break
        else:
            raise SystemExit(f"{platform_name}: player {profile.name} never needed "
                             f"{MIN_ATTEMPTS} attempts in {PLAYER_SEEDS} seeds")
        info, records = attempts_record(profile, platform, attempts)
        write_attempts_bag(destination / f"player_{profile.name}", info, records)
        lines.append(f"player {profile.name}: seed {seed} ({seed - PLAYER_FIRST_SEED} skipped), "
                     f"{len(attempts)} attempts, last: {attempts[-1].outcome.note}")
    return lines


def size(path: Path) -> int:
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file())


PEG_DEMOS = {"success": 3, "overshoot_+x": 3, "overshoot_-x": 3, "overshoot_+y": 3,
             "overshoot_-y": 3}
"""Device demonstrations of each kind ([HDM20] Sect. IV-A)."""


def peg_demonstrations(work: Path, destination: Path) -> list[str]:
    """The 15 device demonstrations into ``destination``; one line per bag."""
    from lff_teach.device_demo import record_device_demonstration

    lines = []
    for kind, wanted in PEG_DEMOS.items():
        made, seed = 0, FIRST_SEED
        while made < wanted:
            if seed >= FIRST_SEED + 10 * wanted:
                raise SystemExit(f"peg_in_hole {kind}: only {made} of {wanted} demonstrations "
                                 f"judged as intended in {10 * wanted} seeds")
            output = work / "peg" / f"{kind}_{seed}"
            reply, outcome = record_device_demonstration(kind, seed, output)
            if not reply.ok:
                raise SystemExit(f"peg_in_hole {kind} seed {seed}: {reply.message}")
            if outcome.success == (kind == "success"):
                made += 1
                target = destination / f"{kind}_{made}"
                target.parent.mkdir(parents=True, exist_ok=True)
                shutil.move(reply.bag_path, target)
                lines.append(f"{target.name}: seed {seed}, {outcome.note}")
            else:
                lines.append(f"{kind} seed {seed} skipped, judged otherwise: {outcome.note}")
            seed += 1
    return lines


def main(argv: list[str]) -> int:
    args = parse_args(argv)
    args.tasks = list(dict.fromkeys(
        t for task in args.tasks for t in (PLAYER_TASKS if task == "players" else [task])))
    existing = [args.out / t for t in args.tasks if (args.out / t).exists()]
    if existing and not args.force:
        print(f"make_bags: {', '.join(map(str, existing))} exist; --force replaces them",
              file=sys.stderr)
        return 1
    work = Path(tempfile.mkdtemp(prefix="make_bags_"))
    runner = Runner(work, args.domain)
    staged = work / "bags"
    print(f"make_bags: DDS domain {args.domain}, work directory {work}", flush=True)
    for task in args.tasks:
        if task == "peg_in_hole":
            print("peg_in_hole: 15 teaching-device demonstrations (in process)", flush=True)
            for line in peg_demonstrations(work, staged / task):
                print(f"  {line}", flush=True)
            continue
        if task == "grasp":
            from lff_teach.grasp_demos import record_grasp_demonstrations

            for obj in GRASP_OBJECTS:
                print(f"grasp/{obj}: 120 teleoperated demonstrations", flush=True)
                counts = record_grasp_demonstrations(obj, staged / task / obj,
                                                     log=lambda line: None)
                print(f"  {counts['successes']} successes, {counts['failures']} failures kept "
                      f"of {counts['tried']} attempts (success rate "
                      f"{counts['success_rate']:.0%})", flush=True)
            continue
        if task in PLAYER_TASKS:
            print(f"{task}: six players until they succeed", flush=True)
            for line in players(task, staged / task):
                print(f"  {line}", flush=True)
            continue
        if task == "nao_basket":
            print("nao_basket: 36 synthetic throws at 30 fps (about 2.5 min)", flush=True)
            for line in nao_throws(runner, staged / task):
                print(f"  {line}")
            continue
        from lff_sim_bridge.task import get_task
        from lff_teach.people import people

        for person in people(task):
            for kind in get_task(task).failure_modes:
                what = wam_demonstration(runner, task, person, kind,
                                         staged / task / person.name / kind)
                print(f"{task}/{person.name}/{kind}: {what}", flush=True)
    for task in args.tasks:
        target = args.out / task
        if target.exists():
            shutil.rmtree(target)
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.move(str(staged / task), target)
        bags = sorted(p.parent for p in target.rglob("metadata.yaml"))
        print(f"wrote {target}: {len(bags)} bags, {size(target) / 1e6:.2f} MB")
    shutil.rmtree(work)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
