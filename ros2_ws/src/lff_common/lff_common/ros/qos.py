"""rclpy QoS profiles of the project's :class:`~lff_common.interfaces.Qos` descriptions."""
from __future__ import annotations

from dataclasses import replace
from functools import lru_cache
from typing import Any, Sequence

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from lff_common.interfaces import Qos


@lru_cache(maxsize=None)
def profile(spec: Qos) -> QoSProfile:
    """The keep-last rclpy profile of ``spec``."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=spec.depth,
        reliability=ReliabilityPolicy.RELIABLE if spec.reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if spec.latched else DurabilityPolicy.VOLATILE)


def recording_qos(spec: Qos, publishers: Sequence[Any]) -> tuple[Qos, str]:
    """The QoS a recorder subscribes a topic with, given the publishers on it now.

    Like rosbag2's adaptive QoS: reliable when every publisher offers reliable (a reliable
    writer then resends what a stalled reader missed while it is still in the writer's
    history), best effort otherwise, so that a best-effort publisher still matches (a reliable
    subscription does not match one). With no publisher yet nothing says that reliable would
    match: best effort. A recorder chooses again when the publishers change (between takes).

    Parameters
    ----------
    spec : the recorder's QoS; its depth and durability are kept, its reliability is chosen
    publishers : the topic's publishers, as ``Node.get_publishers_info_by_topic`` lists them
        (anything with ``qos_profile.reliability``)

    Returns
    -------
    Qos
        ``spec``, reliable or best effort
    str
        why, for the log: ``"1 publisher, all reliable"``, ``"2 publishers, 1 best effort"``
        or ``"no publisher yet"``
    """
    if not publishers:
        return replace(spec, reliable=False), "no publisher yet"
    # Anything but RELIABLE (best effort, an unknown policy) might not match a reliable reader.
    best_effort = sum(p.qos_profile.reliability != ReliabilityPolicy.RELIABLE
                      for p in publishers)
    count = f"{len(publishers)} publisher{'s' if len(publishers) > 1 else ''}"
    if best_effort:
        return replace(spec, reliable=False), f"{count}, {best_effort} best effort"
    return replace(spec, reliable=True), f"{count}, all reliable"
