"""``ros2 run lff_learner label``: a person's prompt for labelling trials in human label mode.

It watches the trial manager's ``~/pending_label`` and, for each trial that waits, shows the sim's
verdict and asks: success or failure, and how it compares with the previous trial (better / no
change / worse, [GB12] Sect. 8), then calls ``~/label_trial``. Non-interactive use labels one trial
and exits::

    ros2 run lff_learner label                        # prompt for every trial, Ctrl-C to quit
    ros2 run lff_learner label --trial 3 --failure --grade better
"""
from __future__ import annotations

import argparse
import math
import sys

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

from lff_common.outcome import ExitCode
from lff_common.ros.calls import PeerError
from lff_common.ros.startup import spin_in_thread
from lff_learner.ros.labels import GRADES, LabelClient, prompt_label
from lff_msgs.srv import LabelTrial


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
    labeller = LabelClient(node, opts.manager)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    spin_in_thread(executor)
    status = ExitCode.DONE
    try:
        if opts.trial is not None:
            if not (opts.success or opts.failure):
                ap.error("--trial needs --success or --failure")
            reply = labeller.send(LabelTrial.Request(
                trial_id=opts.trial, success=opts.success, grade=GRADES[opts.grade],
                reward=math.nan, note=opts.note))
            print(reply.message)
            status = ExitCode.DONE if reply.ok else ExitCode.NOT_AS_INTENDED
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
        status = ExitCode.NOT_DONE
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    sys.exit(status)
