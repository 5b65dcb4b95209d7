"""Simulated players: people who try a parameter-space task until they succeed ([GB12] Sect. 7).

[GB12] had six people (S, G, M, J, K, D) choose mini-golf parameters in a GUI, watch the shot and
try again until the ball went in, and do the same on an abstract platform that only showed a
colour. The players here stand in for them. Each is a :class:`Profile`:

- ``skill``: how precisely they set what they mean to (the standard deviation of their
  execution noise, a fraction of each parameter's range, at the first attempt);
- ``improvement``: the factor by which that noise shrinks with every attempt (they get steadier);
- ``gain``: how they react to a miss: 1 corrects by exactly what they saw, below 1 cautiously,
  above 1 they overcorrect;
- ``misjudge``: how wrong they read a miss (a relative error on what they saw, drawn per attempt);
- ``feel``: their initial sense of how hard to hit (a factor on the speed a distance needs);
- ``patience``: misses in a row without getting nearer before they start over (golf: from a new
  first guess, at another spot for the ball where the 4-parameter task lets them choose it; the
  abstract platform: with bold steps again).

Golf (:func:`play` on a golf platform): a player aims at the hole and guesses the speed from the
distance (``v = feel * 1.3 sqrt(d)`` m/s), then after each miss turns the aim by the angle at
which the ball ended beside the line to the hole and scales the speed by ``sqrt(aimed / rolled)``
(on a green that slows the ball evenly a roll's length grows as the speed squared), both times
``gain``, both misread by ``misjudge``, and adds the execution noise. A ball off the green counts
as rolled to where it left it.

Abstract platform: the colour says how near, never where; a player does what people do with a
"hot/cold" game, a (1+1) search: try a step in a random direction from the best point so far;
nearer (a warmer colour): keep it and step further (x 1.5); the same colour: go on from there
half the time; colder: shrink the step by ``0.9 ** gain``. Starting over here means bolder steps
again (the first step size) from the best point.

Every choice comes from the player's seeded generator, so a (profile, platform, seed) gives the
same attempts every time. :data:`PLAYERS` are the six players shipped in ``bags/``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lff_common import validation
from lff_common.bags import (DemoInfoData, ParameterAttempt, TrialOutcomeData,
                             TrialParametersData)
from lff_sim_bridge.platforms import AbstractPlatform, Attempt, Platform
from lff_sim_bridge.tasks.golf import GolfTask
from lff_sim_bridge.tasks.greens import HOLE

AIM_PAST = 0.15
"""How far past the hole a player means a putt to roll [m] (never up, never in)."""
SPEED_PER_ROOT_METRE = 1.3
"""A player's first guess of the head speed for a putt of d metres is this times sqrt(d)."""
STEP_UP, STEP_DOWN = 1.5, 0.9
"""The abstract platform's step changes on a warmer / a colder or same colour."""
FIRST_STEP = 0.15
"""The abstract platform's first step, a fraction of the box."""


@dataclass(frozen=True)
class Profile:
    """One player (module notes).

    Attributes
    ----------
    name : a letter, as [GB12] names its people
    skill : execution noise at the first attempt, a fraction of each parameter's range (>= 0)
    improvement : per-attempt factor on that noise, in (0, 1]
    gain : correction of a miss (> 0)
    misjudge : relative error of reading a miss (>= 0)
    feel : factor on the first speed guess (> 0)
    patience : misses without getting nearer before starting over (>= 1)
    style : one line for people
    """

    name: str
    skill: float
    improvement: float
    gain: float
    misjudge: float
    feel: float
    patience: int
    style: str

    def __post_init__(self) -> None:
        validation.text(self.name, "name", allow_empty=False)
        validation.positive(self.skill, "skill", allow_zero=True)
        validation.bounded(self.improvement, "improvement", 1e-6, 1.0)
        validation.positive(self.gain, "gain")
        validation.positive(self.misjudge, "misjudge", allow_zero=True)
        validation.positive(self.feel, "feel")
        validation.count(self.patience, "patience", minimum=1)


PLAYERS = (
    Profile("S", 0.015, 0.92, 1.0, 0.10, 0.75, 5, "skilled and steady, corrects by what they "
            "see; starts soft"),
    Profile("G", 0.060, 0.97, 1.5, 0.25, 1.45, 4, "careless: hits hard, overcorrects, gets "
            "steady slowly"),
    Profile("M", 0.030, 0.93, 0.6, 0.15, 0.60, 6, "cautious: starts very soft, corrects by "
            "half a miss"),
    Profile("J", 0.045, 0.95, 0.9, 0.20, 1.30, 3, "restless: hard, and starts over after "
            "three misses"),
    Profile("K", 0.035, 0.99, 0.8, 0.30, 0.65, 8, "slow learner: misreads misses, hardly "
            "improves"),
    Profile("D", 0.010, 0.90, 1.1, 0.40, 1.20, 6, "precise hands, poor judge of a miss"),
)
"""The six shipped players, named like [GB12]'s people (their styles are this project's)."""


