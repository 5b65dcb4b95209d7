"""The bag player: republishes a rosbag2 bag (``ros2 run lff_teach bag_player --ros-args -p
bag:=PATH``; ``ros2 bag play PATH`` runs it too).

Node ``bag_player``; parameters in config/bag_player.yaml:

- ``bag`` (required): the bag directory. A missing or damaged bag, a message type this build
  cannot import or a requested topic the bag lacks is logged as an error naming the file and the
  reason, and the player exits 2.
- ``rate`` (1.0): each message goes out when ``(log time - first log time) / rate`` has passed
  since playback started, measured against absolute deadlines (``time.perf_counter``), so
  sleeping late once does not delay everything after it. 0: no timing, as fast as the
  subscribers take them: every message goes out at once on a reliable publisher whose history
  holds the topic's whole stream, so DDS delivers every one to each reliable subscriber at that
  subscriber's pace (as far as the subscriber's own history depth allows), and the player exits
  once they are acknowledged. (Waiting for each message's acknowledgement before the next costs
  a DDS heartbeat period per message, 3 s with Fast DDS's defaults: measured.)
- ``loop`` (false): start again after the last message, until Ctrl-C.
- ``topics`` ([]: all): the topics to play.
- ``publish_clock`` (false): before each message, /clock (rosgraph_msgs/Clock, reliable, depth
  1) carries its log time, for nodes running with use_sim_time.
- ``wait_for_subscribers`` (2.0 s): before playing, wait until every played topic (and /clock)
  has a subscriber, or this long; a new publisher is not matched at once, and without the wait
  a subscriber that is already running would miss the first messages. 0: no wait.
- ``start_delay`` (1.0 s): then this much more. Discovery is not symmetric: a publisher can see
  its subscriber before the subscriber has matched the publisher, and what is sent in between
  is lost to it (measured on this 2-core machine: 350 ms, and more than 0.5 s once; the gap
  depends on when Fast DDS's discovery heartbeats go out, so no delay can promise a match).

Each topic is published with its recorded type and the QoS its recorded publishers offered
(/lff/demo_info transient local, for example), the serialised bytes as they are in the bag. When
done (not looping) the player waits until reliable subscribers have acknowledged everything (at
most ``FLUSH_TIMEOUT_S``; acknowledgements come with Fast DDS's heartbeats, every 3 s by
default), logs what it played and exits 0.
"""
from __future__ import annotations

import importlib
import sys
import time
from collections import Counter
from typing import Any

import numpy as np
import rclpy
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.time import Time
from rosgraph_msgs.msg import Clock

from lff_common.bags import BagError
from lff_common.outcome import ExitCode
from lff_common.ros.parameters import declare_parameters
from lff_common.ros.startup import start_node
from lff_teach.config import BAG_PLAYER
from lff_teach.playback import Playlist, PlayedTopic, load_playlist

CLOCK_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE)
#: Longest single sleep: how soon the player notices a shutdown (Ctrl-C) while waiting.
POLL_S = 0.05
#: How long the player waits at the end for reliable subscribers to acknowledge: more than one
#: heartbeat period of Fast DDS (3 s by default), which is when subscribers acknowledge.
FLUSH_TIMEOUT_S = 5.0


def message_class(msgtype: str) -> Any:
    """The generated Python class of ``pkg/msg/Name``.

    Raises
    ------
    ValueError
        not a ``pkg/msg/Name`` name, or not importable in this build
    """
    parts = msgtype.split("/")
    if len(parts) != 3 or parts[1] != "msg" or not all(parts):
        raise ValueError(f"message type {msgtype!r} is not of the form pkg/msg/Name")
    try:
        return getattr(importlib.import_module(f"{parts[0]}.msg"), parts[2])
    except (ImportError, AttributeError):
        raise ValueError(f"message type {msgtype} is not available in this build (is its "
                         f"package built and sourced?)") from None


def qos_profile(topic: PlayedTopic, burst: int = 0) -> QoSProfile:
    """The rclpy QoS of a played topic.

    Parameters
    ----------
    topic : the topic and its recorded QoS
    burst : rate 0: the number of messages sent at once; the publisher is then reliable with
        a history that holds them all
    """
    return QoSProfile(
        depth=max(topic.depth, burst),
        reliability=(ReliabilityPolicy.RELIABLE if burst or topic.reliable
                     else ReliabilityPolicy.BEST_EFFORT),
        durability=(DurabilityPolicy.TRANSIENT_LOCAL if topic.transient_local
                    else DurabilityPolicy.VOLATILE))


