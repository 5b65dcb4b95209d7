"""Read rosbag2 bags back, validating everything: the path, metadata.yaml, the MCAP file, the
topics' types and every message the demonstration view turns into arrays."""
from __future__ import annotations

from collections.abc import Iterable, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import Any, Iterator

import numpy as np
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.rosbag2 import ReaderError
from rosbags.serde import SerdeError
from rosbags.typesys import TypesysError
from rosbags.typesys.store import Typestore
from ruamel.yaml import YAML
from ruamel.yaml.error import YAMLError

from lff_common import validation
from lff_common.bags.errors import BagError
from lff_common.bags.layout import (DEMO_INFO_TOPIC, JOINT_STATES_TOPIC, ROSBAG2_VERSION,
                                   SKELETON_TOPIC, TOPIC_TYPES)
from lff_common.bags.messages import NANOSECONDS, demo_info_data, skeleton_frame, time_seconds
from lff_common.bags.records import DemoInfoData, JointStates, SkeletonFrame
from lff_common.bags.typestore import typestore

#: One topic's messages: (log time [ns], decoded message), in log-time order.
Messages = list[tuple[int, Any]]


@dataclass(frozen=True, eq=False)
class BagContents:
    """Every decoded message of a bag, per topic.

    Attributes
    ----------
    path : the bag directory
    topics : topic -> message type, for every topic in metadata.yaml (also those with no
        messages)
    messages : topic -> list of (log time [ns], message) in log-time order; messages are
        rosbags type-store instances decoded with the bag's own definitions
    """

    path: Path
    topics: dict[str, str]
    messages: dict[str, Messages]

    def on(self, topic: str, msgtype: str | None = None) -> Messages:
        """The messages on ``topic``, at least one, checked to have ``msgtype``.

        Raises
        ------
        BagError
            the topic has no messages or another type
        """
        have = self.topics.get(topic)
        if msgtype is not None and have is not None and have != msgtype:
            raise BagError(self.path, f"topic {topic} has type {have}, expected {msgtype}")
        if not self.messages.get(topic):
            listed = ", ".join(f"{name} ({len(self.messages.get(name, []))})"
                               for name in self.topics) or "none"
            raise BagError(self.path, f"no messages on {topic} (bag has: {listed})")
        return self.messages[topic]


