"""The teach session's skeleton mode fed a stream the tracker never gives a joint of: every
frame is dropped and counted, the take is kept raw with the reason, and the learner's reader
refuses the bag by name."""
import numpy as np
import pytest

from lff_common.bags import (JOINT_STATE_TYPE, JOINT_STATES_TOPIC, SKELETON_TOPIC,
                             SKELETON_TYPE, BagError, SkeletonFrame, joint_state_message,
                             read_bag, read_demo_bag, skeleton_message)
from lff_common.bags.typestore import typestore
from lff_teach.config import TEACH
from lff_teach.synthetic_skeleton import throw_over_head
from lff_teach.teach_session import MAPPED_JOINTS_TOPIC, TeachSession


def without(frame: SkeletonFrame, joint: str, base: float = 100.0) -> SkeletonFrame:
    """The frame without ``joint``, stamped ``base`` s later (a zero stamp reads as none)."""
    keep = [i for i, name in enumerate(frame.joint_names) if name != joint]
    return SkeletonFrame(stamp=base + frame.stamp,
                         joint_names=tuple(frame.joint_names[i] for i in keep),
                         positions=frame.positions[keep], confidence=frame.confidence[keep])


def test_a_stream_missing_a_joint_in_every_frame_is_kept_raw_with_the_reason(tmp_path):
    session = TeachSession(TEACH.config({"mode": "skeleton", "output_dir": str(tmp_path),
                                         "task": "nao_basket"}))
    frames = [without(f, "right_elbow") for f in throw_over_head(2, 1, seed=0)]
    store = typestore()
    assert session.start().ok
    for k, frame in enumerate(frames):
        data = bytes(store.serialize_cdr(skeleton_message(frame), SKELETON_TYPE))
        assert session.on_skeleton(data, 1_000_000 * (k + 1)) is None      # never mapped
    reply = session.stop(1_000_000 * (len(frames) + 1))
    assert not reply.ok
    n = len(frames)
    assert "throw rejected by the refinement: no samples" in reply.message
    assert f"{n} of {n} frames dropped (missing joint {n})" in reply.message
    contents = read_bag(reply.bag_path)
    assert len(contents.messages[SKELETON_TOPIC]) == n                      # nothing lost
    assert not contents.messages.get(MAPPED_JOINTS_TOPIC)
    assert not contents.messages.get(JOINT_STATES_TOPIC)
    (_, info), = contents.messages["/lff/demo_info"]
    assert "missing joint" in info.note and not info.labelled
    first = contents.messages[SKELETON_TOPIC][0][1]
    assert "right_elbow" not in first.joint_names
    np.testing.assert_allclose([[p.x, p.y, p.z] for p in first.positions],
                               frames[0].positions)
    with pytest.raises(BagError, match=f"no messages on {JOINT_STATES_TOPIC}"):
        read_demo_bag(reply.bag_path)


def test_take_stamps_are_refused_in_skeleton_mode(tmp_path):
    session = TeachSession(TEACH.config({"mode": "skeleton", "output_dir": str(tmp_path),
                                         "task": "nao_basket"}))
    refused = session.start(from_stamp_ns=1)
    assert not refused.ok and "from_stamp_ns applies to kinesthetic and device takes" in \
        refused.message
    assert session.start().ok
    refused = session.stop(1, until_ns=1)
    assert not refused.ok and "until_stamp_ns applies" in refused.message and session.recording


def test_states_without_increasing_stamps_are_left_out_and_the_stop_says_so(tmp_path):
    """A publisher that does not stamp its joint states (all 0): the take keeps one state, and
    the stop's message says how many were left out and why, instead of a silent short take."""
    session = TeachSession(TEACH.config({"output_dir": str(tmp_path), "task": "flipup"}))
    assert session.start().ok
    store = typestore()
    for k in range(5):
        msg = joint_state_message(["wam/shoulder_pitch_joint"], [0.1 * k], stamp=0.0)
        session.on_joint_state(store.serialize_cdr(msg, JOINT_STATE_TYPE), k * 2_000_000)
    reply = session.stop(10_000_000)
    assert reply.ok and reply.samples == 1
    assert "left out 4 state(s)" in reply.message and "increasing header stamps" in reply.message
