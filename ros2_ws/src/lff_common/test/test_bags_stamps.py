"""StampWindow: which states a recording holds, by their stamps alone."""
from lff_common.bags import StampWindow

PERIOD = 2_000_000  # 500 Hz [ns]


def test_a_window_holds_each_stamp_once_from_its_start_and_knows_its_end_and_gaps():
    window = StampWindow(start_ns=10 * PERIOD)
    accepted = [window.accept(k * PERIOD) for k in (8, 9, 10, 10, 11, 9, 12)]
    # the trial before's, the start twice (re-published), one late from before, the trial
    assert accepted == [False, False, True, False, True, False, True]
    assert window.stamps == [10 * PERIOD, 11 * PERIOD, 12 * PERIOD]
    assert window.refused == 4
    assert window.last_ns == 12 * PERIOD
    assert window.reached(12 * PERIOD) and not window.reached(13 * PERIOD)
    assert window.gap(12 * PERIOD) == ""
    window.accept(15 * PERIOD)  # 13 and 14 lost on the way
    assert window.gap(12 * PERIOD) == ""  # up to a stamp only
    assert window.gap(15 * PERIOD).startswith("lost 2 joint state(s) (a gap of 6.0 ms")


def test_an_empty_window_has_reached_nothing():
    window = StampWindow()
    assert window.last_ns is None and not window.reached(0) and window.gap(0) == ""
    assert window.accept(0) and window.reached(0)
