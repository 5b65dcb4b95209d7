"""Drive the teach node from the shell: one service call per run (PyPI has no ``ros2 service``).

    ros2 run lff_teach teach_ctl start [--task flipup] [--label failure --failure-mode too_little]
    ros2 run lff_teach teach_ctl stop
    ros2 run lff_teach teach_ctl label --success | --failure [--failure-mode X] [--bag PATH]

Waits for the service (``--timeout`` s), calls it, prints the reply's fields and exits 0 when
the reply says ok, 1 otherwise (also when the service never appears). ``--node NAME`` after the
command names the teach node (default ``/teach``).
"""
from __future__ import annotations

import argparse
import math
import os
import sys
from typing import Any

import rclpy
from rclpy.utilities import remove_ros_args

from lff_msgs.srv import LabelDemo, StartDemo, StopDemo


def build_parser() -> argparse.ArgumentParser:
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--node", default="/teach", help="the teach node (default: %(default)s)")
    common.add_argument("--timeout", type=float, default=10.0,
                        help="seconds to wait for the service and its reply "
                             "(default: %(default)s)")
    parser = argparse.ArgumentParser(prog="teach_ctl", description=__doc__.split("\n")[0])
    commands = parser.add_subparsers(dest="command", required=True)
    start = commands.add_parser("start", parents=[common],
                                help="start recording a demonstration")
    start.add_argument("--task", default="", help="task name (default: the node's)")
    start.add_argument("--demonstrator", default="", help="who demonstrates")
    start.add_argument("--label", choices=("success", "failure"), default="",
                       help="label the demonstration now (default: later, with label)")
    start.add_argument("--failure-mode", default="", help="failure kind, with --label failure")
    start.add_argument("--note", default="", help="free-form text for the DemoInfo")
    commands.add_parser("stop", parents=[common],
                        help="stop recording and keep the demonstration")
    label = commands.add_parser("label", parents=[common],
                                help="label the last (or a named) demonstration")
    verdict = label.add_mutually_exclusive_group(required=True)
    verdict.add_argument("--success", dest="success", action="store_true")
    verdict.add_argument("--failure", dest="success", action="store_false")
    label.add_argument("--failure-mode", default="", help="failure kind, with --failure")
    label.add_argument("--reward", type=float, default=math.nan,
                       help="reward in [0, 1] (default: unknown)")
    label.add_argument("--note", default="", help="replaces the DemoInfo note")
    label.add_argument("--bag", default="", help="the bag to label (default: the last one)")
    return parser


def request_for(args: argparse.Namespace) -> tuple[Any, Any]:
    """(service type, request) of the parsed command line."""
    if args.command == "start":
        return StartDemo, StartDemo.Request(task=args.task, demonstrator=args.demonstrator,
                                            label=args.label, failure_mode=args.failure_mode,
                                            note=args.note)
    if args.command == "stop":
        return StopDemo, StopDemo.Request()
    return LabelDemo, LabelDemo.Request(bag_path=args.bag, success=args.success,
                                        failure_mode=args.failure_mode, reward=args.reward,
                                        note=args.note)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv if argv is None else argv
    args = build_parser().parse_args(remove_ros_args(argv)[1:])
    srv_type, request = request_for(args)
    service = f"{args.node.rstrip('/')}/{args.command}"
    rclpy.init(args=argv)
    node = rclpy.create_node(f"_teach_ctl_{os.getpid()}", start_parameter_services=False)
    try:
        client = node.create_client(srv_type, service)
        if not client.wait_for_service(timeout_sec=args.timeout):
            print(f"teach_ctl: service {service} not available after {args.timeout} s "
                  f"(is the teach node running?)", file=sys.stderr)
            return 1
        future = client.call_async(request)
        rclpy.spin_until_future_complete(node, future, timeout_sec=args.timeout)
        if not future.done():
            print(f"teach_ctl: no reply from {service} in {args.timeout} s", file=sys.stderr)
            return 1
        response = future.result()
        for name in response.get_fields_and_field_types():
            print(f"{name}: {getattr(response, name)}")
        return 0 if response.ok else 1
    except KeyboardInterrupt:
        return 1
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
