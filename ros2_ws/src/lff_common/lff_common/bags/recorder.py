"""Write rosbag2 bags (metadata.yaml version 9, MCAP storage) that never look complete early.

A :class:`BagRecorder` writes into ``<name>.partial/<name>/`` next to the final path and renames
that directory to ``<name>`` only once the bag is closed and flushed to the disk, so a crash
leaves a ``.partial`` directory (not a rosbag2 directory: no metadata.yaml at its top) and never
a half-written bag under the final name. A recording whose write or close fails is kept as
``<name>.incomplete``, and the error says so: nothing recorded is thrown away. The bag inside is exactly what ros2 bag (Jazzy) writes:
metadata.yaml version 9 with the offered QoS profiles as YAML lists, ``cdr`` serialisation, and
an MCAP file with ``ros2msg`` schemas and the ``rosbag2`` metadata record.
"""
from __future__ import annotations

import os
import re
import shutil
import threading
from collections.abc import Mapping, Sequence
from os import PathLike
from pathlib import Path
from types import TracebackType
from typing import Any

from rosbags.interfaces import (Connection, Qos, QosDurability, QosHistory, QosLiveliness,
                                QosReliability, QosTime)
from rosbags.rosbag2 import StoragePlugin, Writer, WriterError
from ruamel.yaml import YAML

from lff_common import interfaces, validation
from lff_common.atomic import fsync_directory, fsync_tree
from lff_common.bags.errors import BagError
from lff_common.bags.layout import (DEMO_INFO_TOPIC, DEMO_INFO_TYPE, JOINT_STATE_TYPE,
                                   JOINT_STATES_TOPIC, ROSBAG2_VERSION, SKELETON_TOPIC,
                                   SKELETON_TYPE)
from lff_common.bags.messages import (demo_info_message, joint_state_message, seconds_to_ns,
                                     skeleton_message)
from lff_common.bags.records import DemoInfoData, JointStates, SkeletonFrame
from lff_common.bags.typestore import typestore

PARTIAL_SUFFIX = ".partial"
INCOMPLETE_SUFFIX = ".incomplete"
"""Where a recording that could not be finished is kept (the write or the close failed)."""

# RMW_DURATION_INFINITE, the value Jazzy's recorder stores for unset deadlines and lifespans.
_INFINITE = QosTime(sec=9223372036, nsec=854775807)


def offered_qos(spec: interfaces.Qos) -> Qos:
    """The rosbags form of a keep-last QoS, as ros2 bag records publishers' offers."""
    return Qos(QosHistory.KEEP_LAST, spec.depth,
               QosReliability.RELIABLE if spec.reliable else QosReliability.BEST_EFFORT,
               QosDurability.TRANSIENT_LOCAL if spec.latched else QosDurability.VOLATILE,
               _INFINITE, _INFINITE, QosLiveliness.AUTOMATIC, _INFINITE, False)


#: rclcpp's default publisher profile (reliable, volatile, depth 10): streams like /joint_states.
QOS_RELIABLE = offered_qos(interfaces.STREAM)
#: The sensor-data profile (best effort, depth 5).
QOS_SENSOR_DATA = offered_qos(interfaces.SENSOR_DATA)
#: A latched topic (reliable, transient local, depth 1): /lff/demo_info, so a player republishes
#: the label to late subscribers.
QOS_LATCHED = offered_qos(interfaces.LATCHED)

_TOPIC_NAME = re.compile(r"^(/[A-Za-z_][A-Za-z0-9_]*)+$")


