"""A rosbag2 bag's summary shaped like Jazzy's ``ros2 bag info`` (for the ``ros2`` stand-in).

ROS-free: the bag is read with rosbags. Service calls recorded as ``<service>/_service_event``
topics are listed as services, not topics, as rosbag2 does.
"""
from __future__ import annotations

import os
import time
from pathlib import Path

import yaml
from rosbags.rosbag2 import Reader, ReaderError

LABEL_WIDTH = 19  # "Topic information: ", the longest label, and its space
SERVICE_LABEL = "Service information: "
SERVICE_EVENT_SUFFIX = "/_service_event"
STORAGE_IDS = {".mcap": "mcap", ".db3": "sqlite3"}
SIZE_UNITS = ("B", "KiB", "MiB", "GiB", "TiB")


def format_size(n_bytes: int) -> str:
    """``n_bytes`` in binary units, one decimal above bytes (``1.2 KiB``), as rosbag2 prints it."""
    size, unit = float(n_bytes), 0
    while size >= 1024 and unit < len(SIZE_UNITS) - 1:
        size /= 1024
        unit += 1
    return f"{size:.{0 if unit == 0 else 1}f} {SIZE_UNITS[unit]}"


def format_seconds(ns: int) -> str:
    """Nanoseconds as seconds with all nine decimals: ``2.500000000``."""
    seconds, fraction = divmod(ns, 1_000_000_000)
    return f"{seconds}.{fraction:09d}"


def format_stamp(ns: int) -> str:
    """An epoch time (ns) in local time and seconds: ``Nov 14 2023 22:13:20.250000000 (...)``."""
    seconds, fraction = divmod(ns, 1_000_000_000)
    local = time.strftime("%b %e %Y %H:%M:%S", time.localtime(seconds))
    return f"{local}.{fraction:09d} ({format_seconds(ns)})"


def _files_and_storage(path: Path) -> tuple[list[Path], str]:
    """The bag's data files and storage id, from its metadata.yaml (or the single file)."""
    if path.is_dir():
        meta = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        return ([path / Path(p).name for p in meta["relative_file_paths"]],
                meta["storage_identifier"])
    return [path], STORAGE_IDS[path.suffix]


def _labelled(label: str, rows: list[str], indent: int = LABEL_WIDTH) -> list[str]:
    """``label`` padded to ``indent`` before the first row, the other rows indented below it."""
    first = label.ljust(indent) + (rows[0] if rows else "")
    return [first, *(" " * indent + row for row in rows[1:])]


def bag_info(path: str | os.PathLike[str]) -> str:
    """The ``ros2 bag info`` summary of the rosbag2 bag at ``path``.

    Parameters
    ----------
    path : a rosbag2 directory (with metadata.yaml) or a single .mcap / .db3 file

    Returns
    -------
    The summary lines (files, size, storage, distro, duration, start, end, message count, topics,
    services), starting with an empty line like rosbag2's, without a final newline.

    Raises
    ------
    ValueError
        When ``path`` is missing or not a readable bag; the message names the path and the cause.
    """
    bag = Path(path)
    try:
        with Reader(bag) as reader:
            count = reader.message_count
            start = reader.start_time if count else 0
            # rosbags' end time lies 1 ns after the last message; rosbag2 reports the last one
            duration = reader.end_time - 1 - start if count else 0
            distro = reader.ros_distro or "unknown"
            topics = [(name, info.msgtype, info.msgcount,
                       info.connections[0].ext.serialization_format)
                      for name, info in sorted(reader.topics.items())]
        files, storage_id = _files_and_storage(bag)
    except (OSError, ReaderError, KeyError, TypeError, yaml.YAMLError) as err:
        cause = " ".join(str(err).split())  # one line: YAML errors span several
        raise ValueError(f"bag {str(bag)!r} is not a readable rosbag2 bag: {cause}") from None

    def is_service(name: str, msgtype: str) -> bool:
        return name.endswith(SERVICE_EVENT_SUFFIX) and msgtype.endswith("_Event")

    topic_rows = [f"Topic: {name} | Type: {msgtype} | Count: {n} | Serialization Format: {fmt}"
                  for name, msgtype, n, fmt in topics if not is_service(name, msgtype)]
    service_rows = [f"Service: {name.removesuffix(SERVICE_EVENT_SUFFIX)} | "
                    f"Type: {msgtype.removesuffix('_Event')} | Event Count: {n} | "
                    f"Serialization Format: {fmt}"
                    for name, msgtype, n, fmt in topics if is_service(name, msgtype)]
    service_events = sum(n for name, msgtype, n, _ in topics if is_service(name, msgtype))
    lines = [
        "",
        *_labelled("Files:", [f.name for f in files]),
        *_labelled("Bag size:", [format_size(sum(f.stat().st_size for f in files))]),
        *_labelled("Storage id:", [storage_id]),
        *_labelled("ROS Distro:", [distro]),
        *_labelled("Duration:", [format_seconds(duration) + "s"]),
        *_labelled("Start:", [format_stamp(start)]),
        *_labelled("End:", [format_stamp(start + duration)]),
        *_labelled("Messages:", [str(count - service_events)]),
        *_labelled("Topic information:", topic_rows),
        *_labelled("Service:", [str(len(service_rows))]),
        *_labelled(SERVICE_LABEL, service_rows, len(SERVICE_LABEL)),
    ]
    return "\n".join(lines)
