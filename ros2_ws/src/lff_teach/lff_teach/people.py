"""The scripted people who demonstrate the WAM tasks: each a profile of the scripted hand.

[GB12] Sect. 4.2 trains on sets of two failed demonstrations from different people (ten for
FlipUp, three for Basket), and ties the DMM's exploration to the demonstrator's own variance.
A :class:`Person` is one such demonstrator for :class:`~lff_teach.hand.GuidingHand`: how hard
they push when they fail too gently and too hard (their aims), how consistent they are, how
soon they start, whether they hesitate on the way, how much they tremble and how stiff their
hand is. :func:`people` draws a task's people from :data:`PEOPLE_SEED`, uniformly (the tremor
log-uniformly) in :data:`PROFILE_RANGES`, the same people every time; nobody is chosen or
dropped for what the learner later does with their demonstrations.

A person's demonstration of one kind is the demonstrator node's parameters
(:meth:`Person.demonstrator_parameters`) and a seed: ``tools/make_bags.py`` makes each person's
two failures, one of each kind, trying the person's next seed when the sim judges a take
otherwise.
"""
from __future__ import annotations

import math
import zlib
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from lff_sim_bridge.tasks.scripted import ScriptedTask

PEOPLE_SEED = 2012
"""Seed of the people's profiles (one stream per task)."""

PEOPLE_PER_TASK = {"flipup": 10, "basket": 3}
"""How many people demonstrate each WAM task ([GB12] Sect. 4.2)."""

PROFILE_RANGES: dict[str, tuple[float, float]] = {
    "slow_aim": (0.7, 1.3),
    "fast_aim": (0.95, 1.2),
    "peak_spread": (0.02, 0.10),
    "amplitude_spread": (0.01, 0.05),
    "onset": (0.1, 0.4),
    "timing_jitter": (0.05, 0.2),
    "tremor_amplitude": (2e-4, 2e-3),
    "hesitation": (0.0, 0.6),
    "hesitation_time": (0.1, 0.3),
    "hand_frequency": (2.5, 6.0),
    "hand_damping_ratio": (0.6, 1.1),
}
"""[low, high] of each profile field, in the units of :class:`Person`."""

SEEDS_PER_PERSON = 1000
"""Person n's demonstrations use seeds from ``n * SEEDS_PER_PERSON`` on."""


@dataclass(frozen=True)
class Person:
    """One scripted demonstrator.

    Attributes
    ----------
    name : ``personNN``, 1-based in drawing order
    number : NN
    slow_aim, fast_aim : the peak velocity they aim at when failing too gently / too hard, as a
        multiple of the task's reference attempt of that failure mode
    peak_spread, amplitude_spread, onset [s], timing_jitter [s], tremor_amplitude [rad],
        hesitation, hesitation_time [s] : their :class:`~lff_teach.hand.Variability`
    hand_frequency [Hz], hand_damping_ratio : their hand's stiffness
        (:class:`~lff_teach.hand.HandGains`)
    """

    name: str
    number: int
    slow_aim: float
    fast_aim: float
    peak_spread: float
    amplitude_spread: float
    onset: float
    timing_jitter: float
    tremor_amplitude: float
    hesitation: float
    hesitation_time: float
    hand_frequency: float
    hand_damping_ratio: float

    def aim(self, task: ScriptedTask, kind: str) -> float:
        """Their aim_scale for a demonstration of ``kind`` (a failure mode of ``task``)."""
        slow, fast = task.failure_modes
        if kind not in (slow, fast):
            raise ValueError(f"kind must be a failure mode of {task.name} ({slow}, {fast}), got "
                             f"{kind!r}")
        return self.slow_aim if kind == slow else self.fast_aim

    def demonstrator_parameters(self, task: ScriptedTask, kind: str) -> dict[str, Any]:
        """The demonstrator node's parameters of their demonstration of ``kind`` (the seed
        aside)."""
        fields = asdict(self)
        return {"task": task.name, "kind": kind, "aim_scale": self.aim(task, kind),
                "demonstrator": f"{self.name} (scripted hand)",
                **{k: fields[k] for k in ("peak_spread", "amplitude_spread", "onset",
                                          "timing_jitter", "tremor_amplitude", "hesitation",
                                          "hesitation_time", "hand_frequency",
                                          "hand_damping_ratio")}}

    def seeds(self, tries: int) -> range:
        """The seeds of their demonstrations, in the order they are tried."""
        return range(self.number * SEEDS_PER_PERSON, self.number * SEEDS_PER_PERSON + tries)


def people(task: str, count: int | None = None) -> tuple[Person, ...]:
    """The first ``count`` people of ``task`` (default :data:`PEOPLE_PER_TASK`), drawn from
    :data:`PEOPLE_SEED` in a stream of the task's own: the first n people are the same whatever
    the count."""
    if count is None:
        if task not in PEOPLE_PER_TASK:
            raise ValueError(f"task must be one of {', '.join(PEOPLE_PER_TASK)} (or give "
                             f"count), got {task!r}")
        count = PEOPLE_PER_TASK[task]
    rng = np.random.default_rng([PEOPLE_SEED, zlib.crc32(task.encode())])
    drawn = []
    for number in range(1, count + 1):
        draws = rng.uniform(size=len(PROFILE_RANGES))
        values = {}
        for u, (name, (low, high)) in zip(draws, PROFILE_RANGES.items()):
            values[name] = math.exp(math.log(low) + u * math.log(high / low)) \
                if name == "tremor_amplitude" else low + u * (high - low)
        drawn.append(Person(name=f"person{number:02d}", number=number,
                            **{k: float(v) for k, v in values.items()}))
    return tuple(drawn)
