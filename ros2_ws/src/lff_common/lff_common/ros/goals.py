"""Sending an action goal so that it is neither lost nor run twice while discovery settles."""
from __future__ import annotations

import threading
import time
import uuid
from typing import Any, Callable

from action_msgs.msg import GoalStatus, GoalStatusArray
from rclpy.action import ActionClient
from rclpy.action.client import ClientGoalHandle
from rclpy.executors import Executor
from rclpy.node import Node
from rclpy.qos import qos_profile_action_status_default
from unique_identifier_msgs.msg import UUID

from lff_common.ros.spinning import on_executor

_KNOWN = (GoalStatus.STATUS_ACCEPTED, GoalStatus.STATUS_EXECUTING, GoalStatus.STATUS_CANCELING,
          GoalStatus.STATUS_SUCCEEDED, GoalStatus.STATUS_CANCELED, GoalStatus.STATUS_ABORTED)


class GoalSender:
    """An action client whose :meth:`send` survives the discovery race of a fresh graph.

    ``wait_for_server`` only says that this side has discovered the server. Until the server
    has discovered this client too, Fast DDS loses what crosses: a request reaching a volatile
    reader that does not know its writer yet is never delivered, and a response the server
    cannot match within 100 ms is dropped ("failed to send response (timeout)") while the goal
    runs. :meth:`send` therefore sends the same goal (same UUID) again, after 2 s, doubling,
    until an answer comes. The server rejects a UUID it already holds, so a goal runs at most
    once; a rejected resend whose UUID the server's status lists is the first copy running,
    and its handle is returned as accepted.

    Parameters
    ----------
    node : the client's node, spun by ``executor`` in another thread
    executor : the executor spinning ``node``
    action_type, name : the action's type and name (e.g. RunSession, /trial_manager/run_session)
    """

    def __init__(self, node: Node, executor: Executor, action_type: Any, name: str) -> None:
        self._node, self._executor, self._type, self._name = node, executor, action_type, name
        self.client = ActionClient(node, action_type, name)

    def wait_for_server(self, timeout_sec: float) -> bool:
        return self.client.wait_for_server(timeout_sec=timeout_sec)

    def send(self, goal: Any, *, feedback_callback: Callable[[Any], None] | None = None,
             timeout: float = 30.0, resend_after: float = 2.0) -> ClientGoalHandle | None:
        """Send ``goal``; its handle once the server answered, or None after ``timeout`` s."""
        goal_id = UUID(uuid=list(uuid.uuid4().bytes))
        listed = threading.Event()
        status = self._node.create_subscription(
            GoalStatusArray, f"{self._name}/_action/status",
            lambda msg: listed.set() if _lists(msg, goal_id) else None,
            qos_profile_action_status_default)
        try:
            answered = threading.Event()
            futures = []
            deadline = time.monotonic() + timeout
            wait = resend_after
            while time.monotonic() < deadline:
                future = on_executor(self._executor, self.client.send_goal_async, goal,
                                     feedback_callback=feedback_callback, goal_uuid=goal_id)
                future.add_done_callback(lambda _f: answered.set())
                futures.append(future)
                answered.wait(min(wait, max(deadline - time.monotonic(), 0.0)))
                handles = [f.result() for f in futures if f.done()]
                accepted = [h for h in handles if h.accepted]
                if accepted:
                    return accepted[0]
                if handles:
                    if len(futures) > 1 and listed.wait(5.0):
                        return self._adopt(goal_id, handles[0])
                    return handles[0]
                wait *= 2
            return None
        finally:
            self._node.destroy_subscription(status)

    def get_result_async(self, handle: ClientGoalHandle) -> Any:
        return on_executor(self._executor, handle.get_result_async)

    def cancel_goal_async(self, handle: ClientGoalHandle) -> Any:
        return on_executor(self._executor, handle.cancel_goal_async)

    def _adopt(self, goal_id: UUID, rejected: ClientGoalHandle) -> ClientGoalHandle:
        """The handle of a goal the server accepted but whose acceptance never arrived."""
        response = self._type.Impl.SendGoalService.Response(accepted=True, stamp=rejected.stamp)
        return ClientGoalHandle(self.client, goal_id, response)


def _lists(msg: GoalStatusArray, goal_id: UUID) -> bool:
    wanted = bytes(goal_id.uuid)
    return any(bytes(s.goal_info.goal_id.uuid) == wanted and s.status in _KNOWN
               for s in msg.status_list)
