"""What the teach node does, without ROS: one demonstration (a take) recorded at a time.

The node hands over the raw CDR bytes it receives and the time it received them; this module
writes the bag, maps skeleton frames to NAO joints, refines the throw at stop and labels.

A take
------
- ``start`` opens ``<output_dir>/<task>_<YYYYmmdd-HHMMSS>_<n>`` (local wall-clock time, ``n``
  the smallest number >= 1 whose bag and ``.partial`` do not exist: never an overwrite) through
  :class:`~lff_common.bags.BagRecorder`, so the bag exists under its name only once closed.
- Every message is logged at its receive time (the node's clock: sim time under use_sim_time);
  the header stamps stay inside the messages, where the readers take the sample times from.
- Kinesthetic: /joint_states messages go into the bag byte for byte. Only the first one is
  decoded, to learn the joint names (``joints`` empty: all of them, in its order) or to check
  that the chosen joints are there. Which messages belong to the take is decided by their header
  stamps (:class:`~lff_common.bags.StampWindow`), not by when they are handled: each stamp once
  and in increasing order (a re-published state is not recorded twice), from ``from_stamp_ns``
  on when the start gives one (the state a sim's reset published: whatever of the trial before
  is still queued is left out); a stop with ``until_stamp_ns`` (see the node) closes the take
  once the state at that stamp is in, and such a take is checked whole: its first state at
  ``from_stamp_ns``, its last at or after ``until_stamp_ns``, no stamp gap in between
  (otherwise it is kept, and the stop's reply has ok=false and says what is missing).
- Device ([HDM20] Sect. IV-A): the teaching device tip's tracked poses
  (geometry_msgs/PoseStamped on ``pose_topic``) belong to the take by their header stamps as
  kinesthetic states do (``from_stamp_ns``, ``until_stamp_ns``, each stamp once; the check for
  a whole take counts every pose heard, kept or not); they are kept at ``sample_rate``
  (:func:`sample_due`: a pose whose stamp is at least one sample period, less 1 %, after the
  last kept one) and go into the bag byte for byte on
  :data:`~lff_common.bags.TRACKED_POSE_TOPIC`; DemoInfo ``kind`` device, ``joints``
  :data:`DEVICE_COORDINATES` (the coordinates demonstrated).
- Skeleton: each /skeleton frame is decoded and mapped to NAO right-arm joints
  (:data:`NAO_ARM_JOINTS`); frames the tracker got wrong (a missing, non-finite, low-confidence
  or collapsed arm joint), malformed messages and frames not newer than the last one are dropped
  and counted, never mapped. The bag gets the raw frames on /skeleton, the unrefined mapped
  angles on :data:`MAPPED_JOINTS_TOPIC`, and at stop the refined throw ([MRM13] Sect. IV) on
  /joint_states: RShoulderPitch alone, 30 fps, header stamps on the frames' clock, logged at the
  receive time of the first frame plus the stamp's offset from that frame's.
- ``stop`` writes /lff/demo_info (labelled when the take was started with a label) and closes
  the bag. A take that recorded nothing usable (no /joint_states message, chosen joints absent,
  no skeleton frame, a write error) is dropped: nothing is left on disk. A throw the refinement
  rejects (too sparse, thresholds never crossed) is kept, with its raw frames and mapped angles
  but no /joint_states, so that the learner refuses it by name; the reason is in the DemoInfo
  note and the reply, which then has ok=false.
- ``label`` rewrites the DemoInfo of the last kept bag or of a named one.
"""
from __future__ import annotations

import math
import re
import threading
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from lff_common.bags import (DEMO_INFO_TOPIC, DEMO_INFO_TYPE, JOINT_STATE_TYPE,
                             JOINT_STATES_TOPIC, PARTIAL_SUFFIX, POSE_STAMPED_TYPE,
                             TRACKED_POSE_TOPIC, QOS_LATCHED, SKELETON_TOPIC,
                             SKELETON_TYPE, BagError, BagRecorder, DemoInfoData, StampWindow,
                             demo_info_message, joint_state_message, label_bag, seconds_to_ns,
                             skeleton_frame)
