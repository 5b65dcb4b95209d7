"""Test-run environment shared by every test: DDS on loopback, a fresh ROS domain per run, Ray
quiet and on loopback.

Set before any test imports rclpy or ray or starts a node, so the whole run, and every node
process and Ray cluster it starts, stays on this machine and cannot meet another run's nodes.
"""
import os
import random
from pathlib import Path

ROOT = Path(__file__).resolve().parent


def pytest_configure(config):
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(ROOT / "config" / "fastdds_localhost.xml")
    os.environ["RMW_IMPLEMENTATION"] = "rmw_fastrtps_cpp"
    os.environ["ROS_DOMAIN_ID"] = str(run_domain_id())
    # Ray (lff_experiments): no usage statistics; its node address stays 127.0.0.1.
    os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
    os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"
    config.stash["ros_domain_id"] = os.environ["ROS_DOMAIN_ID"]


def run_domain_id() -> int:
    """A fresh ROS domain for this run, and one of its own for each pytest-xdist worker.

    Fast DDS's port mapping allows domains 0..232 on Linux; this stays low. The controller of
    a ``-n N`` run draws a base and hands it to its workers in the environment (they start
    after it is configured); worker gw<i> takes base + i, so no two workers' nodes meet.
    """
    worker = os.environ.get("PYTEST_XDIST_WORKER")
    if worker is None:
        base = random.SystemRandom().randint(1, 100)
        os.environ["LFF_TEST_DOMAIN_BASE"] = str(base)
        return base
    return int(os.environ["LFF_TEST_DOMAIN_BASE"]) + int(worker.removeprefix("gw"))


def pytest_report_header(config):
    return (f"ROS_DOMAIN_ID={os.environ['ROS_DOMAIN_ID']} (fresh for this run), "
            f"ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, Fast DDS profile: loopback only, "
            f"Ray: no usage stats, node on 127.0.0.1")