class _Golfer:
    """A player's state on a golf platform."""

    def __init__(self, profile: Profile, platform: Platform, rng: np.random.Generator) -> None:
        self.profile, self.platform, self.rng = profile, platform, rng
        self.task: GolfTask = platform.task
        self.movable = self.task.fixed_ball is None
        self.start_over()

    def start_over(self) -> None:
        space = self.platform.space
        if self.movable:
            self.ball = self.rng.uniform(space.lower[:2], space.upper[:2])
        else:
            self.ball = self.task.ball_place()
        to_hole = HOLE - self.ball
        self.distance = float(np.linalg.norm(to_hole))
        self.angle = math.atan2(to_hole[1], to_hole[0])
        self.speed = self.profile.feel * SPEED_PER_ROOT_METRE * math.sqrt(self.distance)

    def intended(self) -> np.ndarray:
        speed_angle = [self.speed, self.angle]
        return np.array([*self.ball, *speed_angle] if self.movable else speed_angle)

    def react(self, attempt: Attempt) -> None:
        """Correct the aim and the speed by the shot just seen."""
        shot, p = attempt.observation, self.profile
        along, across = shot.errors()
        if not (math.isfinite(along) and math.isfinite(across)):
            return   # nothing seen to correct by (a trial without a verdict)
        seen = 1.0 + p.misjudge * self.rng.standard_normal(2)
        self.angle -= p.gain * seen[0] * math.atan2(across, self.distance)
        rolled = max(self.distance + seen[1] * along, 0.1)
        self.speed *= (math.sqrt((self.distance + AIM_PAST) / rolled)) ** p.gain


class _ColourSearcher:
    """A player's state on the abstract platform."""

    def __init__(self, profile: Profile, platform: AbstractPlatform,
                 rng: np.random.Generator) -> None:
        self.profile, self.platform, self.rng = profile, platform, rng
        self.best = rng.uniform(platform.space.lower, platform.space.upper)
        self.best_level = -1.0
        self.next = self.best
        self.start_over()

    def start_over(self) -> None:
        """Bolder again: back to the first step size, from the best point so far."""
        self.step = FIRST_STEP

    def intended(self) -> np.ndarray:
        return self.next

    def react(self, attempt: Attempt) -> None:
        level = float(attempt.observation)
        if level > self.best_level:
            self.best, self.best_level = attempt.parameters, level
            self.step *= STEP_UP
        elif level == self.best_level and self.rng.random() < 0.5:
            self.best = attempt.parameters    # the same colour: as good a place to go on from
        else:
            self.step *= STEP_DOWN ** self.profile.gain
        direction = self.rng.standard_normal(self.best.size)
        self.next = self.best + self.step * direction / np.linalg.norm(direction)


def play(profile: Profile, platform: Platform, seed: int, max_attempts: int = 400
         ) -> list[Attempt]:
    """Every attempt of ``profile`` at ``platform`` until the first success (module notes).

    Returns
    -------
    the attempts in order, the last the success

    Raises
    ------
    ValueError
        the player did not succeed within ``max_attempts``
    """
    rng = np.random.default_rng(validation.count(seed, "seed"))
    space = platform.space
    player = (_ColourSearcher(profile, platform, rng) if isinstance(platform, AbstractPlatform)
              else _Golfer(profile, platform, rng))
    attempts: list[Attempt] = []
    best, since_best = -math.inf, 0
    while len(attempts) < max_attempts:
        noise = profile.skill * profile.improvement ** len(attempts)
        theta = np.clip(player.intended() + noise * space.span * rng.standard_normal(
            space.dimension), space.lower, space.upper)
        attempt = platform.attempt(theta)
        attempts.append(attempt)
        if attempt.outcome.success:
            return attempts
        reward = attempt.outcome.reward
        best, since_best = (reward, 0) if reward > best else (best, since_best + 1)
        if since_best >= profile.patience:
            player.start_over()
            best, since_best = -math.inf, 0
        else:
            player.react(attempt)
    raise ValueError(f"player {profile.name} did not succeed at {platform.name} in "
                     f"{max_attempts} attempts")


def attempts_record(profile: Profile, platform: Platform, attempts: list[Attempt]
                    ) -> tuple[DemoInfoData, list[ParameterAttempt]]:
    """A player's attempts as the label and messages of their bag
    (:func:`lff_common.bags.write_attempts_bag`): one attempt a second."""
    task, robot = platform.name, platform.robot
    records = []
    for k, attempt in enumerate(attempts, start=1):
        o = attempt.outcome
        records.append(ParameterAttempt(
            TrialParametersData(trial_id=k, task=task, names=platform.space.names,
                                values=attempt.parameters, source=f"player {profile.name}",
                                stamp=float(k)),
            TrialOutcomeData(trial_id=k, task=task, robot=robot, success=o.success,
                             label_source="human", reward=o.reward, duration=o.time,
                             note=o.note, failure_mode=o.failure_mode, stamp=k + 0.5)))
    success = attempts[-1].outcome.success
    info = DemoInfoData(task=task, robot=robot, joints=platform.space.names, labelled=True,
                        success=success, reward=1.0 if success else math.nan,
                        demonstrator=profile.name, kind="attempts",
                        note=f"{len(attempts)} attempts; {profile.style}")
    return info, records
