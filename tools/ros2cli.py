#!/usr/bin/env python3
"""A small stand-in for the ``ros2`` command where no ros2cli is installed (PyPI has none).

tools/bootstrap.py installs it as ``.venv/bin/ros2`` only when no real ``ros2`` exists. It
supports the subset of ros2cli the project's users and tests need, with the same argument
handling and output shape as Jazzy's:

    ros2 run PKG EXE [args...]
    ros2 node list [-a]
    ros2 topic list [-t] [--include-hidden-topics]
    ros2 topic echo TOPIC [TYPE] [--once] [--field F] [--qos-reliability R] [--qos-durability D]
    ros2 topic hz TOPIC [--window N]
    ros2 interface show TYPE [--no-comments | --all-comments]
    ros2 pkg prefix PKG
    ros2 bag info PATH
    ros2 bag play PATH [-r RATE] [-l] [--topics T ...] [--clock]

There is no daemon: every graph command starts its own hidden node and waits for discovery
(``--spin-time``). ``ros2 bag play`` runs the project's bag_player node (lff_teach).
"""
from __future__ import annotations

import argparse
import importlib
import math
import os
import re
import shlex
import signal
import sys
import time
from collections import deque
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Callable, Iterator, Sequence

import yaml  # a dependency of rclpy itself

# rclpy, ament and the project's packages are imported where used: `ros2 run` and the ROS-free
# commands then start fast, and `ros2 run` execs before any DDS participant exists.
# Discovery of a new participant took up to ~1.6 s on a loaded 2-core machine; a settled graph
# ends the wait early, so only an empty graph costs the whole spin time.
DEFAULT_SPIN_TIME_S = 2.0
SETTLE_S = 0.5
POLL_S = 0.05
UNKNOWN_NODE_NAME = "_NODE_NAME_UNKNOWN_"
DEFAULT_TRUNCATE_LENGTH = 128
DEFAULT_HZ_WINDOW = 10000
HIDDEN_PREFIX = "_"
PRIMITIVE_TYPES = frozenset(
    "bool byte char float32 float64 int8 uint8 int16 uint16 int32 uint32 int64 uint64 "
    "string wstring".split())
INTERFACE_KINDS = ("msg", "srv", "action")


# --- ros2 run -------------------------------------------------------------------------------

def find_executable(package: str, executable: str) -> Path:
    """``lib/PKG/EXE`` under the package's prefix, as ros2cli's ``ros2 run`` looks it up."""
    from ament_index_python.packages import PackageNotFoundError, get_package_prefix

    try:
        prefix = Path(get_package_prefix(package))
    except PackageNotFoundError:
        raise RuntimeError("Package not found") from None
    path = prefix / "lib" / package / executable
    if not (path.is_file() and os.access(path, os.X_OK)):
        raise RuntimeError("No executable found")
    return path


def exec_run(package: str, executable: str, argv: Sequence[str], prefix: str | None = None) -> int:
    """Replace this process by ``PKG EXE argv`` (so signals, Ctrl-C included, reach the node)."""
    command = [str(find_executable(package, executable)), *argv]
    if prefix:
        command = [*shlex.split(prefix), *command]
    os.execvp(command[0], command)
    return 0  # not reached


def cmd_run(args: argparse.Namespace) -> int:
    return exec_run(args.package_name, args.executable_name, args.argv, args.prefix)


# --- the graph ------------------------------------------------------------------------------

@contextmanager
def graph_node() -> Iterator[Any]:
    """A hidden rclpy node for one command; Ctrl-C and context shutdown raise KeyboardInterrupt."""
    import rclpy
    from rclpy.executors import ExternalShutdownException

    rclpy.init(args=[])
    node = rclpy.create_node(f"{HIDDEN_PREFIX}ros2cli_{os.getpid()}",
                             start_parameter_services=False, enable_rosout=False)
    try:
        yield node
    except ExternalShutdownException:
        raise KeyboardInterrupt from None
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def graph_snapshot(node: Any) -> tuple[list[tuple[str, str]], list[tuple[str, tuple[str, ...]]]]:
    """(node names and namespaces, topic names and types) as this node sees them, sorted."""
    return (sorted(node.get_node_names_and_namespaces()),
            sorted((name, tuple(types)) for name, types in node.get_topic_names_and_types()))