from lff_common.bags.messages import NANOSECONDS, header_stamp_ns
from lff_common.bags.poses import DEVICE_COORDINATES
from lff_common.bags.reader import decode_cdr
from lff_teach.refinement import THROW_JOINT, RefinementError, ThrowRefinement, refine_throw
from lff_teach.skeleton import ArmAngles, track_right_arm
from lff_common.bags.typestore import typestore

#: The robot each mode records when the ``robot`` parameter is empty.
DEFAULT_ROBOTS = {"kinesthetic": "wam", "skeleton": "nao", "device": "ur5"}
#: StartDemo.label values; empty: label later with ~/label.
LABELS = ("success", "failure", "")
#: The bag topic of the unrefined skeleton-to-NAO angles (sensor_msgs/JointState).
MAPPED_JOINTS_TOPIC = "/teach/mapped_joints"
#: NAO joints a skeleton frame maps to, in the order of the mapped JointState messages.
NAO_ARM_JOINTS = ("RShoulderPitch", "RShoulderRoll", "RElbowYaw", "RElbowRoll")
#: Drop reasons of the teach node on top of track_right_arm's.
MALFORMED = "malformed message"
NOT_NEWER = "stamp not after the previous frame's"

_TASK_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
#: The modes whose takes are bounded by stamps (StartDemo.from_stamp_ns, StopDemo.until_stamp_ns).
STAMPED_MODES = ("kinesthetic", "device")


def sample_due(last_ns: int | None, stamp_ns: int, sample_rate: float) -> bool:
    """Whether a device pose stamped ``stamp_ns`` [ns] is kept at ``sample_rate`` [Hz] after
    the last kept one's ``last_ns`` (None: none kept yet): one sample period later, less 1 %."""
    return last_ns is None or stamp_ns - last_ns >= 0.99 * NANOSECONDS / sample_rate


@dataclass(frozen=True)
class Reply:
    """The answer to a start, stop or label request (the fields of the services' responses).

    Attributes
    ----------
    ok : whether it did what was asked (stop: a usable demonstration was kept)
    message : what was done, or why not
    bag_path : the bag concerned ("" when none)
    duration : recorded span of /joint_states [s] (stop only)
    samples : /joint_states messages in the bag (stop only)
    """

    ok: bool
    message: str
    bag_path: str = ""
    duration: float = 0.0
    samples: int = 0


@dataclass(frozen=True)
class MappedFrame:
    """One skeleton frame as NAO joints: ``positions`` (4,) [rad] in :data:`NAO_ARM_JOINTS`
    order, at the frame's ``stamp`` [s]."""

    stamp: float
    positions: np.ndarray


@dataclass
class _Take:
    """The recording in progress."""

    recorder: BagRecorder
    task: str
    demonstrator: str
    label: str
    failure_mode: str
    note: str
    joints: tuple[str, ...] = ()
    window: StampWindow = field(default_factory=StampWindow)  # the states' (poses') stamps
    first_ns: int | None = None
    last_ns: int = 0
    problem: str = ""  # why the take cannot be kept; set once, the take then ignores input
    # skeleton mode
    frames: int = 0
    dropped: Counter = field(default_factory=Counter)
    first_stamp: float = 0.0
    last_stamp: float = -math.inf
    stamps: list[float] = field(default_factory=list)
    elbow_roll: list[float] = field(default_factory=list)
    # device mode
    last_pose_ns: int | None = None

    def received(self, now_ns: int) -> None:
        if self.first_ns is None:
            self.first_ns = now_ns
        self.last_ns = max(self.last_ns, now_ns)


def nao_arm_angles(angles: ArmAngles) -> np.ndarray:
    """Right-arm angles of [MRM13] Eqs. 1-4 as NAO joints (math.md §7).

    Parameters
    ----------
    angles : arrays of shape (T,) [rad]

    Returns
    -------
    ndarray, shape (T, 4)
        [rad] in :data:`NAO_ARM_JOINTS` order: RShoulderPitch = beta, RShoulderRoll = -alpha
        (NAO's roll is negative outwards), RElbowYaw = delta, RElbowRoll = gamma
    """
    return np.stack([angles.pitch, -angles.roll, angles.elbow_yaw, angles.elbow_roll], axis=-1)


