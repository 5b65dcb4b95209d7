"""lff_msgs: the generated types import, round-trip through rclpy's serialisation, and rclpy's
CDR bytes equal what rosbags' independent serialiser writes for the same content."""
import math

import pytest
from builtin_interfaces.msg import Duration
from geometry_msgs.msg import Point
from rclpy.serialization import deserialize_message, serialize_message

from lff_msgs.action import RunSession
from lff_msgs.msg import DemoInfo, ModelStatus, Skeleton, TrialOutcome, TrialParameters
from lff_msgs.srv import (FitModel, LabelDemo, LabelTrial, QueryVelocity, ResetSim, StartDemo,
                          StopDemo, UpdateModel)
from lff_common.bags.typestore import typestore


def trial_outcome():
    m = TrialOutcome(trial_id=7, task="flipup", robot="wam", success=False,
                     label_source="auto", reward=0.25, grade=TrialOutcome.GRADE_BETTER,
                     duration=Duration(sec=2, nanosec=500_000_000),
                     bag_path="sessions/s1/trial_0007", note="fell back at 41 deg",
                     failure_mode="too_little")
    m.header.stamp.sec = 12
    m.header.frame_id = "world"
    return m


def model_status():
    return ModelStatus(method="dmm", joints=["wam/wrist_pitch_joint"], fitted=True,
                       n_components=3, n_points=2000, total_weight=2000.0,
                       log_likelihood=-1234.5, bic=2600.25, n_updates=4,
                       message="fitted", checkpoint="/tmp/m.npz")


def skeleton():
    return Skeleton(joint_names=["neck", "right_shoulder"],
                    positions=[Point(x=0.1, y=0.2, z=1.5), Point(x=-0.2, y=0.2, z=1.4)],
                    confidence=[1.0, 0.5])


def demo_info():
    return DemoInfo(task="flipup", robot="wam", joints=["wam/wrist_pitch_joint"], labelled=True,
                    success=False, failure_mode="too_much", reward=float("nan"),
                    demonstrator="scripted-1", kind="kinesthetic", note="")


def trial_parameters():
    return TrialParameters(trial_id=3, task="golf_wavy", names=["ball_x", "ball_y", "speed",
                                                               "angle"],
                           values=[0.8, -0.1, 1.9, 0.05], source="multidonut last",
                           proposals=2)


MESSAGES = [trial_outcome, model_status, skeleton, demo_info, trial_parameters]


def fields_equal(a, b):
    for name in a.get_fields_and_field_types():
        x, y = getattr(a, name), getattr(b, name)
        if isinstance(x, float) and math.isnan(x):
            assert math.isnan(y), name
        elif hasattr(x, "get_fields_and_field_types"):
            fields_equal(x, y)
        elif isinstance(x, list) and x and hasattr(x[0], "get_fields_and_field_types"):
            assert len(x) == len(y)
            for u, v in zip(x, y):
                fields_equal(u, v)
        else:
            assert list(x) == list(y) if hasattr(x, "__len__") and not isinstance(x, str) \
                else x == y, name


@pytest.mark.parametrize("make", MESSAGES, ids=lambda f: f.__name__)
def test_rclpy_round_trip(make):
    msg = make()
    back = deserialize_message(serialize_message(msg), type(msg))
    fields_equal(msg, back)


def to_rosbags(msg, store):
    """The same content as a rosbags message object, built field by field."""
    typename = f"{type(msg).__module__.split('.')[0]}/msg/{type(msg).__name__}"
    cls = store.types[typename]
    kwargs = {}
    for name, ftype in msg.get_fields_and_field_types().items():
        value = getattr(msg, name)
        if hasattr(value, "get_fields_and_field_types"):
            value = to_rosbags(value, store)[0]
        elif isinstance(value, list) and value and hasattr(value[0], "get_fields_and_field_types"):
            value = [to_rosbags(v, store)[0] for v in value]
        elif ftype.startswith("sequence<float") or ftype.startswith("sequence<double"):
            import numpy as np
            value = np.asarray(value, dtype=np.float32 if "float>" in ftype else np.float64)
        kwargs[name] = value
    return cls(**kwargs), typename


@pytest.mark.parametrize("make", MESSAGES, ids=lambda f: f.__name__)
def test_rclpy_cdr_equals_rosbags_cdr(make):
    msg = make()
    store = typestore()
    other, typename = to_rosbags(msg, store)
    ours = bytes(store.serialize_cdr(other, typename))
    theirs = serialize_message(msg)
    assert len(ours) == len(theirs)
    # Fast CDR leaves alignment padding uninitialised where rosbags writes zeros: the bytes may
    # differ only where rosbags wrote a padding zero, and each side must decode the other's
    # bytes to the same content.
    assert all(ours[i] == 0 for i in range(len(ours)) if ours[i] != theirs[i])
    fields_equal(deserialize_message(ours, type(msg)), msg)
    assert bytes(store.serialize_cdr(store.deserialize_cdr(theirs, typename), typename)) == ours


def test_services_and_action_types_import():
    for srv in (FitModel, LabelDemo, LabelTrial, QueryVelocity, ResetSim, StartDemo, StopDemo,
                UpdateModel):
        assert srv.Request() is not None and srv.Response() is not None
    goal = RunSession.Goal(task="flipup", max_trials=10)
    assert deserialize_message(serialize_message(goal), RunSession.Goal).max_trials == 10
    assert TrialOutcome.GRADE_WORSE == -1 and TrialOutcome.GRADE_BETTER == 1
