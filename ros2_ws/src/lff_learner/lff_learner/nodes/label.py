"""``ros2 run lff_learner label``: a person's prompt for labelling trials in human label mode.

It watches the trial manager's ``~/pending_label`` and, for each trial that waits, shows the sim's
verdict and asks: success or failure, and how it compares with the previous trial (better / no
change / worse, 000 Sect. 8), then calls ``~/label_trial``. Non-interactive use labels one trial
and exits::

    ros2 run lff_learner label                        # prompt for every trial, Ctrl-C to quit
    ros2 run lff_learner label --trial 3 --failure --grade better
"""
from __future__ import annotations

import argparse
import math
import sys
import threading
from typing import Callable

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

from lff_msgs.msg import TrialOutcome
from lff_msgs.srv import LabelTrial
from lff_learner.nodes.learner import STATUS_QOS
from lff_teach.nodes.oneshot import PeerError, call

GRADES = {"better": 1, "b": 1, "+": 1, "no change": 0, "same": 0, "n": 0, "": 0,
          "worse": -1, "w": -1, "-": -1}


def describe(pending: TrialOutcome) -> str:
    verdict = "success" if pending.success else f"failure ({pending.failure_mode or '?'})"
    reward = "" if math.isnan(pending.reward) else f", reward {pending.reward:.3f}"
    return f"trial {pending.trial_id} of {pending.task} ended; the sim says {verdict}{reward}"


def prompt_label(pending: TrialOutcome, ask: Callable[[str], str] = input,
                 say: Callable[[str], None] = print) -> LabelTrial.Request:
    """Ask a person for the label of a pending trial (blocking on ``ask``)."""
    say(describe(pending))
    while True:
        answer = ask("  success? [y/n] ").strip().lower()
        if answer in ("y", "yes", "n", "no"):
            break
        say("  please answer y or n")
    while True:
        grade = ask("  compared with the previous trial: [b]etter, [n]o change, [w]orse "
                    "(Enter: no change) ").strip().lower()
        if grade in GRADES:
            break
        say("  please answer b, n or w")
    note = ask("  a note (Enter: none) ").strip()
    return LabelTrial.Request(trial_id=pending.trial_id, success=answer.startswith("y"),
                              grade=GRADES[grade], reward=math.nan, note=note)


class Labeller:
    """Client side of ~/label_trial and ~/pending_label of one trial manager."""

    def __init__(self, node: Node, manager: str = "/trial_manager") -> None:
        self.node = node
        self.client = node.create_client(LabelTrial, f"{manager}/label_trial")
        self.pending: TrialOutcome | None = None
        self.arrived = threading.Event()
        node.create_subscription(TrialOutcome, f"{manager}/pending_label", self._on_pending,
                                 STATUS_QOS)

    def _on_pending(self, msg: TrialOutcome) -> None:
        self.pending = msg
        self.arrived.set()

    def send(self, request: LabelTrial.Request, timeout: float = 10.0) -> LabelTrial.Response:
        """Send a label; PeerError when the trial manager is not there or does not answer."""
        return call(self.client, request, timeout)


def main(args: list[str] | None = None) -> None:
    argv = rclpy.utilities.remove_ros_args(sys.argv if args is None else args)[1:]
    ap = argparse.ArgumentParser(prog="ros2 run lff_learner label", description=__doc__)
    ap.add_argument("--manager", default="/trial_manager", help="the trial manager's name")
    ap.add_argument("--trial", type=int, help="label this trial and exit")
    group = ap.add_mutually_exclusive_group()
    group.add_argument("--success", action="store_true")
    group.add_argument("--failure", action="store_true")
    ap.add_argument("--grade", choices=["better", "no change", "worse"], default="no change")
    ap.add_argument("--note", default="")
    opts = ap.parse_args(argv)
    rclpy.init(args=args)
    node = rclpy.create_node("label")
    labeller = Labeller(node, opts.manager)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    threading.Thread(target=executor.spin, daemon=True).start()
    status = 0
    try:
        if opts.trial is not None:
            if not (opts.success or opts.failure):
                ap.error("--trial needs --success or --failure")
            reply = labeller.send(LabelTrial.Request(
                trial_id=opts.trial, success=opts.success, grade=GRADES[opts.grade],
                reward=math.nan, note=opts.note))
            print(reply.message)
            status = 0 if reply.ok else 1
        else:
            print(f"waiting for trials of {opts.manager} to label (Ctrl-C to quit)")
            done: set[int] = set()
            while True:
                labeller.arrived.wait()
                labeller.arrived.clear()
                pending = labeller.pending
                if pending is None or pending.trial_id in done:
                    continue
                reply = labeller.send(prompt_label(pending))
                print(f"  {reply.message}")
                if reply.ok:
                    done.add(pending.trial_id)
    except (KeyboardInterrupt, ExternalShutdownException, EOFError):
        pass
    except PeerError as exc:
        print(exc, file=sys.stderr)
        status = 1
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    sys.exit(status)
