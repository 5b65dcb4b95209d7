"""Which states of a stream a recording holds, decided by their header stamps alone.

A recorder (the trial manager's trial bags, the teach node's takes) hears states in the order
DDS hands them over, which under load is not the order of the events around them: a state of
the trial before can arrive after the reset, and the last states after the request that ends
the recording. The stamps say which states belong: a recording starts at the state stamped
``start_ns`` (the sim's reset reply gives its start state's stamp; the sim clock never goes back
and every reset advances it, so an earlier stamp is an earlier trial's) and is whole once the
state stamped at its end has been recorded.
"""
from __future__ import annotations

import numpy as np


class StampWindow:
    """The stamps [ns] of the states recorded from ``start_ns`` on, each once, in increasing
    order.

    Parameters
    ----------
    start_ns : states stamped earlier [ns] are not recorded (0: from the first one heard)
    """

    def __init__(self, start_ns: int = 0) -> None:
        self.start_ns = int(start_ns)
        self.stamps: list[int] = []
        self.refused = 0  # states not recorded: stamped before start_ns or not after the last

    @property
    def last_ns(self) -> int | None:
        """The stamp of the last state recorded [ns] (None: none yet)."""
        return self.stamps[-1] if self.stamps else None

    def accept(self, stamp_ns: int) -> bool:
        """Whether the state stamped ``stamp_ns`` [ns] is recorded (it is counted if so).

        No when it is stamped before ``start_ns``, or not after the last one recorded: a
        lockstep sim waiting for its first command publishes its state again, and stamps only
        go on (counted in ``refused``).
        """
        if stamp_ns < self.start_ns or (self.stamps and stamp_ns <= self.stamps[-1]):
            self.refused += 1
            return False
        self.stamps.append(stamp_ns)
        return True

    def reached(self, until_ns: int) -> bool:
        """Whether a state stamped at or after ``until_ns`` [ns] has been recorded."""
        return bool(self.stamps) and self.stamps[-1] >= until_ns

    def gap(self, until_ns: int, what: str = "joint state") -> str:
        """Why the states recorded up to ``until_ns`` [ns] are not every state published (a
        stamp step longer than 1.5 of the shortest: delivery lost some), ``"lost 2 joint
        state(s) (a gap of ...)"`` (``what`` the states are), or "" when none is missing."""
        stamps = np.array(self.stamps, dtype=np.int64)
        steps = np.diff(stamps[stamps <= until_ns])
        if steps.size == 0 or steps.max() <= 1.5 * steps.min():
            return ""
        lost = int(np.sum(np.round(steps / steps.min()) - 1))
        return (f"lost {lost} {what}(s) (a gap of {1e-6 * steps.max():.1f} ms "
                f"between stamps, {1e-6 * steps.min():.1f} ms apart otherwise)")
