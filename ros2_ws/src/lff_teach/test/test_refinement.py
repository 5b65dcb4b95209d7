"""Refinement of [MRM13] Sect. IV: thresholds, 30 fps timing, rescaling into the NAO's
RShoulderPitch limits, and rejection of throws too sparse to use."""
import numpy as np
import pytest

from lff_teach.refinement import (NAO_RIGHT_ARM_LIMITS, RefinementError, ThrowRefinement,
                                  extension_window, refine_throw, rescale_range,
                                  resample_uniform)

LIMIT = 2.08567  # robots.md: RShoulderPitch +-2.08567 rad
# bends to a peak of 2.4 rad at sample 3, extends to 0.3 rad
PROFILE = np.array([0.3, 1.0, 2.0, 2.4, 2.2, 1.9, 1.5, 1.0, 0.6, 0.4, 0.3])
STAMPS = np.arange(PROFILE.size) / 30.0


def test_a_throw_becomes_the_extension_rescaled_onto_the_shoulder_pitch_range():
    stamps, pitch = refine_throw(STAMPS, PROFILE)
    # start 1.8: the last sample >= 1.8 after the peak is 1.9 (sample 5); end 0.5: the first
    # sample <= 0.5 after the peak is 0.4 (sample 9). 1.9 -> -LIMIT, 0.4 -> +LIMIT, linear.
    np.testing.assert_allclose(stamps, np.arange(5, 10) / 30.0, atol=1e-12)
    expected = -LIMIT + (1.9 - np.array([1.9, 1.5, 1.0, 0.6, 0.4])) / 1.5 * 2 * LIMIT
    np.testing.assert_allclose(pitch, expected, atol=1e-12)


def test_thresholds_pick_the_window_between_the_crossings():
    window = extension_window(PROFILE, 1.8, 0.5)
    assert (window.start, window.stop) == (5, 10)
    window = extension_window(PROFILE, 2.1, 0.95)
    assert (window.start, window.stop) == (4, 9)  # 2.2 at 4; first <= 0.95 is 0.6 at 8


def test_result_lies_within_the_nao_limits_for_any_throw():
    rng = np.random.default_rng(3)
    lower, upper = NAO_RIGHT_ARM_LIMITS["RShoulderPitch"]
    assert (lower, upper) == (-LIMIT, LIMIT)
    refined = 0
    for _ in range(200):
        bend = np.sort(rng.uniform(0.0, np.pi, 8))
        extend = np.sort(rng.uniform(0.0, 0.45, 8))[::-1]
        peak = rng.uniform(1.85, np.pi)
        profile = np.concatenate([bend * peak / np.pi, [peak], peak - (peak - extend) *
                                  np.linspace(0.1, 1.0, 8)])
        stamps = np.cumsum(rng.uniform(0.03, 0.04, profile.size))
        try:
            out_stamps, pitch = refine_throw(stamps, profile)
        except RefinementError as exc:
            assert "too sparse" in exc.reason
            continue
        assert np.all((pitch >= lower) & (pitch <= upper))
        assert pitch.min() == lower and pitch.max() == upper  # the whole range is used
        np.testing.assert_allclose(np.diff(out_stamps), 1 / 30.0, atol=1e-12)
        refined += 1
    assert refined > 150


def test_a_narrower_target_is_respected_and_a_target_outside_the_limits_refused():
    _, pitch = refine_throw(STAMPS, PROFILE, ThrowRefinement(target=(-2.0, 0.5)))
    assert pitch[0] == -2.0 and pitch[-1] == 0.5 and np.all(np.diff(pitch) > 0)
    with pytest.raises(ValueError, match="target"):
        ThrowRefinement(target=(-2.5, 0.5))
    with pytest.raises(ValueError, match="target"):
        ThrowRefinement(target=(0.5, 0.5))
    with pytest.raises(ValueError, match="end_angle < start_angle"):
        ThrowRefinement(start_angle=0.4, end_angle=0.5)


def test_missing_frames_are_interpolated_at_30_fps():
    stamps, values = resample_uniform(np.array([0, 1, 3, 4]) / 30.0, np.array([0., 1, 3, 4]),
                                      30.0, max_gap=0.1)
    np.testing.assert_allclose(stamps, np.arange(5) / 30.0, atol=1e-12)
    np.testing.assert_allclose(values, [0, 1, 2, 3, 4], atol=1e-12)


def test_throws_too_sparse_to_use_are_rejected_with_a_reason():
    with pytest.raises(RefinementError, match="too sparse: a gap of 0.200 s"):
        resample_uniform(np.array([0.0, 0.2, 0.23]), np.zeros(3), 30.0, max_gap=0.12)
    gappy = np.delete(np.arange(PROFILE.size), [6, 7, 8])  # three frames lost mid-extension
    with pytest.raises(RefinementError, match="too sparse"):
        refine_throw(STAMPS[gappy], PROFILE[gappy])
    with pytest.raises(RefinementError, match="too sparse: 5 valid samples"):
        refine_throw(STAMPS, PROFILE, ThrowRefinement(min_samples=6))


@pytest.mark.parametrize("profile, message", [
    (np.array([0.3, 1.0, 1.5, 1.0, 0.3]), "never bends to the start angle"),
    (np.array([0.3, 1.0, 2.0, 1.5, 1.0]), "never extends to the end angle"),
])
def test_throws_that_never_cross_the_thresholds_are_rejected(profile, message):
    with pytest.raises(RefinementError, match=message):
        refine_throw(np.arange(profile.size) / 30.0, profile)


def test_rescaling_a_constant_angle_is_refused():
    with pytest.raises(RefinementError, match="never changes"):
        rescale_range(np.full(4, 1.2), (-LIMIT, LIMIT))


def test_malformed_input_is_a_value_error():
    with pytest.raises(ValueError, match="one length"):
        refine_throw(STAMPS[:-1], PROFILE)
    with pytest.raises(ValueError, match="increase strictly"):
        refine_throw(STAMPS[::-1], PROFILE)
    with pytest.raises(ValueError, match="finite"):
        refine_throw(STAMPS, np.where(PROFILE > 2.3, np.nan, PROFILE))