def endpoints_named(node: Any, topics: list[tuple[str, tuple[str, ...]]]) -> bool:
    """Whether every endpoint's node is known (rmw learns a node's name after its endpoints)."""
    return all(info.node_name != UNKNOWN_NODE_NAME for name, _ in topics
               for info in (*node.get_publishers_info_by_topic(name),
                            *node.get_subscriptions_info_by_topic(name)))


def discover(node: Any, spin_time: float) -> tuple[list, list]:
    """The graph once discovery has settled, or as it is after ``spin_time`` seconds.

    Settled: other nodes than ours are known, with the nodes of all their endpoints, and nothing
    changed for ``SETTLE_S`` seconds. Only an empty graph costs the whole ``spin_time``.
    """
    start = changed = time.monotonic()
    last = graph_snapshot(node)
    while (now := time.monotonic()) - start < spin_time:
        time.sleep(POLL_S)
        current = graph_snapshot(node)
        if current != last:
            last, changed = current, now
        elif (len(current[0]) > 1 and now - changed >= SETTLE_S
              and endpoints_named(node, current[1])):
            break
    return last


def full_node_name(name: str, namespace: str) -> str:
    return f"{namespace.rstrip('/')}/{name}"


def cmd_node_list(args: argparse.Namespace) -> int:
    with graph_node() as node:
        nodes, _ = discover(node, args.spin_time)
    names = sorted(full_node_name(n, ns) for n, ns in nodes
                   if args.all or not n.startswith(HIDDEN_PREFIX))
    if len(names) != len(set(names)):
        print("WARNING: Be aware that there are nodes in the graph that share an exact name, "
              "which can have unintended side effects.", file=sys.stderr)
    for name in names:
        print(name)
    return 0


def cmd_topic_list(args: argparse.Namespace) -> int:
    from rclpy.topic_or_service_is_hidden import topic_or_service_is_hidden

    with graph_node() as node:
        _, topics = discover(node, args.spin_time)
    for name, types in topics:
        if args.include_hidden_topics or not topic_or_service_is_hidden(name):
            print(f"{name} [{', '.join(types)}]" if args.show_types else name)
    return 0


# --- messages -------------------------------------------------------------------------------

def interface_class(type_name: str) -> Any:
    """The generated Python class of ``pkg/msg/Name`` (or srv, action), by importing ``pkg.msg``."""
    parts = type_name.split("/")
    if len(parts) != 3 or parts[1] not in INTERFACE_KINDS or not all(parts):
        raise RuntimeError(f"The message type '{type_name}' is invalid")
    try:
        return getattr(importlib.import_module(f"{parts[0]}.{parts[1]}"), parts[2])
    except (ImportError, AttributeError):
        raise RuntimeError(f"The message type '{type_name}' is invalid") from None


def message_to_dict(msg: Any, truncate_length: int | None = None) -> dict[str, Any]:
    """Fields in .msg order as plain Python values (what rosidl_runtime_py's YAML dumps).

    Strings and sequences longer than ``truncate_length`` are cut there and end in ``'...'``.
    """
    return {name: _plain_value(getattr(msg, name), truncate_length)
            for name in msg.get_fields_and_field_types()}


def _plain_value(value: Any, limit: int | None) -> Any:
    if hasattr(value, "get_fields_and_field_types"):
        return message_to_dict(value, limit)
    if hasattr(value, "tolist"):  # array.array, numpy arrays and numpy scalars
        value = value.tolist()
    if isinstance(value, bytes):  # rclpy's byte fields; ros2cli shows them as characters
        value = "".join(map(chr, value))
    truncated = limit is not None and isinstance(value, (str, list)) and len(value) > limit
    if isinstance(value, str):
        return value[:limit] + "..." if truncated else value
    if isinstance(value, list):
        items = [_plain_value(v, limit) for v in (value[:limit] if truncated else value)]
        return items + ["..."] if truncated else items
    return value


