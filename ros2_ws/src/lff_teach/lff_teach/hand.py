"""A guiding human hand for kinesthetic demonstrations in the simulator's teach mode.

A person teaching a robot kinesthetically holds the arm and pushes it through the motion. This
module is the stand-in for that person on one passive joint (a teach joint of
:class:`lff_sim_bridge.sim.Simulation`): a torque

    tau_k = I a_k + K (q_k* - q_k) + D (v_k* - qdot_k) + tremor_k,   K = I w^2, D = 2 zeta I w,

at each control period k, from the measured position ``q_k`` [rad] and velocity ``qdot_k``
[rad/s] of the joint, where ``(q*, v*, a)`` is a minimum-jerk reference (Flash and Hogan: the
shape of human reaching) from the task's start to its end position, ``I`` the joint's inertia
(the feed-forward of a practised motion), ``w`` and ``zeta`` the hand's stiffness as a natural
frequency and a damping ratio, and ``tremor`` band-limited noise in the physiological tremor
band (8-12 Hz).

What the person aims for is one of the task's scripted reference attempts
(:meth:`lff_sim_bridge.tasks.scripted.ScriptedTask.reference_attempt`: a failure mode or
``"success"``), varied as a person varies it (:class:`Variability`): aimed a little higher or
lower than the reference (the person's own ``aim_scale``), the peak velocity and the extent of
the motion scaled by a few percent, the onset after a reaction time, a hesitation (the motion
slowing for a moment on the way), the tremor drawn anew. :func:`plan_motion` draws those from a seed and :class:`GuidingHand` turns them into
torques, so a demonstration is reproducible from its seed; the hand is ROS-free and runs against
an in-process Simulation as well as behind the demonstrator node.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
import mujoco
import numpy as np
from scipy import signal

from lff_common import validation

from lff_sim_bridge.sim import Simulation
from lff_sim_bridge.tasks.scripted import Attempt, ScriptedTask, minimum_jerk_position

RandomState = int | np.random.Generator | None

TREMOR_ORDER = 4
"""Order of the Butterworth band-pass shaping the tremor (per band edge)."""


@dataclass(frozen=True)
class Variability:
    """How much one demonstration differs from the next (all drawn uniformly).

    Parameters
    ----------
    peak_spread : the peak velocity is the reference attempt's times a factor in
        ``[1 - peak_spread, 1 + peak_spread]``, in [0, 0.5)
    amplitude_spread : the extent of the motion (end minus start position) is scaled by a factor
        in ``[1 - amplitude_spread, 1 + amplitude_spread]``, in [0, 0.5)
    onset : rest before the motion starts [s], >= 0 (a person's reaction time)
    timing_jitter : the onset is ``onset`` plus up to this much [s], >= 0
    tremor_amplitude : size of the tremor [rad], >= 0: the RMS angle its torque would move the
        free joint by at the band's centre frequency (about 0.3 mm at the hand of a 0.6 m arm
        for the default; physiological tremor is 0.1-1 mm)
    tremor_band : (lowest, highest) tremor frequency [Hz], 0 < low < high (physiological
        tremor: 8-12 Hz)
    aim_scale : the peak velocity aimed at, as a multiple of the reference attempt's, > 0 (a
        person's own idea of "too gentle" or "too hard")
    hesitation : depth of a slowdown on the way, in [0, 0.9]: the motion's progress slows to
        ``1 - hesitation`` of its pace at the slowdown's middle (0: none). Where it falls is
        drawn per demonstration, between 20 % and 60 % of the motion time
    hesitation_time : how long the slowdown lasts [s], > 0 (the motion takes
        ``hesitation * hesitation_time / 2`` longer)
    """

    peak_spread: float = 0.03
    amplitude_spread: float = 0.02
    onset: float = 0.2
    timing_jitter: float = 0.1
    tremor_amplitude: float = 5e-4
    tremor_band: tuple[float, float] = (8.0, 12.0)
    aim_scale: float = 1.0
    hesitation: float = 0.0
    hesitation_time: float = 0.2

    def __post_init__(self) -> None:
        for name in ("peak_spread", "amplitude_spread"):
            value = validation.real(getattr(self, name), name)
            if not 0.0 <= value < 0.5:
                raise ValueError(f"{name} must be in [0, 0.5), got {value}")
            object.__setattr__(self, name, value)
        for name in ("onset", "timing_jitter", "tremor_amplitude"):
            value = validation.real(getattr(self, name), name)
            if value < 0.0:
                raise ValueError(f"{name} must be >= 0, got {value}")
            object.__setattr__(self, name, value)
        band = validation.float_array(self.tremor_band, "tremor_band", ndim=1)
        if band.size != 2 or not 0.0 < band[0] < band[1]:
            raise ValueError(f"tremor_band must be two frequencies 0 < low < high [Hz], got "
                             f"{self.tremor_band}")
        object.__setattr__(self, "tremor_band", (float(band[0]), float(band[1])))
        object.__setattr__(self, "aim_scale", validation.positive(self.aim_scale, "aim_scale"))
        hesitation = validation.real(self.hesitation, "hesitation")
        if not 0.0 <= hesitation <= 0.9:
            raise ValueError(f"hesitation must be in [0, 0.9], got {hesitation}")
        object.__setattr__(self, "hesitation", hesitation)
        object.__setattr__(self, "hesitation_time",
                           validation.positive(self.hesitation_time, "hesitation_time"))

    def tremor_torque(self, inertia: float) -> float:
        """RMS tremor torque [N m] on a joint of ``inertia`` [kg m^2]: ``I (2 pi f)^2 A``, f the
        band's geometric centre, A :attr:`tremor_amplitude`."""
        centre = math.sqrt(self.tremor_band[0] * self.tremor_band[1])
        return inertia * (2.0 * math.pi * centre) ** 2 * self.tremor_amplitude