class BagRecorder:
    """Incremental writer of one rosbag2 bag, for nodes and scripts.

    Parameters
    ----------
    path : the bag directory to create; its parent is created when missing
    overwrite : replace an existing bag at ``path`` (and a stale ``<name>.partial``) on close

    Raises
    ------
    BagError
        ``path`` exists and not ``overwrite``; a ``.partial`` directory is in the way; the
        directory cannot be created (the error names it)

    Notes
    -----
    Use it as a context manager: leaving the block normally closes the bag, an exception aborts
    it (the partial directory is removed). ``write`` and ``write_message`` may be called from
    several threads (a lock serialises them).
    """

    def __init__(self, path: str | PathLike[str], *, overwrite: bool = False) -> None:
        self.path = Path(path)
        overwrite = validation.flag(overwrite, "overwrite")
        name = self.path.name
        if not name or name in (".", "..") or name.endswith(PARTIAL_SUFFIX):
            raise BagError(self.path, f"not a usable bag name (empty, '.', '..' or ending in "
                                      f"{PARTIAL_SUFFIX})")
        self.partial = self.path.with_name(name + PARTIAL_SUFFIX)
        self._overwrite = overwrite
        if self.path.exists() and not overwrite:
            raise BagError(self.path, "already exists (pass overwrite=True to replace it)")
        if self.partial.exists():
            if not overwrite:
                raise BagError(self.partial, "a partial recording is in the way (another "
                                             "recorder is writing it, or one crashed): remove "
                                             "it or pass overwrite=True")
            shutil.rmtree(self.partial)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.partial.mkdir()
        except OSError as exc:
            raise BagError(self.path.parent,
                           f"cannot create the bag directory: {exc.strerror or exc}") from None
        self._writer = Writer(self.partial / name, version=ROSBAG2_VERSION,
                              storage_plugin=StoragePlugin.MCAP)
        try:
            self._writer.open()
        except (OSError, WriterError) as exc:
            shutil.rmtree(self.partial, ignore_errors=True)
            raise BagError(self.path.parent, f"cannot create the bag directory: {exc}") from None
        self._connections: dict[str, Connection] = {}
        self._counts: dict[str, int] = {}
        self._lock = threading.Lock()
        self._state = "open"

    @property
    def is_open(self) -> bool:
        """True until :meth:`close` or :meth:`abort`."""
        return self._state == "open"

    @property
    def topics(self) -> dict[str, str]:
        """Topic name -> message type of the topics added so far."""
        return {topic: conn.msgtype for topic, conn in self._connections.items()}

    def count(self, topic: str) -> int:
        """Messages written to ``topic`` so far (0 for a topic not added)."""
        return self._counts.get(topic, 0)

    def add_topic(self, topic: str, msgtype: str, *,
                  qos: Qos | Sequence[Qos] = QOS_RELIABLE) -> None:
        """Declare a topic before writing to it.

        Parameters
        ----------
        topic : absolute ROS topic name, e.g. ``"/joint_states"``
        msgtype : ROS 2 type, e.g. ``"sensor_msgs/msg/JointState"``; its definition and type
            hash come from :func:`lff_common.bags.typestore.typestore`
        qos : the publisher QoS profile(s) offered on the topic (metadata for ``ros2 bag play``)

        Raises
        ------
        BagError
            the recorder is closed, the name is not a ROS topic name, the topic was added
            already, or the type is unknown
        """
        with self._lock:
            self._check_open()
            if not isinstance(topic, str) or not _TOPIC_NAME.match(topic):
                raise BagError(self.path, f"topic must be an absolute ROS name like "
                                          f"'/joint_states', got {topic!r}")
            if topic in self._connections:
                raise BagError(self.path, f"topic {topic} was added already")
            if msgtype not in typestore().types:
                raise BagError(self.path, f"unknown message type {msgtype!r} for topic {topic} "
                                          f"(expected e.g. 'sensor_msgs/msg/JointState')")
            profiles = [qos] if isinstance(qos, Qos) else list(qos)
            if not all(isinstance(profile, Qos) for profile in profiles):
                raise BagError(self.path, f"qos must be rosbags Qos profile(s), got {qos!r}")
            self._connections[topic] = self._writer.add_connection(
                topic, msgtype, typestore=typestore(), offered_qos_profiles=profiles)
            self._counts[topic] = 0

    def write(self, topic: str, timestamp_ns: int, data: bytes | bytearray | memoryview) -> None:
        """Append one message already serialised to CDR (e.g. rclpy's ``serialize_message``).

        Parameters
        ----------
        topic : a topic added with :meth:`add_topic`
        timestamp_ns : receive (log) time [ns], >= 0
        data : the CDR bytes

        Raises
        ------
        BagError
            closed recorder, unknown topic, bad timestamp or data, or an I/O error (the
            recording is then aborted)
        """
        if not isinstance(data, (bytes, bytearray, memoryview)):
            raise BagError(self.path, f"data for {topic} must be CDR bytes, got "
                                      f"{type(data).__name__}")
        with self._lock:
            self._write(topic, timestamp_ns, data)

    def write_message(self, topic: str, timestamp_ns: int, message: Any) -> None:
        """Append one type-store message (see :mod:`lff_common.bags.messages`), serialised here.

        Raises
        ------
        BagError
            as :meth:`write`, or the message's type differs from the topic's
        """
        with self._lock:
            self._check_open()
            connection = self._connection(topic)
            msgtype = getattr(message, "__msgtype__", None)
            if msgtype != connection.msgtype:
                raise BagError(self.path, f"topic {topic} has type {connection.msgtype}, got a "
                                          f"{msgtype or type(message).__name__} message")
            try:
                data = typestore().serialize_cdr(message, msgtype)
            except (TypeError, ValueError, AttributeError, OverflowError) as exc:
                raise BagError(self.path, f"cannot serialise the {msgtype} message for {topic}: "
                                          f"{exc}") from None
            self._write(topic, timestamp_ns, data)

    def close(self) -> Path:
        """Finish the bag and move it to its final path.

        Returns
        -------
        Path
            the final bag directory

        Raises
        ------
        BagError
            already closed or aborted, or finishing/renaming failed (the recording is aborted)
        """
        with self._lock:
            self._check_open()
            self._state = "closing"
            try:
                self._writer.close()
                self._install()
            except (OSError, WriterError) as exc:
                kept = self._keep_incomplete()
                raise BagError(self.path, f"could not finish the bag: {exc}; what was "
                                          f"recorded is kept in {kept}") from None
            self._state = "closed"
            return self.path

    def abort(self) -> None:
        """Drop the recording: nothing is left at the final path or the partial one.

        Safe to call more than once and after a failed :meth:`close`; a no-op once closed.
        """
        with self._lock:
            if self._state == "open":
                self._discard()

    def __enter__(self) -> BagRecorder:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 traceback: TracebackType | None) -> None:
        if exc_type is not None:
            self.abort()
        elif self.is_open:
            self.close()

    def _check_open(self) -> None:
        if self._state != "open":
            raise BagError(self.path, f"the recorder is {self._state}, nothing more can be "
                                      f"written")

    def _connection(self, topic: str) -> Connection:
        try:
            return self._connections[topic]
        except KeyError:
            raise BagError(self.path, f"topic {topic!r} was not added (add_topic first; added: "
                                      f"{', '.join(self._connections) or 'none'})") from None

    def _write(self, topic: str, timestamp_ns: int, data: bytes | bytearray | memoryview) -> None:
        self._check_open()
        connection = self._connection(topic)
        try:
            timestamp = validation.count(timestamp_ns, "timestamp_ns")
        except ValueError as exc:
            raise BagError(self.path, str(exc)) from None
        try:
            self._writer.write(connection, timestamp, data)
        except OSError as exc:
            try:
                self._writer.close()
            except (OSError, WriterError):
                pass  # the disk refused the write: the file is what it is
            kept = self._keep_incomplete()
            raise BagError(self.path, f"write failed, recording stopped: {exc}; what was "
                                      f"recorded is kept in {kept}") from None
        self._counts[topic] += 1

    def _install(self) -> None:
        """Move the finished bag to its name in one rename, after flushing it to the disk, so
        that after a crash the name holds a whole bag or none (or the old one)."""
        written = self.partial / self.path.name
        fsync_tree(written)
        if self._overwrite and self.path.exists():
            replace_bag(self.path, written)
        else:
            os.rename(written, self.path)
        fsync_directory(self.path.parent)
        shutil.rmtree(self.partial)

    def _keep_incomplete(self) -> Path:
        """Move what was recorded to ``<name>.incomplete[-N]`` beside the final name (not a
        name a reader takes for a bag, nor one that blocks the next recording); its path."""
        self._state = "aborted"
        kept = self.path.with_name(self.path.name + INCOMPLETE_SUFFIX)
        n = 1
        while kept.exists():
            n += 1
            kept = self.path.with_name(f"{self.path.name}{INCOMPLETE_SUFFIX}-{n}")
        os.rename(self.partial, kept)
        return kept

    def _discard(self) -> None:
        self._state = "aborted"
        try:
            self._writer.abort()
        except OSError:
            pass  # the storage is being thrown away; its own close errors do not matter
        shutil.rmtree(self.partial, ignore_errors=True)