def message_to_yaml(msg: Any, truncate_length: int | None = None) -> str:
    """A message as block-style YAML, as ``ros2 topic echo`` prints it."""
    return yaml.dump(message_to_dict(msg, truncate_length), allow_unicode=True,
                     width=sys.maxsize, default_flow_style=False, sort_keys=False)


def wait_for_publishers(node: Any, topic: str, shown_name: str, spin_time: float) -> list[Any]:
    """Publishers' endpoint info on ``topic``, waiting (with ros2cli's warning) until there are."""
    import rclpy

    deadline = time.monotonic() + spin_time
    warned = False
    while rclpy.ok() and not (publishers := node.get_publishers_info_by_topic(topic)):
        if not warned and time.monotonic() > deadline:
            print(f"WARNING: topic [{shown_name}] does not appear to be published yet", flush=True)
            warned = True
        time.sleep(POLL_S)
    if not publishers:  # the context was shut down (SIGINT, SIGTERM) while waiting
        raise KeyboardInterrupt
    return publishers


def subscribable(node: Any, args: argparse.Namespace) -> tuple[str, Any, list[Any]]:
    """(expanded topic name, message class, publishers) for a topic given on the command line."""
    from rclpy.expand_topic_name import expand_topic_name
    from rclpy.validate_full_topic_name import validate_full_topic_name

    try:
        topic = expand_topic_name(args.topic_name, node.get_name(), node.get_namespace())
        validate_full_topic_name(topic)
    except Exception as err:  # rclpy raises ValueError or its own InvalidTopicNameException
        raise RuntimeError(str(err)) from None
    publishers = wait_for_publishers(node, topic, args.topic_name, args.spin_time)
    type_name = getattr(args, "message_type", None)
    if type_name is None:
        types = sorted({p.topic_type for p in publishers})
        if len(types) > 1:
            raise RuntimeError(f"Cannot echo topic '{args.topic_name}', as it contains more than "
                               f"one type: [{', '.join(types)}]")
        type_name = types[0]
    return topic, interface_class(type_name), publishers


def echo_qos(args: argparse.Namespace, publishers: list[Any]) -> Any:
    """ros2cli's choice: sensor-data QoS, with given policies, else ones every publisher offers.

    Reliable only when every publisher is reliable; transient local only when every publisher is
    (so a late subscriber still gets the last message of a latched topic).
    """
    from rclpy.qos import (DurabilityPolicy, QoSProfile, ReliabilityPolicy,
                           qos_profile_sensor_data)

    qos = QoSProfile(history=qos_profile_sensor_data.history, depth=qos_profile_sensor_data.depth,
                     reliability=qos_profile_sensor_data.reliability,
                     durability=qos_profile_sensor_data.durability)
    if args.qos_reliability or args.qos_durability:
        if args.qos_reliability:
            qos.reliability = ReliabilityPolicy.get_from_short_key(args.qos_reliability)
        if args.qos_durability:
            qos.durability = DurabilityPolicy.get_from_short_key(args.qos_durability)
        return qos
    offered = [p.qos_profile for p in publishers]
    all_reliable = all(q.reliability == ReliabilityPolicy.RELIABLE for q in offered)
    all_latched = all(q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in offered)
    qos.reliability = ReliabilityPolicy.RELIABLE if all_reliable else ReliabilityPolicy.BEST_EFFORT
    qos.durability = DurabilityPolicy.TRANSIENT_LOCAL if all_latched else DurabilityPolicy.VOLATILE
    return qos


def spin_until(node: Any, done: Callable[[], bool]) -> None:
    import rclpy

    while rclpy.ok() and not done():
        rclpy.spin_once(node, timeout_sec=0.1)