class BagPlayer(Node):
    """The player's parameters; :meth:`play` does the work (in the calling thread: publishing
    needs no executor).

    Raises
    ------
    ValueError, rclpy.exceptions.ParameterException
        an invalid parameter (the message names it)
    """

    def __init__(self) -> None:
        super().__init__(BAG_PLAYER.node)
        c = self.config = declare_parameters(self, BAG_PLAYER)
        self.bag, self.rate, self.loop, self.topics = c.bag, c.rate, c.loop, list(c.topics)
        self.publish_clock = c.publish_clock
        self.wait_for_subscribers, self.start_delay = c.wait_for_subscribers, c.start_delay
        self.published = 0
        if not self.bag:
            raise ValueError("parameter bag is required: -p bag:=PATH (a rosbag2 directory)")

    def play(self) -> int:
        """Play the bag (once, or until shutdown when looping); the exit status."""
        log = self.get_logger()
        try:
            playlist = load_playlist(self.bag, self.topics)
            counts = Counter(playlist.topic_names) if self.rate == 0 else Counter()
            publishers = {name: self.create_publisher(message_class(topic.msgtype), name,
                                                      qos_profile(topic, counts[name]))
                          for name, topic in playlist.topics.items()}
        except ValueError as exc:  # BagError or an unknown message type
            log.error(str(exc) if isinstance(exc, BagError) else f"{self.bag}: {exc}")
            return ExitCode.NOT_DONE
        clock = self.create_publisher(Clock, "/clock", CLOCK_QOS) if self.publish_clock else None
        self._await_subscribers([*publishers.values(), *([clock] if clock else [])])
        self._sleep_until(time.perf_counter() + self.start_delay)
        log.info(f"playing {playlist.path}: {len(playlist)} messages on "
                 f"{', '.join(playlist.topics)} over {playlist.span:.3f} s at rate "
                 f"{self.rate:g}{' (no timing: all at once)' if self.rate == 0 else ''}"
                 f"{', looping' if self.loop else ''}")
        offsets = playlist.offsets(self.rate)
        passes = 0
        complete = False
        began = time.perf_counter()
        try:
            while self._play_once(playlist, offsets, publishers, clock):
                passes += 1
                complete = not self.loop
                if complete:
                    break
        except KeyboardInterrupt:
            pass  # Ctrl-C: stop where we are
        elapsed = time.perf_counter() - began
        if not complete:
            # Printed, not logged: after Ctrl-C the context is gone and /rosout with it.
            print(f"bag_player: stopped: {self.published} messages, {passes} full pass(es), "
                  f"{elapsed:.3f} s", file=sys.stderr, flush=True)
            return ExitCode.DONE
        deadline = time.monotonic() + FLUSH_TIMEOUT_S
        acknowledged = all([publisher.wait_for_all_acked(
            Duration(seconds=max(deadline - time.monotonic(), 0.0)))
            for publisher in publishers.values()])  # a list: wait on every one
        log.info(f"done: {self.published} messages in {passes} pass(es), {elapsed:.3f} s; "
                 f"{'all' if acknowledged else 'not all'} acknowledged by the subscribers")
        return ExitCode.DONE

    def _await_subscribers(self, publishers: list[Publisher]) -> None:
        deadline = time.monotonic() + self.wait_for_subscribers
        while (self.context.ok() and time.monotonic() < deadline
               and not all(p.get_subscription_count() > 0 for p in publishers)):
            time.sleep(0.01)

    def _play_once(self, playlist: Playlist, offsets: np.ndarray,
                   publishers: dict[str, Publisher],
                   clock: Publisher | None) -> bool:
        """One pass over the bag, counted in ``published``; False when shut down during it."""
        start = time.perf_counter()
        for index, (offset, topic, payload) in enumerate(
                zip(offsets, playlist.topic_names, playlist.payloads)):
            if not self._sleep_until(start + offset):
                return False
            if clock is not None:
                clock.publish(Clock(clock=Time(nanoseconds=int(playlist.times_ns[index]))
                                    .to_msg()))
            publishers[topic].publish(payload)
            self.published += 1
        return True

    def _sleep_until(self, deadline: float) -> bool:
        """Sleep until ``deadline`` (perf_counter time); False when shut down meanwhile."""
        while (remaining := deadline - time.perf_counter()) > 0.0:
            if not self.context.ok():
                return False
            time.sleep(min(remaining, POLL_S))
        return self.context.ok()


def main(args: list[str] | None = None) -> int:
    rclpy.init(args=args)
    node = start_node(BAG_PLAYER.node, BagPlayer)
    if node is None:
        return ExitCode.NOT_DONE
    try:
        return node.play()
    except KeyboardInterrupt:
        return ExitCode.DONE
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