def new_bag_path(output_dir: Path, task: str, wall_time: float) -> Path:
    """``<output_dir>/<task>_<YYYYmmdd-HHMMSS>_<n>`` with the first ``n`` >= 1 not taken.

    Parameters
    ----------
    output_dir : the directory of the bags
    task : a plain name (letters, digits, ``_ . -``)
    wall_time : seconds since the epoch, printed in local time
    """
    stem = f"{task}_{time.strftime('%Y%m%d-%H%M%S', time.localtime(wall_time))}"
    n = 1
    while ((output_dir / f"{stem}_{n}").exists()
           or (output_dir / f"{stem}_{n}{PARTIAL_SUFFIX}").exists()):
        n += 1
    return output_dir / f"{stem}_{n}"


def dropped_summary(frames: int, dropped: Counter) -> str:
    """``"3 of 120 frames dropped (low confidence 2, missing joint 1)"``."""
    total = sum(dropped.values())
    reasons = ", ".join(f"{reason} {n}" for reason, n in dropped.items() if n)
    return f"{total} of {frames + dropped[MALFORMED] + dropped[NOT_NEWER]} frames dropped" + (
        f" ({reasons})" if reasons else "")


class TeachSession:
    """Start, stop and label demonstrations; feed it the messages the node receives.

    Parameters
    ----------
    config : the teach node's parameters (a config of :data:`lff_teach.config.TEACH`): mode,
        output_dir, joints, task, robot (empty: :data:`DEFAULT_ROBOTS` of the mode),
        demonstrator, state_topic and the throw refinement's
    log_error : called with a one-line message when a take goes wrong while recording (a write
        error, a /joint_states message without the chosen joints)

    Notes
    -----
    Every method may be called from any thread (a lock serialises them); relabelling copies a
    bag outside the lock, so a relabel from another thread does not hold up recording.
    """

    def __init__(self, config: Any,
                 log_error: Callable[[str], None] = lambda message: None) -> None:
        self.config = config
        self.output_dir = Path(config.output_dir)
        self.robot = config.robot or DEFAULT_ROBOTS[config.mode]
        self.refinement = ThrowRefinement(
            start_angle=config.start_angle, end_angle=config.end_angle,
            target=(config.target_min, config.target_max), rate=config.resample_rate,
            max_gap=config.max_gap, min_samples=config.min_samples,
            min_confidence=config.min_confidence)
        self._log_error = log_error
        self._lock = threading.Lock()
        self._take: _Take | None = None
        self._last: Path | None = None

    @property
    def recording(self) -> bool:
        """True between a successful start and the next stop."""
        return self._take is not None

    def start(self, *, task: str = "", demonstrator: str = "", label: str = "",
              failure_mode: str = "", note: str = "", from_stamp_ns: int = 0,
              wall_time: float | None = None) -> Reply:
        """Open a new bag and start recording (StartDemo).

        Parameters
        ----------
        task, demonstrator : empty: the config's
        label : ``"success"``, ``"failure"`` or ``""`` (label later)
        failure_mode : the failure kind, with ``label="failure"`` only
        note : stored in DemoInfo.note
        from_stamp_ns : kinesthetic and device: states (poses) stamped earlier [ns] are not
            recorded, and the take is whole only with its first state stamped this (0: from
            the first one heard)
        wall_time : seconds since the epoch for the bag name (default: now)

        Returns
        -------
        Reply
            ok=false (nothing opened) while recording, for a bad label or task, a start stamp
            in skeleton mode, or an output directory where the bag cannot be created
            (the message names it)
        """
        task = task or self.config.task
        demonstrator = demonstrator or self.config.demonstrator
        with self._lock:
            if self._take is not None:
                return Reply(False, f"already recording {self._take.recorder.path}: stop first",
                             str(self._take.recorder.path))
            if not _TASK_NAME.match(task):
                return Reply(False, f"task must be a plain name (letters, digits, _ . -), got "
                                    f"{task!r}: give StartDemo.task or set the task parameter")
            if label not in LABELS:
                return Reply(False, f"label must be 'success', 'failure' or empty, got {label!r}")
            if failure_mode and label != "failure":
                return Reply(False, f"failure_mode {failure_mode!r} needs label 'failure', got "
                                    f"{label or 'no label'!r}")
            if from_stamp_ns and self.config.mode not in STAMPED_MODES:
                return Reply(False, f"from_stamp_ns applies to kinesthetic and device takes, "
                                    f"not to {self.config.mode} mode: give 0")
            try:
                path = new_bag_path(self.output_dir, task,
                                    time.time() if wall_time is None else wall_time)
                recorder = BagRecorder(path)
                self._add_topics(recorder)
            except BagError as exc:
                return Reply(False, f"cannot record: {exc}")
            except OSError as exc:  # e.g. a directory on the way that cannot be searched
                return Reply(False, f"cannot record into {self.output_dir}: {exc}")
            self._take = _Take(recorder=recorder, task=task, demonstrator=demonstrator,
                               label=label, failure_mode=failure_mode, note=note,
                               window=StampWindow(from_stamp_ns),
                               joints=(THROW_JOINT,) if self.config.mode == "skeleton" else
                               DEVICE_COORDINATES if self.config.mode == "device" else ())
            labelled = f", labelled {label}{' ' + failure_mode if failure_mode else ''}" \
                if label else ", not labelled yet"
            return Reply(True, f"recording {self.config.mode} demonstration of {task} into "
                               f"{path}{labelled}", str(path))

    def on_joint_state(self, data: bytes, now_ns: int) -> None:
        """A /joint_states message (raw CDR) received at ``now_ns`` [ns]; kinesthetic mode."""
        with self._lock:
            take = self._take
            if take is None or take.problem or self.config.mode != "kinesthetic":
                return
            try:
                stamp_ns = header_stamp_ns(data)  # 500 Hz: the stamp without decoding
            except ValueError:
                self._fail(take, f"a {self.config.state_topic} message is too short to be a "
                                 f"joint state")
                return
            if not take.window.accept(stamp_ns):
                return
            if take.first_ns is None and not self._check_joints(take, data):
                return
            take.received(now_ns)
            self._write(take, take.recorder.write, JOINT_STATES_TOPIC, now_ns, data)

    def on_pose(self, data: bytes, now_ns: int) -> bool:
        """A tracked PoseStamped (raw CDR) received at ``now_ns`` [ns]; device mode.

        Returns
        -------
        bool
            whether it was recorded (a take runs, the pose belongs to it by its stamp and is
            one sample period after the last recorded one)
        """
        with self._lock:
            take = self._take
            if take is None or take.problem or self.config.mode != "device":
                return False
            try:
                stamp_ns = header_stamp_ns(data)
            except ValueError:
                self._fail(take, f"a {self.config.pose_topic} message is too short to be a pose")
                return False
            if not (take.window.accept(stamp_ns)
                    and sample_due(take.last_pose_ns, stamp_ns, self.config.sample_rate)):
                return False
            take.last_pose_ns = stamp_ns
            take.received(now_ns)
            self._write(take, take.recorder.write, TRACKED_POSE_TOPIC, now_ns, data)
            return not take.problem

    def on_action(self, data: bytes, now_ns: int) -> None:
        """A message of ``action_topic`` (raw CDR) received at ``now_ns``; recorded as is under
        that name while a kinesthetic take is on (after its first state)."""
        with self._lock:
            take = self._take
            if take is None or take.problem or take.first_ns is None:
                return
            take.received(now_ns)
            self._write(take, take.recorder.write, self.config.action_topic, now_ns, data)

    def on_skeleton(self, data: bytes, now_ns: int) -> MappedFrame | None:
        """A /skeleton message (raw CDR) received at ``now_ns`` [ns]; skeleton mode.

        Returns
        -------
        MappedFrame or None
            the frame as NAO joints (also while not recording, for viewing); None for a frame
            that cannot be mapped (malformed, or an arm joint missing, non-finite, of low
            confidence or collapsed)
        """
        if self.config.mode != "skeleton":
            return None
        try:
            frame = skeleton_frame(decode_cdr(typestore(), data, SKELETON_TYPE), now_ns)
        except Exception:  # a damaged payload can fail the CDR decoder in any way
            frame = None
        mapped = None
        track = None
        if frame is not None:
            track = track_right_arm([frame], min_confidence=self.refinement.min_confidence)
            if track.n_kept:
                mapped = MappedFrame(frame.stamp, nao_arm_angles(track.angles)[0])
        with self._lock:
            take = self._take
            if take is None or take.problem:
                return mapped
            if track is None:
                take.dropped[MALFORMED] += 1
                return None
            if frame.stamp <= take.last_stamp:
                take.dropped[NOT_NEWER] += 1
                return mapped
            if take.first_ns is None:
                take.first_stamp = frame.stamp
            take.received(now_ns)
            take.last_stamp = frame.stamp
            take.frames += 1
            take.dropped.update(track.dropped)
            self._write(take, take.recorder.write, SKELETON_TOPIC, now_ns, data)
            if mapped is not None and not take.problem:
                take.stamps.append(frame.stamp)
                take.elbow_roll.append(float(track.angles.elbow_roll[0]))
                self._write(take, take.recorder.write_message, MAPPED_JOINTS_TOPIC, now_ns,
                            joint_state_message(NAO_ARM_JOINTS, mapped.positions,
                                                stamp=frame.stamp))
        return mapped

    def recorded(self, until_ns: int) -> bool:
        """Whether a stop with ``until_ns`` [ns] need not wait any longer: the take's state
        stamped ``until_ns`` (or a later one; device mode: a pose, kept or not) is in, or no
        state can still bring it (no take, skeleton mode, a take gone wrong)."""
        with self._lock:
            take = self._take
            return (take is None or bool(take.problem)
                    or self.config.mode not in STAMPED_MODES or take.window.reached(until_ns))

    def stop(self, now_ns: int, until_ns: int = 0) -> Reply:
        """Close the take (StopDemo): refine (skeleton), write the DemoInfo, keep or drop it.

        Parameters
        ----------
        now_ns : the node's time [ns]: DemoInfo's stamp and log time
        until_ns : kinesthetic and device: the stamp [ns] of the take's last state (pose); the
            take is whole only when that state is in (0: whatever arrived); the caller waits
            for it (:meth:`recorded`)

        Returns
        -------
        Reply
            ok=false when not recording, for an end stamp in skeleton mode (nothing stopped),
            when nothing usable was recorded (nothing kept), for an incomplete take and a
            rejected throw (both kept, see the module docstring)
        """
        with self._lock:
            if until_ns and self.config.mode not in STAMPED_MODES:
                return Reply(False, f"until_stamp_ns applies to kinesthetic and device takes, "
                                    f"not to {self.config.mode} mode: give 0")
            take, self._take = self._take, None
            if take is None:
                return Reply(False, "not recording: call start first")
            empty = (f"no {self.config.state_topic} message arrived while recording"
                     if self.config.mode == "kinesthetic" else
                     f"no {self.config.pose_topic} message arrived while recording"
                     if self.config.mode == "device" else
                     "no usable skeleton frame arrived while recording" + (
                         f" ({dropped_summary(0, take.dropped)})" if take.dropped else ""))
            problem = take.problem or (empty if take.first_ns is None else "")
            if problem:
                take.recorder.abort()
                return Reply(False, f"{problem}: nothing kept")
            try:
                if self.config.mode == "kinesthetic":
                    return self._finish_kinesthetic(take, now_ns, until_ns)
                if self.config.mode == "device":
                    return self._finish_device(take, now_ns, until_ns)
                return self._finish_skeleton(take, now_ns)
            except ValueError as exc:  # BagError, or a DemoInfo the recorded data cannot give
                take.recorder.abort()
                return Reply(False, f"could not finish the bag, nothing kept: {exc}")

    def label(self, *, bag_path: str = "", success: bool, failure_mode: str = "",
              reward: float = math.nan, note: str = "", now: float = 0.0) -> Reply:
        """Label (or relabel) a kept bag (LabelDemo): rewrite its DemoInfo.

        Parameters
        ----------
        bag_path : the bag; empty: the last one kept
        success, failure_mode, reward : the label (failure_mode empty on success; reward in
            [0, 1] or NaN)
        note : replaces DemoInfo.note when not empty
        now : DemoInfo's new stamp [s]

        Returns
        -------
        Reply
            ok=false when nothing was recorded yet, for the bag being recorded, a bag outside
            ``output_dir`` (the node labels only its own recordings: not a shipped
            demonstration, not a session's trial), a bag that does not read, or an invalid
            label
        """
        with self._lock:
            path = Path(bag_path) if bag_path else self._last
            recording = self._take.recorder.path if self._take is not None else None
        if path is None:
            return Reply(False, "nothing recorded yet: name the bag to label (bag_path)")
        own = self.output_dir.resolve()
        resolved = path.resolve()
        if resolved == own or not resolved.is_relative_to(own):
            return Reply(False, f"{path} is not a bag under this node's output_dir {own} "
                                f"(it resolves to {resolved}): the teach node labels only its "
                                f"own recordings; label other bags with ros2 run lff_teach "
                                f"label_bag", str(path))
        if recording is not None and resolved == recording.resolve():
            return Reply(False, f"{path} is still being recorded: stop first, or give the "
                                f"label at start", str(path))
        try:
            info = label_bag(resolved, success=success, failure_mode=failure_mode,
                             reward=reward, note=note, stamp=now)
        except (ValueError, OSError) as exc:  # BagError, an invalid label, an unreadable path
            return Reply(False, f"not labelled: {exc}", str(path))
        return Reply(True, f"labelled {path}: {_describe_label(info)}", str(path))

    def _add_topics(self, recorder: BagRecorder) -> None:
        if self.config.mode == "device":
            recorder.add_topic(TRACKED_POSE_TOPIC, POSE_STAMPED_TYPE)
            recorder.add_topic(DEMO_INFO_TOPIC, DEMO_INFO_TYPE, qos=QOS_LATCHED)
            return
        if self.config.mode == "skeleton":
            recorder.add_topic(SKELETON_TOPIC, SKELETON_TYPE)
            recorder.add_topic(MAPPED_JOINTS_TOPIC, JOINT_STATE_TYPE)
        recorder.add_topic(JOINT_STATES_TOPIC, JOINT_STATE_TYPE)
        if self.config.mode == "kinesthetic" and self.config.action_topic:
            recorder.add_topic(self.config.action_topic, JOINT_STATE_TYPE)
        recorder.add_topic(DEMO_INFO_TOPIC, DEMO_INFO_TYPE, qos=QOS_LATCHED)

    def _check_joints(self, take: _Take, data: bytes) -> bool:
        """Learn the joints from the take's first /joint_states message; False (and the take
        marked unusable) when it cannot give the chosen joints."""
        try:
            names = tuple(decode_cdr(typestore(), data, JOINT_STATE_TYPE).name)
        except Exception as exc:  # a damaged payload can fail the CDR decoder in any way
            return self._fail(take, f"the first {self.config.state_topic} message cannot be "
                                    f"decoded ({type(exc).__name__}: {exc})")
        if len(set(names)) != len(names):
            return self._fail(take, f"the first {self.config.state_topic} message repeats a "
                                    f"joint name: {', '.join(names)}")
        missing = [joint for joint in self.config.joints if joint not in names]
        if missing or not names:
            return self._fail(take, f"joints missing from {self.config.state_topic}: "
                                    f"{', '.join(missing) or 'it names none'} (it has: "
                                    f"{', '.join(names) or 'none'})")
        take.joints = self.config.joints or names
        return True

    def _fail(self, take: _Take, problem: str) -> bool:
        take.problem = problem
        self._log_error(f"{take.recorder.path}: {problem}; the take will not be kept")
        return False

    def _write(self, take: _Take, write: Callable[..., None], *args: object) -> None:
        try:
            write(*args)
        except BagError as exc:  # the recorder aborted itself
            self._fail(take, f"writing failed ({exc.reason})")

    def _info(self, take: _Take, now_ns: int, note: str) -> DemoInfoData:
        labelled = bool(take.label)
        return DemoInfoData(task=take.task, robot=self.robot, joints=take.joints,
                            labelled=labelled, success=take.label == "success",
                            failure_mode=take.failure_mode, demonstrator=take.demonstrator,
                            kind=self.config.mode, note=note, stamp=now_ns / NANOSECONDS)

    def _close(self, take: _Take, now_ns: int, note: str) -> tuple[Path, DemoInfoData]:
        info = self._info(take, now_ns, note)
        take.recorder.write_message(DEMO_INFO_TOPIC, max(now_ns, take.last_ns),
                                    demo_info_message(info))
        path = take.recorder.close()
        self._last = path
        return path, info

    def _finish_kinesthetic(self, take: _Take, now_ns: int, until_ns: int) -> Reply:
        samples = take.recorder.count(JOINT_STATES_TOPIC)
        duration = (take.last_ns - take.first_ns) / NANOSECONDS
        missing = _missing(take.window, until_ns)
        path, info = self._close(take, now_ns, take.note)
        summary = (f"recorded {samples} samples over {duration:.3f} s of "
                   f"{', '.join(info.joints)} into {path} ({_describe_label(info)})")
        if take.window.refused:
            # A publisher that does not stamp its states (all 0) would give a one-state take.
            summary += (f"; left out {take.window.refused} state(s) stamped before the take's "
                        f"start or not after the state before (states need increasing header "
                        f"stamps)")
        if missing:
            return Reply(False, f"the take is incomplete: {missing}; kept it: {summary}",
                         str(path), duration, samples)
        return Reply(True, summary, str(path), duration, samples)

    def _finish_device(self, take: _Take, now_ns: int, until_ns: int) -> Reply:
        samples = take.recorder.count(TRACKED_POSE_TOPIC)
        duration = (take.last_ns - take.first_ns) / NANOSECONDS
        missing = _missing(take.window, until_ns, "pose")
        path, info = self._close(take, now_ns, take.note)
        summary = (f"recorded {samples} device poses over {duration:.3f} s into {path} "
                   f"({_describe_label(info)})")
        if missing:
            return Reply(False, f"the take is incomplete: {missing}; kept it: {summary}",
                         str(path), duration, samples)
        return Reply(True, summary, str(path), duration, samples)

    def _finish_skeleton(self, take: _Take, now_ns: int) -> Reply:
        frames = dropped_summary(take.frames, take.dropped)
        try:
            stamps, pitch = refine_throw(np.array(take.stamps), np.array(take.elbow_roll),
                                         self.refinement)
        except RefinementError as exc:
            rejection = f"throw rejected by the refinement: {exc.reason}; {frames}"
            path, info = self._close(take, now_ns, _join(take.note, rejection))
            return Reply(False, f"{rejection}. Kept {path} with the raw frames and the mapped "
                                f"angles but no {JOINT_STATES_TOPIC}: the learner cannot use it "
                                f"({_describe_label(info)})", str(path))
        for stamp, value in zip(stamps, pitch):
            log_ns = take.first_ns + seconds_to_ns(stamp - take.first_stamp)
            take.recorder.write_message(JOINT_STATES_TOPIC, log_ns,
                                        joint_state_message([THROW_JOINT], [value], stamp=stamp))
        duration = float(stamps[-1] - stamps[0])
        summary = f"{frames}; refined {THROW_JOINT}: {stamps.size} samples over {duration:.3f} s"
        path, info = self._close(take, now_ns, _join(take.note, summary))
        return Reply(True, f"recorded {summary} into {path} ({_describe_label(info)})",
                     str(path), duration, int(stamps.size))


def _missing(window: StampWindow, until_ns: int, what: str = "joint state") -> str:
    """What a take with explicit stamps (a start or an end stamp) lacks, or "" when it holds
    every state from its start stamp to its end stamp (a take without them: ""); ``what`` the
    states are, for the message."""
    if not (window.start_ns or until_ns):
        return ""
    missing = []
    if window.start_ns and window.stamps[0] != window.start_ns:
        missing.append(f"its first state (stamped {window.start_ns} ns) is not in, it starts "
                       f"at {window.stamps[0]} ns")
    if until_ns and not window.reached(until_ns):
        missing.append(f"its last state (stamped {until_ns} ns) is not in, it ends at "
                       f"{window.last_ns} ns")
    gap = window.gap(until_ns or window.last_ns, what)
    if gap:
        missing.append(f"the recording {gap}")
    return "; ".join(missing)


def _describe_label(info: DemoInfoData) -> str:
    if not info.labelled:
        return "not labelled yet"
    text = "success" if info.success else "failure"
    if info.failure_mode:
        text += f" ({info.failure_mode})"
    if not math.isnan(info.reward):
        text += f", reward {info.reward:g}"
    return text


def _join(note: str, addition: str) -> str:
    return f"{note}; {addition}" if note else addition