def cmd_topic_echo(args: argparse.Namespace) -> int:
    field = [f for f in (args.field or "").split(".") if f]
    if args.field is not None and not field:
        raise RuntimeError(f"Invalid field value '{args.field}'")
    truncate_length = None if args.full_length else args.truncate_length
    printed = 0

    def on_message(msg: Any) -> None:
        nonlocal printed
        value = msg
        for name in field:
            try:
                value = getattr(value, name)
            except AttributeError as err:
                raise RuntimeError(f"Invalid field '{args.field}': {err}") from None
        if hasattr(value, "get_fields_and_field_types"):
            print(message_to_yaml(value, truncate_length), end="---\n", flush=True)
        else:  # a primitive field is printed as Python shows it, like ros2cli
            print(value, end="\n---\n", flush=True)
        printed += 1

    with graph_node() as node:
        topic, msg_class, publishers = subscribable(node, args)
        node.create_subscription(msg_class, topic, on_message, echo_qos(args, publishers))
        spin_until(node, lambda: args.once and printed > 0)
    return 0


def hz_report(deltas_ns: Sequence[int]) -> str:
    """ros2cli's rate line for inter-arrival times ``deltas_ns`` (ns, at least one)."""
    n = len(deltas_ns)
    if n == 0:
        raise ValueError("deltas_ns must hold at least one inter-arrival time")
    mean = sum(deltas_ns) / n
    std_dev = math.sqrt(sum((d - mean) ** 2 for d in deltas_ns) / n)
    rate = 1e9 / mean if mean > 0 else 0.0
    return (f"average rate: {rate:.3f}\n\tmin: {min(deltas_ns) * 1e-9:.3f}s "
            f"max: {max(deltas_ns) * 1e-9:.3f}s std dev: {std_dev * 1e-9:.5f}s window: {n}")


def cmd_topic_hz(args: argparse.Namespace) -> int:
    from rclpy.qos import qos_profile_sensor_data

    deltas: deque[int] = deque(maxlen=args.window)
    last_ns: int | None = None
    fresh = False

    def on_message(_raw: bytes) -> None:
        nonlocal last_ns, fresh
        now = time.monotonic_ns()
        if last_ns is not None:
            deltas.append(now - last_ns)
        last_ns, fresh = now, True

    def report() -> None:
        nonlocal fresh
        if fresh and deltas:
            print(hz_report(deltas), flush=True)
        fresh = False

    with graph_node() as node:
        topic, msg_class, _ = subscribable(node, args)
        node.create_subscription(msg_class, topic, on_message, qos_profile_sensor_data, raw=True)
        node.create_timer(1.0, report)
        spin_until(node, lambda: False)
    return 0


# --- interfaces -----------------------------------------------------------------------------

def interface_path(type_name: str) -> Path:
    """``share/<pkg>/<kind>/<Name>.<kind>`` of ``pkg/kind/Name``."""
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

    parts = type_name.split("/")
    if len(parts) != 3 or parts[1] not in INTERFACE_KINDS or not all(parts):
        raise RuntimeError(f"Invalid name '{type_name}'. Expected three parts separated by '/'"
                           f" (pkg/msg/Name, pkg/srv/Name or pkg/action/Name)")
    package, kind, name = parts
    try:
        share = Path(get_package_share_directory(package))
    except PackageNotFoundError:
        raise RuntimeError(f"Unknown package '{package}'") from None
    path = share / kind / f"{name}.{kind}"
    if not path.is_file():
        raise RuntimeError(f"Could not find the interface '{path}'")
    return path


def nested_type(package: str, line: str) -> str | None:
    """``pkg/msg/Name`` of the non-primitive field declared on ``line`` of a file in ``package``."""
    tokens = line.split("#", 1)[0].split()
    if len(tokens) < 2:  # blank, comment, or a --- separator
        return None
    base = re.split(r"[\[<]", tokens[0], maxsplit=1)[0]  # drop array and bound suffixes
    if base in PRIMITIVE_TYPES:
        return None
    if "/" in base:
        return f"{base.split('/')[0]}/msg/{base.split('/')[-1]}"
    # rosidl's rule: a bare name is a message of the same package, except the legacy Header
    return "std_msgs/msg/Header" if base == "Header" else f"{package}/msg/{base}"


