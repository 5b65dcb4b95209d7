"""Data refinement of [MRM13] Sect. IV: from a human's elbow roll to a NAO RShoulderPitch throw.

The NAO's forearm is too short to throw with the elbow ([MRM13]: 5 cm at best), so the human elbow
roll, the joint a skeleton tracker follows best, drives the robot's shoulder pitch. The steps:

1. thresholds: keep the elbow's extension only, from the last sample at or above
   ``start_angle`` (the elbow still bent, ball behind the head) to the first later sample at or
   below ``end_angle`` (arm extended); everything before and after is discarded. Keeping only
   the extension gives a monotonic trajectory, which a velocity field over position can
   represent;
2. timing: the valid samples (dropped skeleton frames leave gaps) are resampled to a uniform
   ``rate`` (30 fps, the tracker's) by linear interpolation; a gap longer than ``max_gap`` or
   fewer than ``min_samples`` valid samples make the throw too sparse to use ([MRM13] dropped 2 of 36
   throws for this), never interpolated over;
3. rescaling: the demonstration's angle range [min, max] is mapped linearly onto ``target``,
   by default the whole RShoulderPitch range: the most bent elbow to ``target[0]`` (arm up and
   back), the most extended to ``target[1]``.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from lff_common import validation
from lff_common.bags import SkeletonFrame
from lff_teach.skeleton import ArmTrack, track_right_arm

#: NAO H25 V4 right-arm joint limits [rad] (docs/robots.md).
NAO_RIGHT_ARM_LIMITS = {
    "RShoulderPitch": (-2.08567, 2.08567),
    "RShoulderRoll": (-1.32645, 0.314159),
    "RElbowYaw": (-2.08567, 2.08567),
    "RElbowRoll": (0.0349066, 1.54462),
}
THROW_JOINT = "RShoulderPitch"


class RefinementError(ValueError):
    """A demonstration the refinement cannot use; ``reason`` says why (e.g. "too sparse: ...")."""

    def __init__(self, reason: str) -> None:
        self.reason = reason
        super().__init__(f"throw rejected: {reason}")


@dataclass(frozen=True)
class ThrowRefinement:
    """Settings of :func:`refine_throw` (each one a node parameter).

    Parameters
    ----------
    start_angle : elbow roll [rad] where the kept extension starts, > end_angle
    end_angle : elbow roll [rad] where it ends, >= 0
    target : RShoulderPitch values [rad] for the most bent and the most extended elbow, inside
        the joint's limits (default: the whole range)
    rate : output sample rate [Hz]
    max_gap : longest gap between valid samples accepted inside the extension [s]
    min_samples : fewest valid samples accepted inside the extension
    min_confidence : skeleton joints below this tracking confidence are not used, in [0, 1]
    """

    start_angle: float = 1.8
    end_angle: float = 0.5
    target: tuple[float, float] = NAO_RIGHT_ARM_LIMITS[THROW_JOINT]
    rate: float = 30.0
    max_gap: float = 0.12
    min_samples: int = 5
    min_confidence: float = 0.5

    def __post_init__(self) -> None:
        start = validation.real(self.start_angle, "start_angle")
        end = validation.real(self.end_angle, "end_angle")
        if not 0.0 <= end < start <= np.pi:
            raise ValueError(f"need 0 <= end_angle < start_angle <= pi, got end_angle {end}, "
                             f"start_angle {start}")
        target = validation.float_array(self.target, "target", ndim=1)
        lower, upper = NAO_RIGHT_ARM_LIMITS[THROW_JOINT]
        if target.size != 2 or target[0] == target[1] or not np.all(
                (lower <= target) & (target <= upper)):
            raise ValueError(f"target must be two different {THROW_JOINT} values inside its "
                             f"limits [{lower}, {upper}], got {self.target}")
        object.__setattr__(self, "target", (float(target[0]), float(target[1])))
        validation.positive(self.rate, "rate")
        validation.positive(self.max_gap, "max_gap")
        validation.count(self.min_samples, "min_samples", minimum=2)
        confidence = validation.real(self.min_confidence, "min_confidence")
        if not 0.0 <= confidence <= 1.0:
            raise ValueError(f"min_confidence must be in [0, 1], got {confidence}")


@dataclass(frozen=True, eq=False)
class RefinedThrow:
    """A skeleton throw refined for the NAO.

    Attributes
    ----------
    stamps : (T,) [s] uniform at the refinement's rate
    shoulder_pitch : (T,) RShoulderPitch [rad], within the target range
    track : the arm angles of the usable frames and the counts of dropped ones
    """

    stamps: np.ndarray
    shoulder_pitch: np.ndarray
    track: ArmTrack


def extension_window(elbow_roll: np.ndarray, start_angle: float, end_angle: float) -> slice:
    """The samples of the elbow's extension (step 1 of the module docstring).

    Parameters
    ----------
    elbow_roll : (T,) [rad]
    start_angle, end_angle : thresholds [rad], start_angle > end_angle

    Returns
    -------
    slice
        from the last sample at or above ``start_angle`` before the extension ends, to the
        first sample at or below ``end_angle`` after the peak, both included

    Raises
    ------
    RefinementError
        the elbow never bends to ``start_angle``, or never extends to ``end_angle`` after its
        peak
    """
    angles = validation.float_array(elbow_roll, "elbow_roll", ndim=1)
    if angles.size == 0:
        raise RefinementError("no samples")
    peak = int(np.argmax(angles))
    if angles[peak] < start_angle:
        raise RefinementError(f"the elbow never bends to the start angle {start_angle:.3f} rad "
                              f"(most bent: {angles[peak]:.3f} rad)")
    extended = np.flatnonzero(angles[peak:] <= end_angle)
    if extended.size == 0:
        raise RefinementError(f"the elbow never extends to the end angle {end_angle:.3f} rad "
                              f"after its peak (least after it: {angles[peak:].min():.3f} rad)")
    end = peak + int(extended[0])
    start = peak + int(np.flatnonzero(angles[peak:end] >= start_angle)[-1])
    return slice(start, end + 1)


def resample_uniform(stamps: np.ndarray, values: np.ndarray, rate: float,
                     max_gap: float) -> tuple[np.ndarray, np.ndarray]:
    """Linear resampling of ``values`` onto a uniform grid starting at ``stamps[0]``.

    Parameters
    ----------
    stamps : (T,) [s] strictly increasing, T >= 2
    values : (T,)
    rate : grid rate [Hz]
    max_gap : longest gap between input samples allowed [s]

    Returns
    -------
    stamps : (M,) [s], ``stamps[0] + k / rate`` up to the last input stamp
    values : (M,)

    Raises
    ------
    RefinementError
        a gap longer than ``max_gap`` (too sparse to interpolate)
    ValueError
        malformed input
    """
    times = validation.float_array(stamps, "stamps", ndim=1)
    data = validation.float_array(values, "values", ndim=1)
    if times.size != data.size or times.size < 2:
        raise ValueError(f"stamps and values must have one equal length >= 2, got {times.size} "
                         f"and {data.size}")
    steps = np.diff(times)
    if np.any(steps <= 0.0):
        raise ValueError("stamps must increase strictly")
    rate = validation.positive(rate, "rate")
    widest = int(np.argmax(steps))
    if steps[widest] > max_gap:
        raise RefinementError(f"too sparse: a gap of {steps[widest]:.3f} s between valid samples "
                              f"at {times[widest]:.3f} s (at most {max_gap:.3f} s)")
    # The small tolerance keeps the last input stamp on the grid despite rounding.
    count = int(np.floor((times[-1] - times[0]) * rate + 1e-6)) + 1
    grid = times[0] + np.arange(count) / rate
    return grid, np.interp(grid, times, data)


def rescale_range(values: np.ndarray, target: tuple[float, float]) -> np.ndarray:
    """Map ``values`` linearly so their maximum lands on ``target[0]`` and their minimum on
    ``target[1]``.

    Raises
    ------
    RefinementError
        the values are constant (no range to rescale)
    """
    data = validation.float_array(values, "values", ndim=1)
    high, low = float(data.max()), float(data.min())
    if high == low:
        raise RefinementError(f"the angle never changes (constant {high:.3f} rad)")
    first, second = target
    scaled = first + (high - data) / (high - low) * (second - first)
    # first + 1 * (second - first) can land one rounding step outside the target range.
    return np.clip(scaled, min(target), max(target))


def refine_throw(stamps: np.ndarray, elbow_roll: np.ndarray,
                 settings: ThrowRefinement = ThrowRefinement()) -> tuple[np.ndarray, np.ndarray]:
    """The human elbow roll of one throw as a NAO RShoulderPitch trajectory ([MRM13] Sect. IV).

    Parameters
    ----------
    stamps : (T,) [s] of the valid skeleton samples, strictly increasing
    elbow_roll : (T,) elbow roll [rad] (Eq. 3) at those samples
    settings : thresholds, target range, rate and sparsity limits

    Returns
    -------
    stamps : (M,) [s] uniform at ``settings.rate``, starting where the extension starts
    shoulder_pitch : (M,) RShoulderPitch [rad], spanning ``settings.target`` exactly

    Raises
    ------
    RefinementError
        thresholds never crossed, too few samples or a gap in the extension (too sparse)
    ValueError
        malformed input
    """
    times = validation.float_array(stamps, "stamps", ndim=1)
    angles = validation.float_array(elbow_roll, "elbow_roll", ndim=1)
    if times.size != angles.size:
        raise ValueError(f"stamps and elbow_roll must have one length, got {times.size} and "
                         f"{angles.size}")
    if np.any(np.diff(times) <= 0.0):
        raise ValueError("stamps must increase strictly")
    window = extension_window(angles, settings.start_angle, settings.end_angle)
    kept = window.stop - window.start
    if kept < settings.min_samples:
        raise RefinementError(f"too sparse: {kept} valid samples in the extension (at least "
                              f"{settings.min_samples})")
    grid, resampled = resample_uniform(times[window], angles[window], settings.rate,
                                       settings.max_gap)
    return grid, rescale_range(resampled, settings.target)


def refine_skeleton_throw(frames: Sequence[SkeletonFrame],
                          settings: ThrowRefinement = ThrowRefinement()) -> RefinedThrow:
    """Skeleton frames of one throw to a NAO RShoulderPitch trajectory.

    Frames with unusable arm joints are dropped and counted (:func:`track_right_arm`), the
    elbow roll of the others is refined by :func:`refine_throw`.

    Raises
    ------
    RefinementError
        as :func:`refine_throw`; the reason then also counts the dropped frames
    ValueError
        malformed frames
    """
    track = track_right_arm(frames, min_confidence=settings.min_confidence)
    try:
        stamps, pitch = refine_throw(track.stamps, track.angles.elbow_roll, settings)
    except RefinementError as exc:
        dropped = ", ".join(f"{reason} {n}" for reason, n in track.dropped.items() if n)
        raise RefinementError(f"{exc.reason}; {track.n_frames - track.n_kept} of "
                              f"{track.n_frames} frames dropped ({dropped or 'none'})") from None
    return RefinedThrow(stamps=stamps, shoulder_pitch=pitch, track=track)
