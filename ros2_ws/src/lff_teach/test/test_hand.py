"""The guiding hand of the kinesthetic demonstrator: its seeded variability, its tremor, the
minimum-jerk reference, tracking a passive joint of the simulated WAM, and the loop that decides
which states it answers."""
import math
from dataclasses import replace

import numpy as np
import pytest
from scipy import signal

from lff_sim_bridge.sim import Simulation
from lff_sim_bridge.task import get_task
from lff_teach.guiding import GuidingLoop
from lff_teach.hand import (GuidingHand, HandGains, HandMotion, Variability, joint_inertia,
                            plan_motion, tremor)

DT = 0.002
SHOULDER = "wam/shoulder_pitch_joint"
PERIOD_NS = 2_000_000
STILL = Variability(peak_spread=0.0, amplitude_spread=0.0, onset=0.1, timing_jitter=0.0,
                    tremor_amplitude=0.0)


def motion(start=0.6, end=1.0, onset=0.1, duration=0.5, seed=0) -> HandMotion:
    return HandMotion(kind="test", start=start, end=end, onset=onset, duration=duration,
                      peak_velocity=1.875 * abs(end - start) / duration, peak_scale=1.0,
                      amplitude_scale=1.0, tremor_seed=seed)


def test_tremor_has_the_requested_rms_and_lies_in_its_band():
    x = tremor(20_000, DT, 2.5, (8.0, 12.0), random_state=4)
    assert math.isclose(np.sqrt(np.mean(x**2)), 2.5, rel_tol=1e-12)
    freq, power = signal.welch(x, fs=1 / DT, nperseg=2048)
    band = (freq >= 7.0) & (freq <= 13.0)
    assert power[band].sum() / power.sum() > 0.9
    np.testing.assert_array_equal(x, tremor(20_000, DT, 2.5, (8.0, 12.0), random_state=4))
    assert not np.array_equal(x, tremor(20_000, DT, 2.5, (8.0, 12.0), random_state=5))
    np.testing.assert_array_equal(tremor(10, DT, 0.0, (8.0, 12.0)), np.zeros(10))
    with pytest.raises(ValueError, match="Nyquist"):
        tremor(10, DT, 1.0, (8.0, 300.0))


def test_a_planned_motion_varies_within_its_spreads_and_repeats_with_its_seed():
    task = get_task("flipup")
    spread = Variability(peak_spread=0.05, amplitude_spread=0.02, onset=0.2,
                         timing_jitter=0.1)
    motions = [plan_motion(task, kind, spread, seed) for kind in task.failure_modes
               for seed in range(20)]
    for m in motions:
        reference = task.attempt_peaks[m.kind]
        assert abs(m.peak_velocity / reference - 1.0) <= 0.05 + 1e-12
        extent = (m.end - m.start) / (task.end_position - task.start_position)
        assert abs(extent - 1.0) <= 0.02 + 1e-12
        assert 0.2 <= m.onset <= 0.3 and m.start == task.start_position
        # peak of a minimum-jerk motion: 1.875 |q1 - q0| / T
        assert math.isclose(1.875 * abs(m.end - m.start) / m.duration, m.peak_velocity)
    assert len({(m.kind, m.peak_scale) for m in motions}) == len(motions)
    assert plan_motion(task, "too_much", spread, 7) == plan_motion(task, "too_much", spread, 7)
    with pytest.raises(ValueError, match="too_little"):
        plan_motion(task, "sideways")


def test_variability_and_gains_refuse_bad_values():
    for kwargs, field in (({"peak_spread": 0.6}, "peak_spread"), ({"onset": -1.0}, "onset"),
                          ({"tremor_band": (12.0, 8.0)}, "tremor_band"),
                          ({"tremor_amplitude": math.nan}, "tremor_amplitude")):
        with pytest.raises(ValueError, match=field):
            Variability(**kwargs)
    with pytest.raises(ValueError, match="inertia"):
        HandGains(inertia=0.0)


def test_the_reference_is_the_minimum_jerk_profile_between_rests():
    m = motion(start=0.6, end=1.0, onset=0.1, duration=0.5)
    hand = GuidingHand(m, HandGains(1.0), DT, horizon=1.0, variability=STILL)
    k = np.arange(hand.periods)
    s = np.clip((k * DT - 0.1) / 0.5, 0.0, 1.0)
    expected_q = 0.6 + 0.4 * (10 * s**3 - 15 * s**4 + 6 * s**5)
    expected_v = 0.4 / 0.5 * (30 * s**2 - 60 * s**3 + 30 * s**4)
    got = np.array([hand.reference(int(i)) for i in k])
    np.testing.assert_allclose(got[:, 0], expected_q, atol=1e-12)
    np.testing.assert_allclose(got[:, 1], expected_v, atol=2e-3)  # mean of two periods
    assert hand.reference(10_000) == pytest.approx((1.0, 0.0))  # after the horizon: holds


def test_joint_inertia_is_what_a_torque_accelerates():
    sim = Simulation("wam", teach_joints=[SHOULDER])
    inertia = joint_inertia(sim, SHOULDER)
    sim.set_guide({SHOULDER: 4.0})
    for _ in range(50):
        state = sim.step()
    i = sim.joint_names.index(SHOULDER)
    # 0.1 s of 4 N m from rest, once the held joints' servos carry the rest of the arm along
    # (the passive joint's damping is negligible)
    assert state.velocity[i] == pytest.approx(4.0 * 50 * DT / inertia, rel=0.01)