def interface_lines(type_name: str, comments: bool, nested_comments: bool,
                    depth: int = 0) -> list[str]:
    """The definition's lines, nested types expanded below their field one tab deeper.

    Without ``comments`` the blank lines, comment lines and trailing comments are dropped.
    """
    package = type_name.split("/")[0]
    lines: list[str] = []
    for raw in interface_path(type_name).read_text().splitlines():
        text = raw.rstrip() if comments else raw.split("#", 1)[0].strip()
        if text:
            lines.append("\t" * depth + text)
        elif comments:
            lines.append("")
        if nested := nested_type(package, raw):
            lines += interface_lines(nested, nested_comments, nested_comments, depth + 1)
    return lines


def cmd_interface_show(args: argparse.Namespace) -> int:
    for line in interface_lines(args.type, not args.no_comments, args.all_comments):
        print(line)
    return 0


# --- bags -----------------------------------------------------------------------------------

def cmd_bag_info(args: argparse.Namespace) -> int | str:
    from lff_common.bags.info import bag_info

    try:
        print(bag_info(args.bag_path))
    except ValueError as err:
        return str(err)
    return 0


def bag_play_run_args(args: argparse.Namespace) -> list[str]:
    """``ros2 run`` arguments of the bag_player node for ``ros2 bag play`` arguments.

    ``topics`` is left out when none are given (rcl cannot type an empty list): all topics play.
    """
    from lff_common.processes import ros_args

    params: dict[str, Any] = {"bag": args.bag_path, "rate": args.rate, "loop": args.loop}
    if args.topics:
        params["topics"] = args.topics
    params["publish_clock"] = args.clock
    return ["lff_teach", "bag_player", *ros_args(params)]


def cmd_bag_play(args: argparse.Namespace) -> int:
    package, executable, *argv = bag_play_run_args(args)
    return exec_run(package, executable, argv)


# --- packages -------------------------------------------------------------------------------

def cmd_pkg_prefix(args: argparse.Namespace) -> int | str:
    from ament_index_python.packages import PackageNotFoundError, get_package_prefix

    try:
        print(get_package_prefix(args.package_name))
    except (PackageNotFoundError, ValueError):
        return "Package not found"
    return 0


# --- command line ---------------------------------------------------------------------------

def positive_float(text: str) -> float:
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}")
    return value


def positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text!r}")
    return value


def non_negative_int(text: str) -> int:
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be a non-negative integer, got {text!r}")
    return value


