"""Tracked skeleton frames and the right-arm angles of [MRM13] Sect. III (math.md §7).

Sensor frame
------------
Positions are in the tracker's sensor frame, the OpenNI/NiTE convention: x lateral, y up,
z along the optical axis, away from the sensor [m]. The demonstrator faces the sensor, so the
demonstrator's forward is -z and, seen from the demonstrator, right is +x.

Equations (u = right_shoulder - neck, v = right_elbow - right_shoulder,
w = right_hand - right_elbow)
-----------------------------------------------------------------------------------------
- Eq. 1, shoulder roll: alpha = pi/2 - arccos(u.v / |u||v|): 0 with the arm in the sagittal
  plane (down, forward or up), +pi/2 with the arm raised sideways along the shoulder line.
  NAO's RShoulderRoll is negative outwards, so RShoulderRoll = -alpha.
- Eq. 2, shoulder pitch: beta from v projected on the sagittal plane (y, z). [MRM13] prints "the
  XY plane" and branch constants that give -2 pi for an arm hanging straight down; the form
  used here keeps its three branches on the signs of z_v and y_v, with
  psi = arccos(y_v / |P(v)|), |P(v)| = sqrt(y_v^2 + z_v^2):

      beta = psi - pi/2          if z_v < 0            (arm in front of the body)
      beta = 3 pi/2 - psi        if z_v >= 0, y_v < 0  (behind, below the shoulder)
      beta = -pi/2 - psi         if z_v >= 0, y_v >= 0 (behind, above the shoulder)

  which equals atan2(-y_v, -z_v) and is NAO's RShoulderPitch convention: 0 arm forward,
  +pi/2 arm down, -pi/2 arm up, +-pi arm pointing backwards. For an arm pointing exactly
  sideways (|P(v)| = 0) the pitch is undefined; it is reported as 0 there.
- Eq. 3, elbow roll: gamma = pi - arccos(-v.w / |v||w|): 0 for a straight arm, pi/2 for an
  elbow at 90 degrees; this is NAO's RElbowRoll convention.
- Eq. 4, elbow yaw: delta = -arcsin(y_w / |w|).

A frame whose arm joints are missing, not finite, below the confidence threshold or collapsed
onto each other is dropped and counted (:func:`track_right_arm`), never mapped to angles.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from lff_common import validation
from lff_common.bags.records import SkeletonFrame

#: The tracker joints Eqs. 1-4 need, in the order :func:`arm_angles` takes them.
ARM_JOINTS = ("neck", "right_shoulder", "right_elbow", "right_hand")

#: Why a frame was dropped, in the order the checks run (a frame counts under its first).
MISSING_JOINT = "missing joint"
NON_FINITE = "non-finite position"
LOW_CONFIDENCE = "low confidence"
DEGENERATE_LIMB = "degenerate limb"
DROP_REASONS = (MISSING_JOINT, NON_FINITE, LOW_CONFIDENCE, DEGENERATE_LIMB)


class ArmAngles(NamedTuple):
    """Right-arm angles [rad] of [MRM13] Eqs. 1-4, each an array of shape (T,)."""

    roll: np.ndarray
    pitch: np.ndarray
    elbow_roll: np.ndarray
    elbow_yaw: np.ndarray


@dataclass(frozen=True, eq=False)
class ArmTrack:
    """Arm angles of the frames that passed the checks.

    Attributes
    ----------
    stamps : (K,) [s] stamps of the kept frames
    angles : :class:`ArmAngles` of the kept frames, each (K,)
    kept : (T,) bool, which of the T input frames were kept
    dropped : number of dropped frames per reason (every key of :data:`DROP_REASONS`)
    """

    stamps: np.ndarray
    angles: ArmAngles
    kept: np.ndarray
    dropped: dict[str, int]

    @property
    def n_frames(self) -> int:
        """Number of input frames."""
        return int(self.kept.size)

    @property
    def n_kept(self) -> int:
        """Number of frames mapped to angles."""
        return int(self.stamps.size)


def arm_angles(neck: np.ndarray, shoulder: np.ndarray, elbow: np.ndarray,
               hand: np.ndarray) -> ArmAngles:
    """Right-arm angles of [MRM13] Eqs. 1-4 (fixed forms in the module docstring).

    Parameters
    ----------
    neck, shoulder, elbow, hand : (T, 3) or (3,) joint positions [m] in the sensor frame
        (x lateral, y up, z away from the sensor), all the same shape, finite

    Returns
    -------
    ArmAngles
        roll (Eq. 1), pitch (Eq. 2), elbow_roll (Eq. 3), elbow_yaw (Eq. 4) [rad], each of shape
        (T,), or 0-d for (3,) inputs

    Raises
    ------
    ValueError
        shapes differ or are not (T, 3) / (3,), values not finite, or a segment (neck to
        shoulder, upper arm, forearm) has zero length in some frame
    """
    points = []
    for name, value in zip(ARM_JOINTS, (neck, shoulder, elbow, hand)):
        array = np.asarray(value, dtype=np.float64)
        if array.ndim not in (1, 2) or array.shape[-1] != 3:
            raise ValueError(f"{name} must have shape (T, 3) or (3,), got {array.shape}")
        points.append(validation.float_array(array, name, ndim=array.ndim))
    if len({p.shape for p in points}) != 1:
        raise ValueError(f"neck, shoulder, elbow and hand must have one shape, got "
                         f"{', '.join(str(p.shape) for p in points)}")
    neck_p, shoulder_p, elbow_p, hand_p = points
    u, v, w = shoulder_p - neck_p, elbow_p - shoulder_p, hand_p - elbow_p
    lengths = []
    for segment, vector in (("neck -> right_shoulder", u), ("upper arm", v), ("forearm", w)):
        length = np.linalg.norm(vector, axis=-1)
        if np.any(length == 0.0):
            frame = int(np.argmax(np.atleast_1d(length) == 0.0))
            raise ValueError(f"{segment} has zero length (frame {frame})")
        lengths.append(length)
    len_u, len_v, len_w = lengths

    roll = np.pi / 2 - np.arccos(_cosine(np.sum(u * v, axis=-1), len_u * len_v))
    y_v, z_v = v[..., 1], v[..., 2]
    sagittal = np.hypot(y_v, z_v)
    psi = np.arccos(_cosine(y_v, np.where(sagittal > 0.0, sagittal, 1.0)))
    pitch = np.where(z_v < 0.0, psi - np.pi / 2,
                     np.where(y_v < 0.0, 1.5 * np.pi - psi, -np.pi / 2 - psi))
    pitch = np.where(sagittal > 0.0, pitch, 0.0)
    elbow_roll = np.pi - np.arccos(_cosine(-np.sum(v * w, axis=-1), len_v * len_w))
    elbow_yaw = -np.arcsin(_cosine(w[..., 1], len_w))
    return ArmAngles(roll, pitch, elbow_roll, elbow_yaw)


def track_right_arm(frames: Sequence[SkeletonFrame], *, min_confidence: float = 0.5,
                    min_limb_length: float = 0.05) -> ArmTrack:
    """Map each usable frame to right-arm angles; drop and count the others.

    A frame is dropped when one of :data:`ARM_JOINTS` is absent from it, has a non-finite
    position, has a confidence below ``min_confidence`` (or a non-finite one), or when a segment
    (neck to shoulder, upper arm, forearm) is shorter than ``min_limb_length`` (joints collapsed
    onto each other, as trackers report lost joints at the origin).

    Parameters
    ----------
    frames : skeleton frames with strictly increasing stamps
    min_confidence : lowest confidence accepted, in [0, 1]
    min_limb_length : shortest segment accepted [m], > 0

    Returns
    -------
    ArmTrack

    Raises
    ------
    ValueError
        empty ``frames``, stamps not strictly increasing, thresholds out of range
    """
    if len(frames) == 0:
        raise ValueError("frames must hold at least one skeleton frame")
    min_confidence = validation.real(min_confidence, "min_confidence")
    if not 0.0 <= min_confidence <= 1.0:
        raise ValueError(f"min_confidence must be in [0, 1], got {min_confidence}")
    min_limb_length = validation.positive(min_limb_length, "min_limb_length")
    stamps = np.array([frame.stamp for frame in frames])
    if np.any(np.diff(stamps) <= 0.0):
        at = int(np.argmax(np.diff(stamps) <= 0.0)) + 1
        raise ValueError(f"frame stamps must increase, frame {at} is at {stamps[at]} s after "
                         f"{stamps[at - 1]} s")

    n = len(frames)
    points = np.full((n, len(ARM_JOINTS), 3), np.nan)
    confidence = np.full((n, len(ARM_JOINTS)), np.nan)
    present = np.zeros((n, len(ARM_JOINTS)), dtype=bool)
    for i, frame in enumerate(frames):
        for j, joint in enumerate(ARM_JOINTS):
            if joint in frame.joint_names:
                k = frame.joint_names.index(joint)
                points[i, j] = frame.positions[k]
                confidence[i, j] = frame.confidence[k]
                present[i, j] = True

    missing = ~present.all(axis=1)
    non_finite = ~missing & ~np.isfinite(points).all(axis=(1, 2))
    # NaN confidence compares False, so it counts as low.
    low = ~missing & ~non_finite & ~(confidence >= min_confidence).all(axis=1)
    checked = ~(missing | non_finite | low)
    segments = np.diff(np.where(checked[:, None, None], points, 0.0), axis=1)
    degenerate = checked & (np.linalg.norm(segments, axis=2) < min_limb_length).any(axis=1)
    kept = checked & ~degenerate

    dropped = dict(zip(DROP_REASONS, (int(mask.sum())
                                      for mask in (missing, non_finite, low, degenerate))))
    good = points[kept]
    angles = arm_angles(*(good[:, j] for j in range(len(ARM_JOINTS))))
    return ArmTrack(stamps=stamps[kept], angles=angles, kept=kept, dropped=dropped)


def _cosine(dot: np.ndarray, norms: np.ndarray) -> np.ndarray:
    # Rounding can push |cos| a hair past 1, where arccos/arcsin would return NaN.
    return np.clip(dot / norms, -1.0, 1.0)