def test_the_hand_moves_a_passive_joint_along_its_reference():
    sim = Simulation("wam", teach_joints=[SHOULDER])
    i = sim.joint_names.index(SHOULDER)
    start = sim.joint_state().position[i]
    m = motion(start=start, end=start + 0.5, onset=0.1, duration=0.6, seed=3)
    gentle = Variability(tremor_amplitude=2e-4)
    hand = GuidingHand(m, HandGains(joint_inertia(sim, SHOULDER)), DT, 1.2, gentle)
    state, q, v, ref = sim.joint_state(), [], [], []
    for k in range(hand.periods - 1):
        sim.set_guide({SHOULDER: hand.torque(k, state.position[i], state.velocity[i])})
        state = sim.step()
        q.append(state.position[i])
        v.append(state.velocity[i])
        ref.append(hand.reference(k + 1)[0])
    assert np.max(np.abs(np.array(q) - ref)) < 0.01
    assert max(v) == pytest.approx(m.peak_velocity, rel=0.03)
    assert q[-1] == pytest.approx(start + 0.5, abs=2e-3)


def hand_of(periods=100, moving=2):
    """A hand whose motion takes ``moving`` periods from the start."""
    return GuidingHand(motion(onset=0.0, duration=moving * DT), HandGains(1.0), DT,
                       horizon=periods * DT, variability=STILL)


def test_the_loop_answers_each_new_state_once_from_the_start_stamp():
    loop = GuidingLoop(hand_of(), PERIOD_NS, start_ns=11 * PERIOD_NS, tail=3)
    assert loop.on_state(10 * PERIOD_NS, 0.6, 0.0) is None       # an earlier trial's
    loop.on_outcome(10 * PERIOD_NS)                              # and its verdict: ignored
    assert loop.on_state(11 * PERIOD_NS, 0.6, 0.0) is not None   # period 0
    assert loop.on_state(11 * PERIOD_NS, 0.6, 0.0) is None       # re-published
    assert loop.on_state(12 * PERIOD_NS, 0.6, 0.0) is not None   # period 1
    loop.on_outcome(12 * PERIOD_NS)                              # decided in period 1
    answered = [loop.on_state(k * PERIOD_NS, 0.6, 0.0) for k in range(13, 18)]
    # the motion ends with period 2; periods 2, 3, 4 are the tail; period 5 is the last
    # state, not answered
    assert [a is not None for a in answered] == [True, True, True, False, False]
    assert loop.done and not loop.problem and loop.expected_states == 6
    assert loop.end_ns == 16 * PERIOD_NS


def test_the_demonstration_lasts_until_the_hand_has_finished_its_motion():
    loop = GuidingLoop(hand_of(moving=20), PERIOD_NS, start_ns=0, tail=3)
    loop.on_state(0, 0.6, 0.0)
    loop.on_outcome(0)                                            # decided at once
    answered = [loop.on_state(k * PERIOD_NS, 0.6, 0.0) is not None for k in range(1, 25)]
    assert answered == [True] * 22 + [False, False] and loop.expected_states == 24


def test_the_loop_fails_when_something_else_steps_the_sim():
    loop = GuidingLoop(hand_of(), PERIOD_NS, start_ns=0, tail=3)
    loop.on_state(0, 0.6, 0.0)
    assert loop.on_state(2 * PERIOD_NS, 0.6, 0.0) is None
    assert loop.done and "stepped without the demonstrator" in loop.problem
    assert loop.expected_states == 0
    relaxed = GuidingLoop(hand_of(), PERIOD_NS, start_ns=0, tail=3, lockstep=False)
    relaxed.on_state(0, 0.6, 0.0)
    assert relaxed.on_state(2 * PERIOD_NS, 0.6, 0.0) is not None and not relaxed.done


def test_the_loop_fails_on_a_late_verdict_and_without_one():
    late = GuidingLoop(hand_of(), PERIOD_NS, start_ns=0, tail=1)
    for k in range(5):
        late.on_state(k * PERIOD_NS, 0.6, 0.0)
    late.on_outcome(PERIOD_NS)
    assert late.done and "not reproducible" in late.problem
    endless = GuidingLoop(hand_of(periods=10), PERIOD_NS, start_ns=0, tail=1)
    for k in range(12):
        endless.on_state(k * PERIOD_NS, 0.6, 0.0)
    assert endless.done and "no verdict" in endless.problem


def test_a_hesitation_slows_the_motion_on_its_way_and_ends_where_it_would():
    plain = motion(start=0.6, end=1.0, duration=0.5)
    hesitant = replace(plain, hesitation=0.8, hesitation_time=0.2, hesitation_start=0.2)
    v, w = plain.velocities(DT), hesitant.velocities(DT)
    assert DT * v.sum() == pytest.approx(0.4) and DT * w.sum() == pytest.approx(0.4)
    assert len(w) * DT == pytest.approx(0.5 + 0.5 * 0.8 * 0.2, abs=DT)
    np.testing.assert_array_equal(w[:round(0.2 / DT)], v[:round(0.2 / DT)])
    middle = round(0.3 / DT)                 # the slowdown's middle: the pace at 1 - 0.8
    assert w[middle] == pytest.approx(0.2 * v[middle], rel=0.1)
    assert np.any(np.diff(np.sign(np.diff(w))) > 0)      # a dip: the profile has a minimum
