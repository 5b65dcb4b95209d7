"""The rosbags type store of ROS 2 Jazzy with the lff_msgs interfaces added.

rosbags serialises messages itself (no rclpy); it learns lff_msgs' types from the .msg files
that the lff_msgs package installs to its share directory.
"""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from ament_index_python.packages import get_package_share_directory
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore


def lff_msgs_share() -> Path:
    """lff_msgs' installed share directory (holds msg/*.msg)."""
    return Path(get_package_share_directory("lff_msgs"))


@lru_cache(maxsize=1)
def typestore() -> Typestore:
    """Jazzy's standard types plus every lff_msgs message (``lff_msgs/msg/<Name>``)."""
    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for path in sorted((lff_msgs_share() / "msg").glob("*.msg")):
        types.update(get_types_from_msg(path.read_text(), f"lff_msgs/msg/{path.stem}"))
    store.register(types)
    return store