@dataclass(frozen=True)
class HandGains:
    """The hand's stiffness, as a second-order system on the joint it holds.

    Parameters
    ----------
    inertia : the joint's inertia the hand moves [kg m^2], > 0 (:func:`joint_inertia`)
    frequency : natural frequency of the hand's position loop [Hz], > 0
    damping_ratio : of that loop, > 0
    """

    inertia: float
    frequency: float = 4.0
    damping_ratio: float = 0.9

    def __post_init__(self) -> None:
        for name in ("inertia", "frequency", "damping_ratio"):
            object.__setattr__(self, name, validation.positive(getattr(self, name), name))

    @property
    def stiffness(self) -> float:
        """K [N m/rad]."""
        return self.inertia * (2.0 * math.pi * self.frequency) ** 2

    @property
    def damping(self) -> float:
        """D [N m s/rad]."""
        return 2.0 * self.damping_ratio * self.inertia * 2.0 * math.pi * self.frequency


@dataclass(frozen=True)
class HandMotion:
    """One planned demonstration: what the person aims for this time.

    Attributes
    ----------
    kind : the reference attempt aimed at (a failure mode or ``"success"``)
    start, end : positions of the joint [rad] at rest before and after the motion
    onset : when the motion starts [s after the first state]
    duration : motion time without the hesitation [s]
    peak_velocity : the aimed peak speed [rad/s]
    peak_scale, amplitude_scale : the drawn factors (:class:`Variability`)
    tremor_seed : seed of this demonstration's tremor
    hesitation, hesitation_time : the slowdown's depth and length [s] (:class:`Variability`)
    hesitation_start : when it starts [s after the onset, in motion time]
    """

    kind: str
    start: float
    end: float
    onset: float
    duration: float
    peak_velocity: float
    peak_scale: float
    amplitude_scale: float
    tremor_seed: int
    hesitation: float = 0.0
    hesitation_time: float = 0.2
    hesitation_start: float = 0.0

    def velocities(self, dt: float) -> np.ndarray:
        """The motion's velocity [rad/s] over each control period of ``dt`` [s] from the onset
        to the end: the mean over the period, so their running sum lands on the profile.

        The hesitation warps time: the motion's own clock runs at ``1 - hesitation b(t)``, b a
        raised cosine over ``[hesitation_start, hesitation_start + hesitation_time]``, so the
        path is the minimum-jerk path, its pace slowed for a moment.
        """
        period = validation.positive(dt, "dt")
        extra = 0.5 * self.hesitation * self.hesitation_time
        steps = max(1, math.ceil((self.duration + extra) / period - 1e-9))
        t = np.arange(steps + 1) * period
        width = self.hesitation_time
        into = np.clip(t - self.hesitation_start, 0.0, width)
        clock = t - 0.5 * self.hesitation * (into - width / (2.0 * math.pi)
                                             * np.sin(2.0 * math.pi * into / width))
        return np.diff(minimum_jerk_position(self.start, self.end, clock / self.duration)) \
            / period


def plan_motion(task: ScriptedTask, kind: str, variability: Variability = Variability(),
                random_state: RandomState = None) -> HandMotion:
    """Draw one demonstration of ``task`` aiming at its reference attempt ``kind``.

    Parameters
    ----------
    task : a 1-D scripted task (FlipUp, Basket, NAO basket)
    kind : one of ``task.attempt_peaks`` (its failure modes and ``"success"``)
    variability : the spreads drawn from
    random_state : seed or Generator; the first five draws of its stream are the peak scale,
        the amplitude scale, the onset jitter, the tremor's seed and where the hesitation
        falls, in that order

    Raises
    ------
    ValueError
        an unknown kind (the message lists the task's kinds)
    """
    task.reference_attempt(kind)  # the task's own check of the kind
    rng = np.random.default_rng(random_state)
    draws = rng.uniform(-1.0, 1.0, size=2)
    peak_scale = 1.0 + variability.peak_spread * draws[0]
    amplitude_scale = 1.0 + variability.amplitude_spread * draws[1]
    onset = variability.onset + variability.timing_jitter * rng.uniform()
    start = task.start_position
    end = start + amplitude_scale * (task.end_position - start)
    peak = task.attempt_peaks[kind] * variability.aim_scale * peak_scale
    # The same family of attempts as the task's sweep: peak = 1.875 |end - start| / duration.
    attempt = Attempt.with_peak(start, end, peak)
    tremor_seed = int(rng.integers(2**63 - 1))
    hesitation_start = attempt.duration * rng.uniform(0.2, 0.6)
    return HandMotion(kind=kind, start=start, end=end, onset=onset, duration=attempt.duration,
                      peak_velocity=peak, peak_scale=peak_scale,
                      amplitude_scale=amplitude_scale, tremor_seed=tremor_seed,
                      hesitation=variability.hesitation,
                      hesitation_time=variability.hesitation_time,
                      hesitation_start=hesitation_start)


