"""Skeleton to NAO arm angles ([MRM13] Eqs. 1-4, math.md §7) against hand-computed poses and an
independent atan2 formulation; frames with unusable joints are dropped and counted."""
import numpy as np
import pytest

from lff_common.bags import SkeletonFrame
from lff_teach.skeleton import (ARM_JOINTS, DEGENERATE_LIMB, LOW_CONFIDENCE, MISSING_JOINT,
                                NON_FINITE, arm_angles, track_right_arm)

NECK = np.array([0.1, 0.5, 2.5])
SHOULDER = NECK + [0.2, 0.0, 0.0]  # the demonstrator's right is +x in the sensor frame
UP, DOWN = np.array([0.0, 1.0, 0.0]), np.array([0.0, -1.0, 0.0])
FORWARD, BACK = np.array([0.0, 0.0, -1.0]), np.array([0.0, 0.0, 1.0])  # facing the sensor
SIDE = np.array([1.0, 0.0, 0.0])


def pose(upper_arm_direction, forearm_direction, upper=0.3, fore=0.25):
    direction = np.asarray(upper_arm_direction, float)
    elbow = SHOULDER + upper * direction / np.linalg.norm(direction)
    forearm = np.asarray(forearm_direction, float)
    hand = elbow + fore * forearm / np.linalg.norm(forearm)
    return NECK, SHOULDER, elbow, hand


@pytest.mark.parametrize("name, upper, fore, expected", [
    # (roll, pitch, elbow_roll, elbow_yaw), worked out by hand from Eqs. 1-4
    ("arm straight down", DOWN, DOWN, (0.0, np.pi / 2, 0.0, np.pi / 2)),
    ("arm forward", FORWARD, FORWARD, (0.0, 0.0, 0.0, 0.0)),
    ("arm straight up", UP, UP, (0.0, -np.pi / 2, 0.0, -np.pi / 2)),
    ("elbow at 90 degrees, forearm up", FORWARD, UP, (0.0, 0.0, np.pi / 2, -np.pi / 2)),
    ("elbow at 90 degrees, arm down, forearm forward", DOWN, FORWARD,
     (0.0, np.pi / 2, np.pi / 2, 0.0)),
    ("arm raised sideways", SIDE, SIDE, (np.pi / 2, 0.0, 0.0, 0.0)),
    # Eq. 2's three branches
    ("in front, 45 degrees up (z < 0)", UP + FORWARD, UP + FORWARD,
     (0.0, -np.pi / 4, 0.0, -np.pi / 4)),
    ("behind, 45 degrees down (z >= 0, y < 0)", DOWN + BACK, DOWN + BACK,
     (0.0, 3 * np.pi / 4, 0.0, np.pi / 4)),
    ("behind, 45 degrees up (z >= 0, y >= 0)", UP + BACK, UP + BACK,
     (0.0, -3 * np.pi / 4, 0.0, -np.pi / 4)),
])
def test_hand_computed_poses(name, upper, fore, expected):
    angles = arm_angles(*pose(upper, fore))
    np.testing.assert_allclose(angles, expected, atol=1e-12, err_msg=name)


def test_pitch_branches_meet_atan2_and_cover_the_circle():
    rng = np.random.default_rng(7)
    v = rng.normal(size=(2000, 3))
    w = rng.normal(size=(2000, 3))
    neck = np.zeros((2000, 3))
    shoulder = neck + [0.2, 0.0, 0.0]
    angles = arm_angles(neck, shoulder, shoulder + v, shoulder + v + w)
    # independent forms: atan2 for the sagittal angle, cross/dot for angles between vectors
    np.testing.assert_allclose(angles.pitch, np.arctan2(-v[:, 1], -v[:, 2]), atol=1e-12)
    between_vw = np.arctan2(np.linalg.norm(np.cross(v, w), axis=1), np.sum(v * w, axis=1))
    np.testing.assert_allclose(angles.elbow_roll, between_vw, atol=1e-9)
    u = shoulder - neck
    between_uv = np.arctan2(np.linalg.norm(np.cross(u, v), axis=1), np.sum(u * v, axis=1))
    np.testing.assert_allclose(angles.roll, np.pi / 2 - between_uv, atol=1e-9)
    np.testing.assert_allclose(angles.elbow_yaw,
                               -np.arcsin(w[:, 1] / np.linalg.norm(w, axis=1)), atol=1e-12)
    # all three branches were exercised and the pitch stays in (-pi, pi]
    front = v[:, 2] < 0
    assert front.any() and (~front & (v[:, 1] < 0)).any() and (~front & (v[:, 1] >= 0)).any()
    assert np.all(np.abs(angles.pitch) <= np.pi)


