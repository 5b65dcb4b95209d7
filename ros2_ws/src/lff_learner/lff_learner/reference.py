"""Reference trajectories from teaching-device demonstrations ([HDM20] Sects. III-A, III-B,
IV-A; Eqs. 6-10): load the labelled device bags, low-pass them, fit a PC-GMM over
[time, tip position] (or [time, tip position, peg top position]: the device's pose) and regress
the positions on time (GMR) with only the components assigned to successful data.

ROS-free. Positions are the device tip's, in the world frame [m]; the pose adds the peg's top,
:data:`~lff_sim_bridge.tasks.peg_in_hole.PEG_LENGTH` along the tracked frame's z axis above the
tip (the peg's orientation as a point in metres, so one weight matrix serves both); time is
seconds since the demonstration's first sample.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np
from scipy.signal import butter, filtfilt

from lff_common import validation
from lff_common.bags import BagError, read_pose_bag
from lff_learner.gmm import GaussianMixture
from lff_learner.pcgmm import PCGMM, PCGMMResult
from lff_sim_bridge.tasks.peg_in_hole import PEG_LENGTH

CONDITIONS = ("success_failure", "success_only", "no_demo")
"""[HDM20]'s three conditions: both kinds of demonstrations, the successful ones only, none."""
REFERENCES = ("tip", "pose")
"""What the reference follows: the tip's position, or the device's pose (tip and peg top)."""


def peg_top(tip: np.ndarray, quaternions: np.ndarray) -> np.ndarray:
    """The peg's top [m], shape (T, 3): :data:`PEG_LENGTH` along each tracked frame's z axis
    above ``tip`` (T, 3); ``quaternions`` (T, 4) (w, x, y, z), unit."""
    w, x, y, z = validation.float_array(quaternions, "quaternions", shape=(None, 4)).T
    axis = np.column_stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])
    return validation.float_array(tip, "tip", shape=(len(w), 3)) + PEG_LENGTH * axis


@dataclass(frozen=True, eq=False)
class DeviceDemo:
    """One device demonstration: ``stamps`` (T,) [s] from 0, ``positions`` (T, 3) [m] of the
    tip and ``tops`` (T, 3) [m] of the peg's top (:func:`peg_top`; both filtered when loaded
    so), ``success``, ``failure_mode``, ``name``."""

    stamps: np.ndarray
    positions: np.ndarray
    tops: np.ndarray
    success: bool
    failure_mode: str
    name: str


def lowpass(positions: np.ndarray, rate: float, *, cutoff: float = 2.0, order: int = 2
            ) -> np.ndarray:
    """Zero-phase Butterworth low-pass ([HDM20]: second order, 2.0 Hz cut-off), along axis 0.

    Parameters
    ----------
    positions : shape (T, n)
    rate : the sampling rate [Hz] (cut-off below rate / 2)
    """
    x = validation.float_array(positions, "positions", ndim=2)
    if not 0.0 < cutoff < rate / 2.0:
        raise ValueError(f"cutoff must be in (0, rate / 2 = {rate / 2} Hz), got {cutoff}")
    b, a = butter(order, cutoff, fs=rate)
    if x.shape[0] <= 3 * max(len(a), len(b)):
        raise ValueError(f"positions: {x.shape[0]} samples are too few to filter")
    return filtfilt(b, a, x, axis=0)


def load_device_demos(paths: Sequence[str | Path], *, task: str, robot: str,
                      cutoff: float = 2.0) -> list[DeviceDemo]:
    """Device demonstration bags, checked and low-passed.

    Raises
    ------
    BagError
        A bag that does not read, has no DemoInfo, is not labelled, is not a device
        demonstration of ``task`` on ``robot``, or has uneven sampling (the message names the
        file and the reason).
    """
    demos = []
    for path in paths:
        bag = read_pose_bag(path)
        info = bag.info
        if info is None:
            raise BagError(bag.path, "no /lff/demo_info: a device demonstration needs its label")
        if not info.labelled:
            raise BagError(bag.path, "not labelled (DemoInfo.labelled is false): label it "
                                     "success or failure first")
        if info.robot != robot:
            raise BagError(bag.path, f"a demonstration for robot {info.robot!r}, expected "
                                     f"{robot!r}")
        if info.task != task:
            raise BagError(bag.path, f"a demonstration of task {info.task!r}, expected {task!r}")
        if info.kind != "device":
            raise BagError(bag.path, f"DemoInfo.kind is {info.kind!r}, expected 'device'")
        stamps = bag.stamps - bag.stamps[0]
        periods = np.diff(stamps)
        if periods.size < 2 or np.ptp(periods) > 0.05 * np.median(periods):
            raise BagError(bag.path, "the poses are not evenly sampled")
        rate = 1.0 / float(np.median(periods))
        demos.append(DeviceDemo(stamps, lowpass(bag.positions, rate, cutoff=cutoff),
                                lowpass(peg_top(bag.positions, bag.quaternions), rate,
                                        cutoff=cutoff),
                                info.success, info.failure_mode, bag.path.name))
    return demos


@dataclass(frozen=True, eq=False)
class Reference:
    """X_ref: the tip's reference position (and the peg top's) at each control step.

    Attributes
    ----------
    times : shape (T,) [s]
    positions : shape (T, 3) [m], the tip; (T, 6) for a pose: the tip, then the peg's top
    model : the PC-GMM it came from (None: no demonstrations)
    """

    times: np.ndarray
    positions: np.ndarray
    model: PCGMMResult | None


def fit_reference(demos: Sequence[DeviceDemo], times: np.ndarray, *, seed: int,
                  eta: float = 0.01, alpha: float = 1.0, length_scale: float = 1.0,
                  n_sweeps: int = 30, reference: str = "tip") -> Reference:
    """PC-GMM on [t, x, y, z] of every demonstration (with ``reference="pose"`` also the peg
    top's x, y, z), then GMR of the positions on time over the components assigned to
    successful data (Eqs. 6-10, math.md §8).

    Parameters
    ----------
    demos : at least one successful demonstration (all for [HDM20]'s success-and-failure
        condition, the successful ones for success only)
    times : where to evaluate the reference [s], shape (T,)
    seed : the Gibbs sampler's seed
    reference : one of :data:`REFERENCES`

    Raises
    ------
    ValueError
        No successful demonstration, or no component assigned to successful data.
    """
    validation.choice(reference, "reference", REFERENCES)
    if not any(d.success for d in demos):
        raise ValueError("demos: the reference needs at least one successful demonstration")
    points = [d.positions if reference == "tip" else np.hstack([d.positions, d.tops])
              for d in demos]
    X = np.concatenate([np.column_stack([d.stamps, p]) for d, p in zip(demos, points)])
    velocities = np.concatenate([np.gradient(p, d.stamps, axis=0)
                                 for d, p in zip(demos, points)])
    labels = np.concatenate([np.full(len(d.stamps), d.success) for d in demos])
    model = PCGMM(alpha=alpha, eta=eta, length_scale=length_scale, n_sweeps=n_sweeps,
                  random_state=seed).fit(X, velocities, labels)
    keep = model.success
    if not keep.any():
        raise ValueError("no component of the PC-GMM is assigned to successful data")
    mixture = GaussianMixture.from_parameters(model.weights[keep] / model.weights[keep].sum(),
                                              model.means[keep], model.covariances[keep])
    times = validation.float_array(times, "times", ndim=1)
    positions = mixture.condition([0], times[:, None]).mean()
    return Reference(times, positions, model)
