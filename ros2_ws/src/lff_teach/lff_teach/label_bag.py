"""``ros2 run lff_teach label_bag PATH ...``: add a label to a bag, or replace its label.

A bag recorded on a real robot with ``ros2 bag record /joint_states`` has no /lff/demo_info; the
learner takes it as a failure of unknown mode. This command writes the label into the bag, so
that it carries its own (``--failure-mode`` for Balanced Mean, which needs two modes)::

    ros2 run lff_teach label_bag my_bag --failure-mode too_little --task flipup --robot wam
    ros2 run lff_teach label_bag my_bag --success --reward 1.0 --note "my best"

Exit status 0 when the label was written, 2 when the bag or the label is refused (the message
says why). Works without ROS running (no node is started).
"""
from __future__ import annotations

import argparse
import math
import sys

from lff_common.bags import BagError, label_bag
from lff_common.outcome import ExitCode


def parse_args(argv: list[str]) -> argparse.Namespace:
    ap = argparse.ArgumentParser(prog="ros2 run lff_teach label_bag",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("bag", help="the rosbag2 directory to label")
    outcome = ap.add_mutually_exclusive_group(required=True)
    outcome.add_argument("--success", action="store_true", help="a successful demonstration")
    outcome.add_argument("--failure-mode", metavar="MODE",
                         help="a failure of this kind (\"\" for unknown), e.g. too_little")
    ap.add_argument("--reward", type=float, default=math.nan, help="reward in [0, 1]")
    ap.add_argument("--task", default="", help="DemoInfo.task (a new label: 'unknown')")
    ap.add_argument("--robot", default="", help="DemoInfo.robot, e.g. wam (a new label: "
                    "'unknown'); the learner takes the joints' limits from this robot's model")
    ap.add_argument("--joints", nargs="+", default=[],
                    help="the joints demonstrated (a new label: every joint of the bag)")
    ap.add_argument("--demonstrator", default="", help="who demonstrated")
    ap.add_argument("--note", default="", help="free text")
    return ap.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    opts = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        info = label_bag(opts.bag, success=opts.success,
                         failure_mode="" if opts.success else opts.failure_mode,
                         reward=opts.reward, note=opts.note, task=opts.task, robot=opts.robot,
                         joints=tuple(opts.joints), demonstrator=opts.demonstrator)
    except (BagError, ValueError, OSError) as exc:
        print(f"label_bag: not labelled: {exc}", file=sys.stderr)
        return ExitCode.NOT_DONE
    verdict = "success" if info.success else f"failure ({info.failure_mode or 'mode unknown'})"
    print(f"labelled {opts.bag}: {verdict}, task {info.task}, robot {info.robot}, joints "
          f"{', '.join(info.joints)}")
    return ExitCode.DONE
