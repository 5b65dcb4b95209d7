"""What the bag player plays, without ROS: a bag's messages as raw CDR bytes with their times,
and each topic's type and publisher QoS.

The whole bag is checked before anything is played: :func:`lff_common.bags.read_bag` decodes
every selected message (so a truncated or corrupt MCAP file, a well-known topic of the wrong
type or a damaged payload is a :class:`~lff_common.bags.BagError` naming the file and the
reason), then the raw bytes are read into memory (demonstration and trial bags are megabytes).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from os import PathLike
from pathlib import Path

import numpy as np
from rosbags.interfaces import ConnectionExtRosbag2, Qos, QosDurability, QosReliability

from lff_common.bags import BagError, read_bag
from lff_common.bags.messages import NANOSECONDS
from lff_common.bags.reader import open_reader

#: rclcpp's default publisher depth, for topics whose bag records no QoS.
DEFAULT_DEPTH = 10


@dataclass(frozen=True)
class PlayedTopic:
    """A topic to play: its type and the QoS to publish it with (what the recorded publishers
    offered: reliable only if every one was, transient local only if every one was).

    Attributes
    ----------
    name : topic name
    msgtype : ROS 2 type, e.g. ``"sensor_msgs/msg/JointState"``
    reliable : reliable rather than best effort
    transient_local : latched (late subscribers get the last ``depth`` messages)
    depth : keep-last history depth, >= 1
    """

    name: str
    msgtype: str
    reliable: bool = True
    transient_local: bool = False
    depth: int = DEFAULT_DEPTH


@dataclass(frozen=True, eq=False)
class Playlist:
    """A bag's messages in log-time order.

    Attributes
    ----------
    path : the bag directory
    topics : topic name -> :class:`PlayedTopic`, for the topics played
    times_ns : (N,) int64 log times [ns], non-decreasing
    topic_names : (N,) the topic of each message
    payloads : (N,) the serialised messages (CDR)
    """

    path: Path
    topics: dict[str, PlayedTopic]
    times_ns: np.ndarray
    topic_names: list[str]
    payloads: list[bytes]

    def __len__(self) -> int:
        return len(self.payloads)

    @property
    def span(self) -> float:
        """Bag time from the first to the last message [s]."""
        return float(self.times_ns[-1] - self.times_ns[0]) / NANOSECONDS

    def offsets(self, rate: float) -> np.ndarray:
        """When each message is due [s] after playback starts, at ``rate`` x the bag's speed.

        Parameters
        ----------
        rate : > 0 scales the bag's timing; 0 means "no timing" (every offset 0)

        Returns
        -------
        ndarray, shape (N,)

        Raises
        ------
        ValueError
            ``rate`` negative or not finite
        """
        if isinstance(rate, bool) or not np.isfinite(rate) or rate < 0.0:
            raise ValueError(f"rate must be a finite number >= 0, got {rate!r}")
        if rate == 0.0:
            return np.zeros(len(self))
        return (self.times_ns - self.times_ns[0]) / NANOSECONDS / rate


def publisher_qos(profiles: Sequence[Qos]) -> tuple[bool, bool, int]:
    """(reliable, transient_local, depth) for a topic recorded with these offered profiles.

    No profile (a bag from another writer): rclcpp's default, reliable, volatile, depth 10.
    """
    if not profiles:
        return True, False, DEFAULT_DEPTH
    reliable = all(p.reliability != QosReliability.BEST_EFFORT for p in profiles)
    latched = all(p.durability == QosDurability.TRANSIENT_LOCAL for p in profiles)
    depth = max(p.depth for p in profiles) or DEFAULT_DEPTH  # 0: keep-all or unset
    return reliable, latched, depth


def load_playlist(path: str | PathLike[str], topics: Sequence[str] = ()) -> Playlist:
    """Read the messages to play.

    Parameters
    ----------
    path : the bag directory
    topics : play only these (empty: every topic)

    Returns
    -------
    Playlist

    Raises
    ------
    BagError
        everything :func:`lff_common.bags.read_bag` rejects; a requested topic the bag does not
        have; a topic recorded with two types; no message to play
    """
    path = Path(path)
    wanted = list(dict.fromkeys(topics))
    contents = read_bag(path, topics=wanted or None)
    missing = [topic for topic in wanted if topic not in contents.topics]
    if missing:
        raise BagError(path, f"topics not in the bag: {', '.join(missing)} (bag has: "
                             f"{', '.join(contents.topics) or 'none'})")
    with open_reader(path) as (reader, _):
        connections = [c for c in reader.connections if not wanted or c.topic in wanted]
        played: dict[str, PlayedTopic] = {}
        for connection in connections:
            known = played.get(connection.topic)
            if known is not None and known.msgtype != connection.msgtype:
                raise BagError(path, f"topic {connection.topic} was recorded with two types, "
                                     f"{known.msgtype} and {connection.msgtype}")
            ext = connection.ext
            profiles = ext.offered_qos_profiles if isinstance(ext, ConnectionExtRosbag2) else []
            played[connection.topic] = PlayedTopic(connection.topic, connection.msgtype,
                                                   *publisher_qos(profiles))
        messages = list(reader.messages(connections=connections)) if connections else []
    if not messages:
        raise BagError(path, f"no messages to play on {', '.join(played) or 'any topic'}")
    return Playlist(path=path, topics=played,
                    times_ns=np.array([timestamp for _, timestamp, _ in messages], dtype=np.int64),
                    topic_names=[connection.topic for connection, _, _ in messages],
                    payloads=[bytes(data) for _, _, data in messages])
