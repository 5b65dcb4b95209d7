#!/usr/bin/env python3
"""A small stand-in for the ``ros2`` command where no ros2cli is installed (PyPI has none).

tools/bootstrap.py installs it as ``.venv/bin/ros2`` only when no real ``ros2`` exists. It
supports the subset of ros2cli the project's users and tests need, with the same argument
handling and output shape:

    ros2 run PKG EXE [args...]
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path


def find_executable(package: str, executable: str) -> Path:
    """``lib/PKG/EXE`` under the package's prefix, as ros2cli's ``ros2 run`` looks it up."""
    from ament_index_python.packages import PackageNotFoundError, get_package_prefix

    try:
        prefix = Path(get_package_prefix(package))
    except PackageNotFoundError:
        raise SystemExit("Package not found")
    path = prefix / "lib" / package / executable
    if not (path.is_file() and os.access(path, os.X_OK)):
        raise SystemExit("No executable found")
    return path


def cmd_run(args: argparse.Namespace) -> int:
    path = find_executable(args.package_name, args.executable_name)
    argv = [str(path), *args.argv]
    if args.prefix:
        import shlex
        argv = [*shlex.split(args.prefix), *argv]
    # exec, so signals (Ctrl-C, the launcher's SIGINT) reach the node itself
    os.execvp(argv[0], argv)
    return 0  # not reached


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ros2", description="ros2 stand-in: " + __doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", metavar="Call `ros2 <command> -h` for more detailed usage.")
    sub.required = True

    run = sub.add_parser("run", help="Run a package specific executable")
    run.add_argument("--prefix", help="Prefix command, which should go before the executable")
    run.add_argument("package_name", help="Name of the ROS package")
    run.add_argument("executable_name", help="Name of the executable")
    run.add_argument("argv", nargs=argparse.REMAINDER, help="Pass arbitrary arguments to the executable")
    run.set_defaults(func=cmd_run)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
