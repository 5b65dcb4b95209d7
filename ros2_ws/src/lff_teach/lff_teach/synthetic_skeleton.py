"""Synthetic "Throw Over Head" skeleton streams: 12 actors x 3 repetitions at 30 fps.

A stand-in for the IAS-Lab Action Dataset throws of [MRM13] Sect. VI: the arm is raised with the
elbow bending until the ball is behind the head, the limb extends quickly and the ball is
released, then the arm follows through and comes back down. Each actor has their own body
(limb lengths, shoulder width, height, distance to and angle towards the sensor) and style
(speed, timing, how far the elbow bends and the arm goes back, how fast the extension is);
repetitions vary a little around the actor's style. The tracker adds depth-dependent position
noise, joints it tracks with low confidence, joints it loses (confidence 0, reported at the
origin, as NaN, or left out of the frame) and whole frames it skips. Two of the 36 throws
(chosen from the seed) lose the right elbow and hand for most of the extension, as [MRM13] found two
throws with too few skeleton samples to use.

Positions are in the sensor frame of :mod:`lff_teach.skeleton` (x lateral, y up, z away from
the sensor, the actor facing it). Everything is reproducible from ``seed``: an actor's body and
style depend on (seed, actor) only, a throw on (seed, actor, repetition).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lff_common import validation
from lff_common.bags.records import SkeletonFrame

N_ACTORS = 12
N_REPETITIONS = 3
N_SPARSE = 2
FRAME_RATE = 30.0

#: The joints each synthetic frame reports, a subset of an OpenNI/NiTE skeleton.
TRACKER_JOINTS = ("head", "neck", "torso", "left_shoulder", "left_elbow", "left_hand",
                  "right_shoulder", "right_elbow", "right_hand", "left_hip", "right_hip")
_RIGHT_ARM = ("right_elbow", "right_hand")

# Tracker error model, per frame: probabilities of a low-confidence and of a lost joint (the
# fast right forearm more often than the rest), of a skipped frame; noise [m] lateral / depth.
_P_LOW = {"arm": 0.010, "body": 0.003}
_P_LOST = {"arm": 0.008, "body": 0.002}
_P_SKIPPED_FRAME = 0.01
_NOISE_LATERAL = 0.004
_NOISE_DEPTH = 0.010
_NOISE_LOW_CONFIDENCE = 0.03
# Share of the extension (and around it) over which a sparse throw loses its forearm.
_P_LOST_SPARSE = 0.8


@dataclass(frozen=True)
class Actor:
    """Body and throwing style of one synthetic actor (lengths [m], angles [rad], times [s]).

    Attributes
    ----------
    upper_arm, forearm : right_shoulder to right_elbow, right_elbow to right_hand
    shoulder_half_width : neck to each shoulder, sideways
    torso_length : neck to torso
    neck : (3,) neck position in the sensor frame at rest
    yaw : rotation of the body about the vertical, 0 facing the sensor
    speed : duration scale of the whole motion (> 1 slower)
    onset : rest before the motion starts
    rest_pitch, rest_elbow : arm at rest (shoulder pitch in NAO's convention, elbow roll)
    cocked_pitch, cocked_elbow : arm raised, elbow bent, ball behind the head
    release_pitch, release_elbow : arm extended at the release
    extension_time : duration of the extension
    abduction : sideways tilt of the arm out of the sagittal plane
    noise_scale : the tracker's noise for this actor, relative
    """

    upper_arm: float
    forearm: float
    shoulder_half_width: float
    torso_length: float
    neck: tuple[float, float, float]
    yaw: float
    speed: float
    onset: float
    rest_pitch: float
    rest_elbow: float
    cocked_pitch: float
    cocked_elbow: float
    release_pitch: float
    release_elbow: float
    extension_time: float
    abduction: float
    noise_scale: float


def actor_profile(actor: int, *, seed: int) -> Actor:
    """The body and style of ``actor`` (0 .. 11) for ``seed``."""
    _check(actor, N_ACTORS, "actor")
    rng = np.random.default_rng([_seed(seed), 0, actor])
    u = rng.uniform
    return Actor(
        upper_arm=u(0.26, 0.34), forearm=u(0.23, 0.30), shoulder_half_width=u(0.15, 0.21),
        torso_length=u(0.24, 0.32), neck=(u(-0.25, 0.25), u(0.35, 0.60), u(2.2, 3.0)),
        yaw=u(-0.15, 0.15), speed=u(0.8, 1.3), onset=u(0.3, 0.8),
        rest_pitch=u(1.35, 1.55), rest_elbow=u(0.15, 0.35),
        cocked_pitch=u(-2.3, -1.8), cocked_elbow=u(2.1, 2.6),
        release_pitch=u(-1.3, -0.7), release_elbow=u(0.1, 0.3),
        extension_time=u(0.45, 0.85), abduction=u(0.05, 0.3), noise_scale=u(0.8, 1.3))


def sparse_throws(*, seed: int) -> frozenset[tuple[int, int]]:
    """The (actor, repetition) pairs whose tracker loses the forearm in the extension."""
    rng = np.random.default_rng([_seed(seed), 2])
    picks = rng.choice(N_ACTORS * N_REPETITIONS, size=N_SPARSE, replace=False)
    return frozenset((int(p) // N_REPETITIONS, int(p) % N_REPETITIONS) for p in picks)


def throw_over_head(actor: int, repetition: int, *, seed: int,
                    tracker_errors: bool = True) -> list[SkeletonFrame]:
    """The skeleton stream of one throw.

    Parameters
    ----------
    actor : 0 .. 11
    repetition : 0 .. 2
    seed : non-negative int; the same seed gives the same 36 throws (an int rather than a
        Generator because an actor's body must not depend on which throws are generated first)
    tracker_errors : False gives the ideal tracker: exact positions, confidence 1, nothing lost
        or skipped

    Returns
    -------
    list of SkeletonFrame
        stamps [s] from 0 at 30 fps (skipped frames missing), joints :data:`TRACKER_JOINTS`
    """
    body = actor_profile(actor, seed=seed)
    _check(repetition, N_REPETITIONS, "repetition")
    rng = np.random.default_rng([_seed(seed), 1, actor, repetition])
    times, pitch, elbow, extension = _motion(body, rng)
    positions = _joint_positions(body, pitch, elbow)
    confidence = np.ones(positions.shape[:2])
    present = np.ones(positions.shape[:2], dtype=bool)
    keep = np.ones(times.size, dtype=bool)
    if tracker_errors:
        sparse = (actor, repetition) in sparse_throws(seed=seed)
        _add_tracker_errors(rng, body, times, positions, confidence, present, keep,
                            extension if sparse else None)
    return [SkeletonFrame(stamp=float(times[i]),
                          joint_names=tuple(np.array(TRACKER_JOINTS)[present[i]]),
                          positions=positions[i, present[i]], confidence=confidence[i, present[i]])
            for i in np.flatnonzero(keep)]


def _motion(body: Actor, rng: np.random.Generator
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[float, float]]:
    """Frame stamps, shoulder pitch and elbow roll of the throw, and the extension's span [s]."""
    jitter = rng.uniform(0.93, 1.07)
    angle = rng.normal(0.0, 0.05, size=4)
    # Key poses (shoulder pitch, elbow roll) and the time to reach each from the previous one.
    keys = [
        (body.onset, body.rest_pitch, body.rest_elbow),                          # at rest
        (rng.uniform(0.6, 1.0), body.cocked_pitch + angle[0], body.cocked_elbow + angle[1]),
        (rng.uniform(0.08, 0.25), body.cocked_pitch + angle[0] + 0.05,            # cocked
         body.cocked_elbow + angle[1] + 0.03),
        (body.extension_time * rng.uniform(0.9, 1.1), body.release_pitch + angle[2],
         body.release_elbow + abs(angle[3])),                                     # release
        (rng.uniform(0.3, 0.5), rng.uniform(-0.3, 0.3), rng.uniform(0.2, 0.4)),   # follow through
        (rng.uniform(0.6, 0.9), body.rest_pitch, body.rest_elbow),                # lowered
        (0.3, body.rest_pitch, body.rest_elbow),                                  # rest
    ]
    durations = np.array([k[0] for k in keys]) * body.speed * jitter
    ends = np.cumsum(durations)
    poses = np.array([(k[1], k[2]) for k in keys])
    times = np.arange(int(ends[-1] * FRAME_RATE) + 1) / FRAME_RATE
    segment = np.minimum(np.searchsorted(ends, times, side="right"), len(keys) - 1)
    starts = ends - durations
    tau = np.clip((times - starts[segment]) / durations[segment], 0.0, 1.0)
    blend = tau ** 3 * (10.0 - 15.0 * tau + 6.0 * tau ** 2)  # minimum-jerk profile
    previous = poses[np.maximum(segment - 1, 0)]
    path = previous + blend[:, None] * (poses[segment] - previous)
    return times, path[:, 0], path[:, 1], (float(starts[3]), float(ends[3]))


def _joint_positions(body: Actor, pitch: np.ndarray, elbow: np.ndarray) -> np.ndarray:
    """(T, len(TRACKER_JOINTS), 3) noise-free joint positions in the sensor frame."""
    forward = np.array([-np.sin(body.yaw), 0.0, -np.cos(body.yaw)])
    up = np.array([0.0, 1.0, 0.0])
    right = np.cross(forward, up)
    neck = np.array(body.neck)
    torso = neck - body.torso_length * up
    r_shoulder = neck + body.shoulder_half_width * right - 0.03 * up
    l_shoulder = neck - body.shoulder_half_width * right - 0.03 * up
    # Upper arm at NAO shoulder pitch p: cos p forward - sin p up, tilted sideways by the
    # abduction; the elbow bends it towards the direction the pitch decreases in.
    cos_p, sin_p = np.cos(pitch)[:, None], np.sin(pitch)[:, None]
    sagittal = cos_p * forward - sin_p * up
    bend = sin_p * forward + cos_p * up
    upper = np.cos(body.abduction) * sagittal + np.sin(body.abduction) * right
    fore = np.cos(elbow)[:, None] * upper + np.sin(elbow)[:, None] * bend
    r_elbow = r_shoulder + body.upper_arm * upper
    r_hand = r_elbow + body.forearm * fore
    l_elbow = l_shoulder - body.upper_arm * up + 0.03 * forward
    l_hand = l_elbow - body.forearm * up + 0.06 * forward
    fixed = {"head": neck + 0.2 * up + 0.02 * forward, "neck": neck, "torso": torso,
             "left_shoulder": l_shoulder, "left_elbow": l_elbow, "left_hand": l_hand,
             "right_shoulder": r_shoulder, "left_hip": torso - 0.2 * up - 0.1 * right,
             "right_hip": torso - 0.2 * up + 0.1 * right}
    moving = {"right_elbow": r_elbow, "right_hand": r_hand}
    frames = pitch.size
    return np.stack([np.broadcast_to(moving[j] if j in moving else fixed[j], (frames, 3))
                     for j in TRACKER_JOINTS], axis=1).copy()


def _add_tracker_errors(rng: np.random.Generator, body: Actor, times: np.ndarray,
                        positions: np.ndarray, confidence: np.ndarray, present: np.ndarray,
                        keep: np.ndarray, sparse_span: tuple[float, float] | None) -> None:
    """Noise, low confidence, lost joints and skipped frames, in place."""
    frames, joints = confidence.shape
    sigma = body.noise_scale * np.array([_NOISE_LATERAL, _NOISE_LATERAL, _NOISE_DEPTH])
    positions += rng.normal(0.0, 1.0, positions.shape) * sigma
    is_arm = np.array([j in _RIGHT_ARM for j in TRACKER_JOINTS])
    p_low = np.where(is_arm, _P_LOW["arm"], _P_LOW["body"])
    p_lost = np.where(is_arm, _P_LOST["arm"], _P_LOST["body"])
    low = rng.random((frames, joints)) < p_low
    lost = rng.random((frames, joints)) < p_lost
    if sparse_span is not None:
        start, end = sparse_span
        around = (times >= start - 0.2) & (times <= end + 0.2)
        lost |= around[:, None] & is_arm[None, :] & (rng.random((frames, joints))
                                                      < _P_LOST_SPARSE)
    confidence[low] = rng.uniform(0.1, 0.45, int(low.sum()))
    positions[low] += rng.normal(0.0, _NOISE_LOW_CONFIDENCE, (int(low.sum()), 3))
    # A lost joint comes at the origin (OpenNI), as NaN, or not at all.
    how = rng.choice(3, size=int(lost.sum()), p=[0.7, 0.2, 0.1])
    lost_index = np.argwhere(lost)
    confidence[lost] = 0.0
    for (i, j), kind in zip(lost_index, how):
        if kind == 0:
            positions[i, j] = 0.0
        elif kind == 1:
            positions[i, j] = np.nan
        else:
            present[i, j] = False
    keep &= rng.random(frames) >= _P_SKIPPED_FRAME


def _seed(seed: int) -> int:
    return validation.count(seed, "seed")


def _check(value: int, limit: int, name: str) -> None:
    validation.count(value, name)
    if value >= limit:
        raise ValueError(f"{name} must be in 0 .. {limit - 1}, got {value}")
