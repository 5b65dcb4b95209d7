"""Labelling trials from a person: the prompt and the client of the trial manager's
``~/label_trial`` and ``~/pending_label`` (used by ``ros2 run lff_learner label`` and the demo)."""
from __future__ import annotations

import math
import threading
from typing import Callable

from rclpy.node import Node

from lff_common import interfaces
from lff_common.ros.calls import call
from lff_common.ros.qos import profile
from lff_msgs.msg import TrialOutcome
from lff_msgs.srv import LabelTrial

GRADES = {"better": 1, "b": 1, "+": 1, "no change": 0, "same": 0, "n": 0, "": 0,
          "worse": -1, "w": -1, "-": -1}


def describe(pending: TrialOutcome) -> str:
    verdict = "success" if pending.success else f"failure ({pending.failure_mode or '?'})"
    reward = "" if math.isnan(pending.reward) else f", reward {pending.reward:.3f}"
    return f"trial {pending.trial_id} of {pending.task} ended; the sim says {verdict}{reward}"


def prompt_label(pending: TrialOutcome, ask: Callable[[str], str] = input,
                 say: Callable[[str], None] = print) -> LabelTrial.Request:
    """Ask a person for the label of a pending trial (blocking on ``ask``)."""
    say(describe(pending))
    while True:
        answer = ask("  success? [y/n] ").strip().lower()
        if answer in ("y", "yes", "n", "no"):
            break
        say("  please answer y or n")
    while True:
        grade = ask("  compared with the previous trial: [b]etter, [n]o change, [w]orse "
                    "(Enter: no change) ").strip().lower()
        if grade in GRADES:
            break
        say("  please answer b, n or w")
    note = ask("  a note (Enter: none) ").strip()
    return LabelTrial.Request(trial_id=pending.trial_id, success=answer.startswith("y"),
                              grade=GRADES[grade], reward=math.nan, note=note)


class LabelClient:
    """Client side of ~/label_trial and ~/pending_label of one trial manager."""

    def __init__(self, node: Node, manager: str = "/trial_manager") -> None:
        self.node = node
        self.client = node.create_client(LabelTrial, f"{manager}/label_trial")
        self.pending: TrialOutcome | None = None
        self.arrived = threading.Event()
        node.create_subscription(TrialOutcome, f"{manager}/pending_label", self._on_pending,
                                 profile(interfaces.STATUS_QOS))

    def _on_pending(self, msg: TrialOutcome) -> None:
        self.pending = msg
        self.arrived.set()

    def send(self, request: LabelTrial.Request, timeout: float = 10.0) -> LabelTrial.Response:
        """Send a label; PeerError when the trial manager is not there or does not answer."""
        return call(self.client, request, timeout)
