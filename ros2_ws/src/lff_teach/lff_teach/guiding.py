"""The demonstrator's side of one kinesthetic demonstration, one joint state at a time.

The demonstrator answers each new state of the simulated robot with the guiding hand's torque
(:class:`~lff_teach.hand.GuidingHand`). Which states count, and when the demonstration ends, is
decided here, without ROS, so the node only translates messages:

- the demonstration's first state is the one stamped ``start_ns`` (the sim's reset reply gives
  it; the sim clock never goes back and every reset advances it, so a state stamped earlier,
  still queued from before the reset, is an earlier trial's and is not answered); time is
  counted in control periods from it, ``k = (stamp - start_ns) / period``;
- each stamp is answered once, and only a newer one after it (a re-published or late state is
  not answered again);
- in lockstep (the sim steps one period per guide message) every state must be exactly one
  period after the one answered; a gap means something else stepped the sim, and the
  demonstration is no longer reproducible from its seed: the loop stops with a problem;
- the demonstration ends ``tail`` periods after both the sim's verdict (its stamp) and the end
  of the hand's motion (a person finishes the motion even when the block has already fallen
  back): the state of that period (stamped :attr:`~GuidingLoop.end_ns`) is the last one,
  received but not answered, so the demonstration holds ``end + 1`` states.
"""
from __future__ import annotations

from lff_common import validation
from lff_teach.hand import GuidingHand


class GuidingLoop:
    """Decides, per received state, the torque to send (or none) and when to stop.

    Parameters
    ----------
    hand : the hand's torques by period
    period_ns : the sim's control period [ns], > 0
    start_ns : the stamp of the demonstration's first state [ns]; earlier ones are an earlier
        trial's
    tail : periods to go on guiding after the verdict and the hand's motion, >= 0
    lockstep : expect one sim step per guide message (see the module docstring)
    """

    def __init__(self, hand: GuidingHand, period_ns: int, start_ns: int, tail: int,
                 lockstep: bool = True) -> None:
        self.hand = hand
        self.period_ns = validation.count(period_ns, "period_ns", minimum=1)
        self.start_ns = int(start_ns)
        self.tail = validation.count(tail, "tail")
        self.lockstep = validation.flag(lockstep, "lockstep")
        self.last_period = -1
        self.end: int | None = None
        self.problem = ""
        self.done = False

    @property
    def expected_states(self) -> int:
        """States of the finished demonstration, the first to the last (0 while running)."""
        return self.end + 1 if self.done and self.end is not None and not self.problem else 0

    @property
    def end_ns(self) -> int:
        """The stamp [ns] of the finished demonstration's last state (0 while running)."""
        return self.start_ns + self.end * self.period_ns if self.expected_states else 0

    def period_of(self, stamp_ns: int) -> int:
        """The demonstration's period ``k`` of a state stamped ``stamp_ns`` (from the first)."""
        return round((stamp_ns - self.start_ns) / self.period_ns)

    def on_state(self, stamp_ns: int, position: float, velocity: float) -> float | None:
        """A joint state of the guided joint: position [rad], velocity [rad/s] at ``stamp_ns``.

        Returns
        -------
        float or None
            the torque [N m] to apply now; None when the state is not answered (before the
            demonstration, already answered, or the demonstration is over)
        """
        if self.done or stamp_ns < self.start_ns:
            return None
        k = self.period_of(stamp_ns)
        if k <= self.last_period:
            return None
        if self.lockstep and k != self.last_period + 1:
            return self.fail(f"the sim stepped without the demonstrator: period {k} came "
                              f"after {self.last_period} (is it in lockstep mode, and is "
                              f"nothing else commanding it?)")
        self.last_period = k
        if self.end is not None and k >= self.end:
            self.done = True
            return None
        if k >= self.hand.periods:
            return self.fail(f"no verdict from the sim within {self.hand.periods} periods")
        return self.hand.torque(k, position, velocity)

    def on_outcome(self, stamp_ns: int) -> None:
        """The sim's verdict, stamped ``stamp_ns`` [ns] (the state that decided it)."""
        if self.done or self.end is not None or self.last_period < 0:
            return
        self.end = max(self.period_of(stamp_ns), self.hand.end_period) + self.tail
        if self.last_period > self.end:
            late = self.last_period - self.end
            if self.lockstep:
                self.fail(f"the verdict arrived {late} periods after the planned end: the "
                           f"demonstration's length is not reproducible (raise the tail)")
            else:
                self.done = True

    def fail(self, problem: str) -> None:
        """End the demonstration as unusable, saying why (returns None, "no torque")."""
        self.problem = problem
        self.done = True