def replace_bag(path: Path, new: Path) -> None:
    """Replace the bag at ``path`` by the finished bag ``new`` with one atomic rename.

    A directory cannot be renamed over a non-empty one, so the new storage file moves into the
    old bag under a fresh name, then the new metadata.yaml (naming that file) replaces the old
    one: that rename is the switch. Until it, readers see the old bag; after it, the new one. The
    old storage file is removed last.
    """
    metadata = YAML(typ="safe")
    info = metadata.load((new / "metadata.yaml").read_text())
    bag = info["rosbag2_bagfile_information"]
    old_files = [path / Path(p).name for p in metadata.load(
        (path / "metadata.yaml").read_text())["rosbag2_bagfile_information"][
        "relative_file_paths"]]
    renamed = {}
    for relative in bag["relative_file_paths"]:
        stem, suffix = os.path.splitext(Path(relative).name)
        k = 1
        while (path / f"{stem}.{k}{suffix}").exists() or \
                path / f"{stem}.{k}{suffix}" in old_files:
            k += 1
        target = f"{stem}.{k}{suffix}"
        os.rename(new / Path(relative).name, path / target)
        renamed[relative] = target
    bag["relative_file_paths"] = [renamed[p] for p in bag["relative_file_paths"]]
    for entry in bag.get("files") or []:
        entry["path"] = renamed.get(entry["path"], entry["path"])
    staged = new / "metadata.yaml"
    with staged.open("w") as stream:
        metadata.dump(info, stream)
        stream.flush()
        os.fsync(stream.fileno())
    fsync_directory(path)
    os.replace(staged, path / "metadata.yaml")
    fsync_directory(path)
    for old in old_files:
        if old.name not in renamed.values():
            old.unlink(missing_ok=True)