def test_angles_do_not_depend_on_where_the_person_stands_or_their_size():
    frames = [pose(UP + FORWARD, UP + BACK), pose(DOWN, FORWARD)]
    points = [np.stack(joint) for joint in zip(*frames)]
    base = arm_angles(*points)
    moved = arm_angles(*(p + [0.7, -0.2, 1.1] for p in points))
    scaled = arm_angles(*(1.3 * p for p in points))
    np.testing.assert_allclose(moved, base, atol=1e-12)
    np.testing.assert_allclose(scaled, base, atol=1e-12)
    for row, frame in enumerate(frames):  # vectorised equals frame by frame
        np.testing.assert_allclose([a[row] for a in base], arm_angles(*frame), atol=1e-15)


@pytest.mark.parametrize("change, message", [
    (lambda p: (p[0], p[1], p[2] * np.nan, p[3]), "must be finite"),
    (lambda p: (p[0], p[1], p[1], p[3]), "upper arm has zero length"),
    (lambda p: (p[0], p[0], p[2], p[3]), "neck -> right_shoulder has zero length"),
    (lambda p: (p[0], p[1], p[2], p[2]), "forearm has zero length"),
    (lambda p: (p[0][:2], p[1], p[2], p[3]), "shape"),
    (lambda p: (np.stack([p[0]] * 2), p[1], p[2], p[3]), "one shape"),
])
def test_bad_input_is_refused(change, message):
    with pytest.raises(ValueError, match=message):
        arm_angles(*change(pose(DOWN, DOWN)))


def frame(stamp, points, confidence=(1.0, 1.0, 1.0, 1.0), names=ARM_JOINTS):
    return SkeletonFrame(stamp=stamp, joint_names=tuple(names), positions=np.array(points),
                         confidence=np.array(confidence, dtype=float))


def test_track_drops_and_counts_unusable_frames_and_maps_the_rest():
    good = np.stack(pose(DOWN, FORWARD))
    frames = [
        frame(0.0, good),
        frame(1 / 30, good[:3], names=ARM_JOINTS[:3], confidence=(1, 1, 1)),  # hand missing
        frame(2 / 30, np.where(np.arange(4)[:, None] == 2, np.nan, good)),    # NaN elbow
        frame(3 / 30, good, confidence=(1, 1, 0.3, 1)),                       # low confidence
        frame(4 / 30, good, confidence=(1, 1, np.nan, 1)),                    # NaN confidence
        frame(5 / 30, np.vstack([good[:3], good[2]])),                      # hand on elbow
        frame(6 / 30, np.stack(pose(FORWARD, UP))),
    ]
    track = track_right_arm(frames)
    assert track.kept.tolist() == [True, False, False, False, False, False, True]
    assert track.dropped == {MISSING_JOINT: 1, NON_FINITE: 1, LOW_CONFIDENCE: 2,
                             DEGENERATE_LIMB: 1}
    assert (track.n_frames, track.n_kept) == (7, 2)
    np.testing.assert_allclose(track.stamps, [0.0, 6 / 30])
    np.testing.assert_allclose(track.angles.elbow_roll, [np.pi / 2, np.pi / 2], atol=1e-12)
    np.testing.assert_allclose(track.angles.pitch, [np.pi / 2, 0.0], atol=1e-12)


def test_track_uses_joints_by_name_in_any_order_among_other_joints():
    good = np.stack(pose(DOWN, FORWARD))
    names = ("head", "right_hand", "torso", "right_elbow", "neck", "right_shoulder")
    points = np.array([[0, 0.7, 2.5], good[3], [0, 0.2, 2.5], good[2], good[0], good[1]])
    track = track_right_arm([frame(0.0, points, confidence=[1.0] * 6, names=names)])
    np.testing.assert_allclose([a[0] for a in track.angles], arm_angles(*good), atol=1e-15)


def test_track_lowers_its_bar_when_told():
    good = np.stack(pose(DOWN, FORWARD))
    frames = [frame(0.0, good, confidence=(1, 1, 0.3, 1))]
    assert track_right_arm(frames, min_confidence=0.25).n_kept == 1
    assert track_right_arm(frames, min_confidence=0.5).n_kept == 0


def test_track_refuses_bad_arguments():
    good = np.stack(pose(DOWN, FORWARD))
    with pytest.raises(ValueError, match="stamps must increase"):
        track_right_arm([frame(0.1, good), frame(0.1, good)])
    with pytest.raises(ValueError, match="at least one"):
        track_right_arm([])
    with pytest.raises(ValueError, match="min_confidence"):
        track_right_arm([frame(0.0, good)], min_confidence=1.5)
    with pytest.raises(ValueError, match="one row per joint"):
        SkeletonFrame(stamp=0.0, joint_names=ARM_JOINTS, positions=good[:3],
                      confidence=np.ones(4))
    with pytest.raises(ValueError, match="repeat"):
        SkeletonFrame(stamp=0.0, joint_names=("neck", "neck"), positions=good[:2],
                      confidence=np.ones(2))