def verbs(commands: Any, name: str, help_text: str) -> Any:
    """The sub-commands of ``ros2 NAME``."""
    return commands.add_parser(name, help=help_text).add_subparsers(dest="verb", required=True)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ros2",
                                     description="ros2 stand-in: " + __doc__.split("\n")[0])
    commands = parser.add_subparsers(dest="command", required=True,
                                     metavar="Call `ros2 <command> -h` for more detailed usage.")
    graph = argparse.ArgumentParser(add_help=False)
    graph.add_argument("--spin-time", type=positive_float, default=DEFAULT_SPIN_TIME_S,
                       help="Seconds to wait for discovery at most (default: %(default)s)")

    run = commands.add_parser("run", help="Run a package specific executable")
    run.add_argument("--prefix", help="Prefix command, which should go before the executable")
    run.add_argument("package_name", help="Name of the ROS package")
    run.add_argument("executable_name", help="Name of the executable")
    run.add_argument("argv", nargs=argparse.REMAINDER,
                     help="Pass arbitrary arguments to the executable")
    run.set_defaults(func=cmd_run)

    node = verbs(commands, "node", "Various node related sub-commands")
    node_list = node.add_parser("list", parents=[graph], help="Output a list of available nodes")
    node_list.add_argument("-a", "--all", action="store_true",
                           help="Display all nodes even hidden ones")
    node_list.set_defaults(func=cmd_node_list)

    topic = verbs(commands, "topic", "Various topic related sub-commands")
    topic_list = topic.add_parser("list", parents=[graph],
                                  help="Output a list of available topics")
    topic_list.add_argument("-t", "--show-types", action="store_true",
                            help="Additionally show the topic type")
    topic_list.add_argument("--include-hidden-topics", action="store_true",
                            help="Consider hidden topics as well")
    topic_list.set_defaults(func=cmd_topic_list)

    echo = topic.add_parser("echo", parents=[graph], help="Output messages from a topic")
    echo.add_argument("topic_name", help="Name of the ROS topic to listen to (e.g. '/chatter')")
    echo.add_argument("message_type", nargs="?",
                      help="Type of the ROS message (e.g. 'std_msgs/msg/String')")
    echo.add_argument("--once", action="store_true",
                      help="Print the first message received and then exit")
    echo.add_argument("--field", help="Echo a selected field of a message; '.' selects sub-fields")
    echo.add_argument("--qos-reliability", choices=("reliable", "best_effort"),
                      help="Reliability to subscribe with (default: what the publishers offer)")
    echo.add_argument("--qos-durability", choices=("volatile", "transient_local"),
                      help="Durability to subscribe with (default: what the publishers offer)")
    echo.add_argument("--full-length", "-f", action="store_true",
                      help="Output all elements of arrays, bytes and strings")
    echo.add_argument("--truncate-length", "-l", type=non_negative_int,
                      default=DEFAULT_TRUNCATE_LENGTH,
                      help="Length to truncate arrays, bytes and strings to (default: %(default)s)")
    echo.set_defaults(func=cmd_topic_echo)

    hz = topic.add_parser("hz", parents=[graph], help="Print the average publishing rate")
    hz.add_argument("topic_name", help="Name of the ROS topic to listen to (e.g. '/chatter')")
    hz.add_argument("--window", "-w", type=positive_int, default=DEFAULT_HZ_WINDOW,
                    help="Messages over which the rate is computed (default: %(default)s)")
    hz.set_defaults(func=cmd_topic_hz)

    interface = verbs(commands, "interface", "Show information about ROS interfaces")
    show = interface.add_parser("show", help="Output the interface definition")
    show.add_argument("type", help="Interface type (e.g. 'std_msgs/msg/String')")
    comments = show.add_mutually_exclusive_group()
    comments.add_argument("--all-comments", action="store_true",
                          help="Show all comments, including for nested interface definitions")
    comments.add_argument("--no-comments", action="store_true",
                          help="Show no comments or whitespace")
    show.set_defaults(func=cmd_interface_show)

    pkg = verbs(commands, "pkg", "Various package related sub-commands")
    prefix = pkg.add_parser("prefix", help="Output the prefix path of a package")
    prefix.add_argument("package_name", help="The package name")
    prefix.set_defaults(func=cmd_pkg_prefix)

    bag = verbs(commands, "bag", "Various rosbag related sub-commands")
    info = bag.add_parser("info", help="Print information about a bag to the screen")
    info.add_argument("bag_path", help="Bag to open")
    info.set_defaults(func=cmd_bag_info)
    play = bag.add_parser("play", help="Play back ROS data from a bag (lff_teach bag_player)")
    play.add_argument("bag_path", help="Bag to open")
    play.add_argument("-r", "--rate", type=positive_float, default=1.0,
                      help="Rate at which to play back messages (default: %(default)s)")
    play.add_argument("-l", "--loop", action="store_true", help="Enables loop playback")
    play.add_argument("--topics", nargs="+", default=[], metavar="T",
                      help="Topics to replay (default: all)")
    play.add_argument("--clock", action="store_true", help="Publish to /clock")
    play.set_defaults(func=cmd_bag_play)
    return parser


def main(argv: list[str] | None = None) -> int | str:
    """Run one command; an error is returned as its one-line message (exit status 1)."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except KeyboardInterrupt:
        return int(signal.SIGINT)
    except RuntimeError as err:
        return str(err)


if __name__ == "__main__":
    sys.exit(main())
