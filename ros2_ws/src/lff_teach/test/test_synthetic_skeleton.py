"""Synthetic Throw Over Head actors ([MRM13] Sect. VI): 12 actors x 3 throws at 30 fps,
reproducible, varied, with tracker errors, and two throws too sparse to use."""
import numpy as np
import pytest

from lff_teach.refinement import NAO_RIGHT_ARM_LIMITS, RefinementError, refine_skeleton_throw
from lff_teach.skeleton import ARM_JOINTS, track_right_arm
from lff_teach.synthetic_skeleton import (FRAME_RATE, N_ACTORS, N_REPETITIONS, TRACKER_JOINTS,
                                          sparse_throws, throw_over_head)

SEED = 2013


def positions(frames, joint):
    """(T, 3) positions of ``joint``; NaN where the tracker left it out of a frame."""
    return np.array([f.positions[f.joint_names.index(joint)] if joint in f.joint_names
                     else np.full(3, np.nan) for f in frames])


def test_frames_come_at_30_fps_with_the_tracker_joints():
    frames = throw_over_head(4, 1, seed=SEED)
    ticks = np.array([f.stamp for f in frames]) * FRAME_RATE
    assert FRAME_RATE == 30.0
    np.testing.assert_allclose(ticks, np.round(ticks), atol=1e-9)  # skipped frames leave gaps
    assert frames[0].stamp == 0.0 and 2.0 < frames[-1].stamp < 8.0
    assert {"neck", "right_shoulder", "right_elbow", "right_hand", "head", "torso",
            "left_shoulder"} <= set(TRACKER_JOINTS)
    ideal = throw_over_head(4, 1, seed=SEED, tracker_errors=False)
    assert all(f.joint_names == TRACKER_JOINTS for f in ideal)
    assert all(np.all(f.confidence == 1.0) and np.isfinite(f.positions).all() for f in ideal)


def test_same_seed_same_throws_other_seed_other_throws():
    a = throw_over_head(7, 2, seed=SEED)
    b = throw_over_head(7, 2, seed=SEED)
    c = throw_over_head(7, 2, seed=SEED + 1)
    assert [f.stamp for f in a] == [f.stamp for f in b]
    for x, y in zip(a, b):
        assert x.joint_names == y.joint_names
        np.testing.assert_array_equal(x.positions, y.positions)
        np.testing.assert_array_equal(x.confidence, y.confidence)
    assert len(a) != len(c) or not np.allclose(positions(a, "neck"), positions(c, "neck"))
    assert sparse_throws(seed=SEED) == sparse_throws(seed=SEED)


def test_each_actor_keeps_one_body_and_actors_differ():
    def limbs(actor, repetition):
        frames = throw_over_head(actor, repetition, seed=SEED, tracker_errors=False)
        shoulder, elbow, hand = (positions(frames, j) for j in ARM_JOINTS[1:])
        upper = np.linalg.norm(elbow - shoulder, axis=1)
        fore = np.linalg.norm(hand - elbow, axis=1)
        assert np.ptp(upper) < 1e-9 and np.ptp(fore) < 1e-9  # rigid limbs within a throw
        return upper[0], fore[0]

    bodies = np.array([[limbs(actor, r) for r in range(N_REPETITIONS)]
                       for actor in range(N_ACTORS)])
    np.testing.assert_allclose(bodies, bodies[:, :1].repeat(N_REPETITIONS, axis=1), atol=1e-9)
    upper = bodies[:, 0, 0]
    assert np.ptp(upper) > 0.03 and 0.2 < upper.min() and upper.max() < 0.4
    assert len(np.unique(np.round(upper, 6))) == N_ACTORS


def test_the_motion_raises_the_arm_bends_the_elbow_then_extends():
    track = track_right_arm(throw_over_head(0, 0, seed=SEED, tracker_errors=False))
    elbow, pitch = track.angles.elbow_roll, track.angles.pitch
    peak = int(np.argmax(elbow))
    assert track.n_kept == track.n_frames
    assert elbow[0] < 0.5 and elbow[peak] > 2.0 and elbow[peak:].min() < 0.4
    assert pitch[0] > 1.2                # arm down at rest
    assert pitch[peak] < -1.5            # raised over the head when most bent
    assert pitch[-1] > 1.2               # and back down at the end


def test_the_tracker_drops_joints_and_frames_now_and_then():
    dropped = skipped = 0
    for actor in range(N_ACTORS):
        frames = throw_over_head(actor, 0, seed=SEED)
        ideal = throw_over_head(actor, 0, seed=SEED, tracker_errors=False)
        skipped += len(ideal) - len(frames)
        track = track_right_arm(frames)
        dropped += track.n_frames - track.n_kept
        noise = positions(frames, "torso") - positions(ideal, "torso")[
            np.isin([f.stamp for f in ideal], [f.stamp for f in frames])]
        finite = np.isfinite(noise).all(axis=1) & (np.abs(noise) < 0.1).all(axis=1)
        assert 0.001 < np.std(noise[finite][:, 0]) < 0.02
    assert skipped > 0 and dropped > 0


def test_refinement_rejects_exactly_the_sparse_throws_and_the_rest_vary():
    sparse = sparse_throws(seed=SEED)
    assert len(sparse) == 2
    rejected, peaks, durations = {}, [], []
    lower, upper = NAO_RIGHT_ARM_LIMITS["RShoulderPitch"]
    for actor in range(N_ACTORS):
        for repetition in range(N_REPETITIONS):
            try:
                refined = refine_skeleton_throw(throw_over_head(actor, repetition, seed=SEED))
            except RefinementError as exc:
                rejected[(actor, repetition)] = exc.reason
                continue
            pitch = refined.shoulder_pitch
            assert np.all((pitch >= lower) & (pitch <= upper))
            np.testing.assert_allclose(np.diff(refined.stamps), 1 / 30.0, atol=1e-9)
            peaks.append(np.max(np.diff(pitch)) * 30.0)
            durations.append(refined.stamps[-1] - refined.stamps[0])
    assert set(rejected) == sparse
    assert all("too sparse" in reason and "frames dropped" in reason
               for reason in rejected.values())
    assert len(peaks) == 34
    # short and long throws: the peak velocity and the timing differ between throws
    assert np.std(peaks) / np.mean(peaks) > 0.1
    assert np.ptp(durations) > 0.15


@pytest.mark.parametrize("args, message", [
    ((12, 0), "actor must be in 0 .. 11"),
    ((0, 3), "repetition must be in 0 .. 2"),
    ((-1, 0), "actor must be >= 0"),
])
def test_out_of_range_throws_are_refused(args, message):
    with pytest.raises(ValueError, match=message):
        throw_over_head(*args, seed=SEED)
    with pytest.raises(ValueError, match="seed"):
        throw_over_head(0, 0, seed=-3)
