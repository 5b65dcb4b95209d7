"""rclpy QoS profiles of the project's :class:`~lff_common.interfaces.Qos` descriptions."""
from __future__ import annotations

from functools import lru_cache

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from lff_common.interfaces import Qos


@lru_cache(maxsize=None)
def profile(spec: Qos) -> QoSProfile:
    """The keep-last rclpy profile of ``spec``."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=spec.depth,
        reliability=ReliabilityPolicy.RELIABLE if spec.reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if spec.latched else DurabilityPolicy.VOLATILE)