@dataclass(frozen=True, eq=False)
class DemoBag:
    """A demonstration (or trial) bag as the learner uses it.

    Attributes
    ----------
    path : the bag directory
    info : the /lff/demo_info label (the latest if there are several); None when the bag has
        none, the caller decides whether that is an error
    joint_states : /joint_states as arrays, sorted by stamp; columns are the joints named in
        every message, in the first message's order (stamps from the header, the log time where
        a header stamp is zero)
    skeleton : /skeleton frames (raw), empty for a kinesthetic demonstration
    other : every other topic (e.g. /velocity_controller/commands, /lff/trial_outcome):
        topic -> list of (log time [ns], decoded message)
    sparse_joints : joints named in only some /joint_states messages (left out of
        ``joint_states``) -> the number of messages naming them
    """

    path: Path
    info: DemoInfoData | None
    joint_states: JointStates
    skeleton: list[SkeletonFrame]
    other: dict[str, Messages]
    sparse_joints: dict[str, int]

    def select(self, joints: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
        """Stamps and positions of ``joints``, in the requested order.

        Parameters
        ----------
        joints : joint names (the order of the returned columns)

        Returns
        -------
        stamps : (T,) [s]
        positions : (T, len(joints))

        Raises
        ------
        BagError
            a joint is not in every /joint_states message; the message names the missing
            joints and the joints the bag has
        ValueError
            ``joints`` empty or repeating a name
        """
        wanted = validation.names(joints, "joints")
        have = self.joint_states.names
        missing = [joint for joint in wanted if joint not in have]
        if missing:
            detail = "".join(f"; {joint} is in only {self.sparse_joints[joint]} of "
                             f"{len(self.joint_states)} messages"
                             for joint in missing if joint in self.sparse_joints)
            raise BagError(self.path, f"joints missing: {', '.join(missing)} "
                                      f"(bag has: {', '.join(have)}{detail})")
        columns = [have.index(joint) for joint in wanted]
        return self.joint_states.stamps.copy(), self.joint_states.positions[:, columns]


def read_bag(path: str | PathLike[str], *, topics: Iterable[str] | None = None) -> BagContents:
    """Decode a rosbag2 bag (MCAP storage).

    Parameters
    ----------
    path : the bag directory (holding metadata.yaml)
    topics : decode only these topics (all when None); the others still appear in
        ``BagContents.topics``

    Returns
    -------
    BagContents

    Raises
    ------
    BagError
        the path does not exist or is not a rosbag2 directory, metadata.yaml is unreadable, the
        MCAP file is missing, truncated or corrupt, a well-known topic (/joint_states,
        /skeleton, /lff/demo_info, /lff/trial_outcome) has the wrong type or a definition that
        differs from this build's, or a message cannot be decoded
    """
    path = Path(path)
    wanted = None if topics is None else set(topics)
    with open_reader(path) as (reader, storage_file):
        declared = {conn.topic: conn.msgtype for conn in reader.connections}
        _check_types(path, reader)
        connections = [conn for conn in reader.connections
                       if wanted is None or conn.topic in wanted]
        messages: dict[str, Messages] = {topic: [] for topic in declared
                                          if wanted is None or topic in wanted}
        try:
            # rosbags reads every topic when given no connections: skip that case instead.
            stream = reader.messages(connections=connections) if connections else ()
            for connection, timestamp, data in stream:
                entries = messages[connection.topic]
                try:
                    message = decode_cdr(reader.typestore, data, connection.msgtype)
                except Exception as exc:  # a damaged payload can fail the decoder any way
                    raise BagError(path, f"message {len(entries)} on {connection.topic} cannot "
                                         f"be decoded as {connection.msgtype}: "
                                         f"{_describe(exc)}") from None
                entries.append((timestamp, message))
        except BagError:
            raise
        except Exception as exc:  # likewise a damaged file can fail rosbags' MCAP parser
            raise BagError(path, f"truncated or corrupt MCAP file: {storage_file}: "
                                 f"{_describe(exc)}") from None
    for entries in messages.values():
        entries.sort(key=lambda entry: entry[0])
    return BagContents(path=path, topics=declared, messages=messages)


def read_demo_bag(path: str | PathLike[str]) -> DemoBag:
    """Read a demonstration or trial bag into arrays.

    Parameters
    ----------
    path : the bag directory

    Returns
    -------
    DemoBag

    Raises
    ------
    BagError
        everything :func:`read_bag` rejects, no messages on /joint_states, a /joint_states
        message whose arrays disagree with its names or hold non-finite positions, an invalid
        /lff/demo_info or /skeleton message
    """
    contents = read_bag(path)
    path = contents.path
    joint_states, sparse = _joint_states(path, contents.on(JOINT_STATES_TOPIC,
                                                           TOPIC_TYPES[JOINT_STATES_TOPIC]))
    info = None
    if contents.messages.get(DEMO_INFO_TOPIC):
        try:
            info = demo_info_data(contents.messages[DEMO_INFO_TOPIC][-1][1])
        except (ValueError, AttributeError) as exc:
            raise BagError(path, f"invalid {DEMO_INFO_TOPIC} message: {exc}") from None
    skeleton = []
    for index, (timestamp, message) in enumerate(contents.messages.get(SKELETON_TOPIC, [])):
        try:
            skeleton.append(skeleton_frame(message, timestamp))
        except (ValueError, AttributeError) as exc:
            raise BagError(path, f"invalid {SKELETON_TOPIC} message {index}: {exc}") from None
    other = {topic: entries for topic, entries in contents.messages.items()
             if topic not in (JOINT_STATES_TOPIC, DEMO_INFO_TOPIC, SKELETON_TOPIC)}
    return DemoBag(path=path, info=info, joint_states=joint_states, skeleton=skeleton,
                         other=other, sparse_joints=sparse)


def decode_cdr(store: Typestore, data: bytes | memoryview, msgtype: str) -> Any:
    """A CDR payload decoded with ``store``'s definition of ``msgtype``.

    Unlike ``Typestore.deserialize_cdr``, bytes left after the message are accepted: rclpy's
    Fast CDR sizes its buffers with the alignment padding of empty sequences, so a JointState
    with empty velocity and effort arrays, as real publishers send them, ends in 8 bytes of
    padding that rosbags' strict size check refuses.

    Raises
    ------
    SerdeError
        not a CDR encapsulation
    Exception
        a payload that ends early or holds invalid values fails the generated decoder with
        whatever it hits (struct.error, UnicodeDecodeError, IndexError, ...)
    """
    view = memoryview(data)
    if len(view) < 4 or bytes(view[:2]) not in (b"\x00\x00", b"\x00\x01"):
        raise SerdeError("not a CDR payload (invalid encapsulation header)")
    msgdef = store.get_msgdef(msgtype)
    decode = msgdef.deserialize_cdr_le if view[1] else msgdef.deserialize_cdr_be
    message, _ = decode(view[4:], 0, msgdef.cls, store)
    return message


@contextmanager
def open_reader(path: Path) -> Iterator[tuple[AnyReader, str]]:
    """An open AnyReader on the bag at ``path`` and the name of its MCAP file; every failure to
    open it is a BagError."""
    if not path.exists():
        raise BagError(path, "does not exist")
    if not path.is_dir():
        raise BagError(path, "not a rosbag2 directory (a file, not a directory)")
    metadata_path = path / "metadata.yaml"
    if not metadata_path.is_file():
        raise BagError(path, "not a rosbag2 directory (no metadata.yaml)")
    storage_file = _storage_file(path, metadata_path)
    reader = AnyReader([path], default_typestore=typestore())
    try:
        reader.open()
    except Exception as exc:  # a damaged file can fail rosbags' parsers in any way
        text = _describe(exc)
        if "metadata" in text.lower():
            raise BagError(path, f"corrupt metadata.yaml: {text}") from None
        if "hash mismatch" in text:
            raise BagError(path, f"a message definition does not match its type hash: "
                                 f"{text}") from None
        raise BagError(path, f"truncated or corrupt MCAP file: {storage_file}: {text}") from None
    try:
        yield reader, storage_file
    finally:
        reader.close()


def _describe(exc: Exception) -> str:
    """An exception as one line: rosbags' own errors by message, others with their type."""
    if isinstance(exc, (AnyReaderError, ReaderError, SerdeError, TypesysError)):
        return str(exc)
    return f"{type(exc).__name__}: {exc}"


def _storage_file(path: Path, metadata_path: Path) -> str:
    """The one MCAP file metadata.yaml names, checked to exist."""
    try:
        metadata = YAML(typ="safe").load(metadata_path.read_text())
        info = metadata["rosbag2_bagfile_information"]
        storage = info["storage_identifier"]
        files = list(info["relative_file_paths"])
        version = int(info["version"])
    except (OSError, UnicodeDecodeError, YAMLError, KeyError, TypeError, ValueError) as exc:
        raise BagError(path, f"corrupt metadata.yaml: {type(exc).__name__}: {exc}") from None
    if version > ROSBAG2_VERSION:
        raise BagError(path, f"rosbag2 version {version} is newer than this reader's "
                             f"({ROSBAG2_VERSION})")
    if storage != "mcap":
        raise BagError(path, f"storage is {storage!r}, expected 'mcap'")
    if not files:
        raise BagError(path, "no .mcap file (metadata.yaml lists none)")
    missing = [name for name in files if not (path / Path(name).name).is_file()]
    if missing:
        raise BagError(path, f"no .mcap file: {', '.join(missing)} is missing")
    return ", ".join(files)


def _check_types(path: Path, reader: AnyReader) -> None:
    store = typestore()
    for connection in reader.connections:
        expected = TOPIC_TYPES.get(connection.topic)
        if expected is None:
            continue
        if connection.msgtype != expected:
            raise BagError(path, f"topic {connection.topic} has type {connection.msgtype}, "
                                 f"expected {expected}")
        build = store.hash_rihs01(expected)
        if connection.digest and connection.digest != build:
            raise BagError(path, f"topic {connection.topic}: the bag's {expected} definition "
                                 f"differs from this build's (type hash {connection.digest}, "
                                 f"expected {build})")


def _joint_states(path: Path, entries: Messages) -> tuple[JointStates, dict[str, int]]:
    """/joint_states messages as a :class:`JointStates` plus the joints not in every message."""
    names = []
    for index, (_, message) in enumerate(entries):
        joints = list(message.name)
        size = len(joints)
        if len(set(joints)) != size:
            raise BagError(path, f"{JOINT_STATES_TOPIC} message {index} repeats a joint name: "
                                 f"{', '.join(joints)}")
        for field, values, optional in (("position", message.position, False),
                                        ("velocity", message.velocity, True),
                                        ("effort", message.effort, True)):
            if len(values) != size and not (optional and len(values) == 0):
                raise BagError(path, f"{JOINT_STATES_TOPIC} message {index} has {size} names "
                                     f"but {len(values)} {field} values")
        names.append(joints)
    counts: dict[str, int] = {}
    for joints in names:
        for joint in joints:
            counts[joint] = counts.get(joint, 0) + 1
    common = [joint for joint in names[0] if counts[joint] == len(entries)]
    sparse = {joint: n for joint, n in counts.items() if n < len(entries)}
    if not common:
        raise BagError(path, f"no joint is named in every {JOINT_STATES_TOPIC} message "
                             f"(named: {', '.join(counts)})")

    stamps = np.empty(len(entries))
    fields = {name: np.empty((len(entries), len(common))) for name in
              ("position", "velocity", "effort")}
    recorded = {"velocity": True, "effort": True}
    for row, ((timestamp, message), joints) in enumerate(zip(entries, names)):
        stamps[row] = time_seconds(message.header.stamp) or timestamp / NANOSECONDS
        columns = (slice(None) if joints == common
                   else [joints.index(joint) for joint in common])
        fields["position"][row] = np.asarray(message.position)[columns]
        for name in recorded:
            values = np.asarray(getattr(message, name))
            if values.size:
                fields[name][row] = values[columns]
            else:
                recorded[name] = False
    bad = ~np.isfinite(fields["position"])
    if bad.any():
        row, column = np.argwhere(bad)[0]
        raise BagError(path, f"{JOINT_STATES_TOPIC} message {row} has a non-finite position "
                             f"for {common[column]}")
    order = np.argsort(stamps, kind="stable")
    arrays = {name: (fields[name][order]
                     if recorded.get(name, True) and np.isfinite(fields[name]).all() else None)
              for name in fields}
    return JointStates(names=common, stamps=stamps[order], positions=arrays["position"],
                       velocities=arrays["velocity"], efforts=arrays["effort"]), sparse