def write_demo_bag(path: str | PathLike[str], joint_states: JointStates,
                        info: DemoInfoData, *,
                        skeleton_frames: Sequence[SkeletonFrame] | None = None,
                        extra: Mapping[str, Sequence[tuple[int, Any]]] | None = None,
                        overwrite: bool = False) -> Path:
    """Write a complete demonstration bag from arrays (for scripts and tests).

    The bag holds /joint_states (one message per row, logged at its stamp), /skeleton when
    ``skeleton_frames`` are given (raw, logged at their stamps), the ``extra`` topics, and one
    /lff/demo_info message logged after the last of those.

    Parameters
    ----------
    path : bag directory to create
    joint_states : the samples; ``info.joints`` must all be among its names
    info : the label
    skeleton_frames : raw tracker frames of a skeleton demonstration (None or empty: none)
    extra : topic -> list of (log time [ns], type-store message), e.g. velocity commands on
        /velocity_controller/commands; the type comes from the messages
    overwrite : replace an existing bag

    Returns
    -------
    Path
        the bag directory

    Raises
    ------
    ValueError
        inconsistent input (BagError for bag-level problems)
    """
    if not isinstance(joint_states, JointStates):
        raise ValueError(f"joint_states must be a JointStates, got {type(joint_states).__name__}")
    if not isinstance(info, DemoInfoData):
        raise ValueError(f"info must be a DemoInfoData, got {type(info).__name__}")
    unknown = [joint for joint in info.joints if joint not in joint_states.names]
    if unknown:
        raise ValueError(f"info.joints {', '.join(unknown)} are not in joint_states.names "
                         f"({', '.join(joint_states.names)})")
    skeleton_frames = list(skeleton_frames or ())
    extra = dict(extra or {})
    reserved = sorted(set(extra) & {JOINT_STATES_TOPIC, SKELETON_TOPIC, DEMO_INFO_TOPIC})
    if reserved:
        raise ValueError(f"extra must not hold {', '.join(reserved)}: pass joint_states, "
                         f"skeleton_frames and info instead")

    # Every message goes in log-time order, as a live recording would have written it.
    timeline: list[tuple[int, int, str, Any]] = []
    for row, stamp in enumerate(joint_states.stamps):
        message = joint_state_message(
            joint_states.names, joint_states.positions[row],
            velocities=() if joint_states.velocities is None else joint_states.velocities[row],
            efforts=() if joint_states.efforts is None else joint_states.efforts[row],
            stamp=stamp)
        timeline.append((seconds_to_ns(stamp), len(timeline), JOINT_STATES_TOPIC, message))
    for frame in skeleton_frames:
        timeline.append((seconds_to_ns(frame.stamp), len(timeline), SKELETON_TOPIC,
                         skeleton_message(frame)))
    types: dict[str, str] = {}
    for topic, entries in extra.items():
        for timestamp, message in entries:
            types.setdefault(topic, getattr(message, "__msgtype__", ""))
            timeline.append((validation.count(timestamp, f"log time on {topic}"), len(timeline),
                             topic, message))
    timeline.sort()
    end = timeline[-1][0]

    with BagRecorder(path, overwrite=overwrite) as bag:
        bag.add_topic(JOINT_STATES_TOPIC, JOINT_STATE_TYPE)
        if skeleton_frames:
            bag.add_topic(SKELETON_TOPIC, SKELETON_TYPE)
        for topic, msgtype in types.items():
            bag.add_topic(topic, msgtype)
        bag.add_topic(DEMO_INFO_TOPIC, DEMO_INFO_TYPE, qos=QOS_LATCHED)
        for timestamp, _, topic, message in timeline:
            bag.write_message(topic, timestamp, message)
        bag.write_message(DEMO_INFO_TOPIC, end, demo_info_message(info))
    return Path(path)