def tremor(n: int, dt: float, rms: float, band: tuple[float, float],
           random_state: RandomState = None) -> np.ndarray:
    """Band-limited torque noise: white noise through a Butterworth band-pass.

    Parameters
    ----------
    n : samples
    dt : sample period [s]; the band must lie below the Nyquist frequency 1 / (2 dt)
    rms : root mean square of the result [N m], >= 0 (0 gives zeros)
    band : (low, high) pass band [Hz]
    random_state : seed or Generator of the white noise

    Returns
    -------
    np.ndarray
        Shape (n,) [N m], RMS exactly ``rms``.
    """
    count = validation.count(n, "n", minimum=1)
    period = validation.positive(dt, "dt")
    if not band[1] < 0.5 / period:
        raise ValueError(f"band must lie below the Nyquist frequency {0.5 / period:g} Hz, got "
                         f"{band}")
    if validation.real(rms, "rms") == 0.0:
        return np.zeros(count)
    sos = signal.butter(TREMOR_ORDER, band, btype="bandpass", fs=1.0 / period, output="sos")
    # A second of lead-in lets the filter forget its zero initial state.
    lead = math.ceil(1.0 / period)
    noise = np.random.default_rng(random_state).standard_normal(lead + count)
    shaped = signal.sosfilt(sos, noise)[lead:]
    return shaped * (rms / np.sqrt(np.mean(shaped**2)))


def joint_inertia(sim: Simulation, joint: str) -> float:
    """The diagonal of the joint-space inertia matrix at ``joint`` [kg m^2] (rotor armature
    included), in the Simulation's current pose: what a hand moving that joint alone feels."""
    dof = int(sim.model.jnt_dofadr[sim.model.joint(joint).id])
    inertia = np.zeros((sim.model.nv, sim.model.nv))
    mujoco.mj_fullM(sim.model, sim.data, inertia)
    return float(inertia[dof, dof])


class GuidingHand:
    """The torques of a hand guiding one joint through a planned motion (module docstring).

    Parameters
    ----------
    motion : from :func:`plan_motion`
    gains : the hand's stiffness
    dt : control period [s]
    horizon : how long the hand can guide [s]; after it the hand holds the end position, and
        the tremor repeats from its start
    variability : its tremor settings are used (the rest is already in ``motion``)

    Attributes
    ----------
    end_period : the period from which the reference rests at the end position

    Notes
    -----
    Time is counted in control periods since the first state of the demonstration, so the
    torque for period ``k`` depends on ``k`` and the measured state only.
    """

    def __init__(self, motion: HandMotion, gains: HandGains, dt: float, horizon: float,
                 variability: Variability = Variability()) -> None:
        self.motion, self.gains = motion, gains
        self.dt = validation.positive(dt, "dt")
        n = math.ceil(validation.positive(horizon, "horizon") / self.dt) + 1
        velocity = np.zeros(n)
        first = round(motion.onset / self.dt)
        moving = motion.velocities(self.dt)[:n - first]
        velocity[first:first + moving.size] = moving
        self.end_period = first + moving.size
        # velocity[k] is the mean over period k, so positions at the period starts are its
        # running sum and the velocity at a period start is the mean of the two around it.
        before = np.concatenate([[0.0], velocity[:-1]])
        self._position = motion.start + self.dt * np.concatenate([[0.0],
                                                                  np.cumsum(velocity)[:-1]])
        self._velocity = 0.5 * (before + velocity)
        self._acceleration = (velocity - before) / self.dt
        self._tremor = tremor(n, self.dt, variability.tremor_torque(gains.inertia),
                              variability.tremor_band, motion.tremor_seed)

    @property
    def periods(self) -> int:
        """Control periods the reference covers (the horizon)."""
        return self._position.size

    def reference(self, k: int) -> tuple[float, float]:
        """The reference position [rad] and velocity [rad/s] at the start of period ``k``."""
        i = min(validation.count(k, "k"), self.periods - 1)
        return float(self._position[i]), float(self._velocity[i])

    def torque(self, k: int, position: float, velocity: float) -> float:
        """The hand's torque [N m] for period ``k`` >= 0, given the joint's measured position
        [rad] and velocity [rad/s] at its start."""
        i = min(validation.count(k, "k"), self.periods - 1)
        g = self.gains
        return float(g.inertia * self._acceleration[i]
                     + g.stiffness * (self._position[i] - validation.real(position, "position"))
                     + g.damping * (self._velocity[i] - validation.real(velocity, "velocity"))
                     + self._tremor[validation.count(k, "k") % self.periods])
