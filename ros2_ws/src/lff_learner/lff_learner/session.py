"""Learning sessions ([GB12] Algorithm 1): the rules the trial manager node and in-process experiments
share, and the session directory that makes a session resumable. ROS-free.

A session directory holds::

    session.json          what the session is (task, method, demo bags, seed, label and reward
                          modes): a restart on the same directory must ask for the same session
    model/                the learner's checkpoints (its model_dir)
    trial_0001/ ...       one rosbag2 bag per completed trial, with /joint_states, the velocity
                          commands, /lff/demo_info (kind "trial": label, failure mode, reward) and
                          /lff/trial_outcome (how it ended, who labelled it, the grade); a
                          parameter-space trial's also /lff/trial_parameters (its theta)
    trial_0004.partial/   a trial in progress (BagRecorder's temporary name); a restart discards
                          it and runs that trial again
    session.png           the demonstrations and trials in state-velocity space (parameter
                          space: the person's attempts and the trials' parameters)

Trials are numbered from 1 without gaps; a trial's bag is complete (renamed from .partial) only
once it holds its outcome and label, so the directory alone says which trials are done.
"""
from __future__ import annotations

import json
import math
import re
import shutil
from dataclasses import asdict, dataclass, field
from os import PathLike
from pathlib import Path

import numpy as np

from lff_common.bags import (DEMO_INFO_TOPIC, PARTIAL_SUFFIX, TRIAL_OUTCOME_TOPIC,
                            TRIAL_PARAMETERS_TOPIC, BagError, demo_info_data, read_bag,
                            trial_outcome_data, trial_parameters_data)

from lff_common.atomic import atomic_write, remove_stale_temporaries

#: How a human grade scales the merged trial's point weights ([GB12] Sect. 8 tutelage). A trial
#: graded better than the previous one pulls the model towards it twice as hard (the seeds'
#: best higher-dimensional searcher, [GB12] Sect. 7 model 6, stays near the latest improving
#: attempt); one graded worse still teaches what not to do, but pulls half as hard; "no change"
#: is the plain sample-and-merge update.
GRADE_WEIGHTS = {-1: 0.5, 0: 1.0, 1: 2.0}

LABEL_MODES = ("auto", "human")
_TRIAL_DIR = re.compile(r"^trial_(\d{4,})$")


def grade_weight(grade: int) -> float:
    """The update weight of a trial with this grade (-1 worse, 0 no change, +1 better)."""
    if grade not in GRADE_WEIGHTS:
        raise ValueError(f"grade must be -1 (worse), 0 (no change) or +1 (better), got {grade!r}")
    return GRADE_WEIGHTS[grade]


def update_reward(reward: float) -> float:
    """The reward a reward-weighted update uses for a trial: its reward, or 0 when it has none
    (a trial the task could not judge, e.g. a timeout, earned nothing)."""
    return 0.0 if math.isnan(reward) else float(reward)


#: The learner's random streams, one per purpose (see :func:`trial_seed`).
PURPOSES = {"query": 1, "update": 2, "trial": 3}


def trial_seed(seed: int, purpose: str, n_updates: int, trials_on_model: int = 0) -> int:
    """The seed of one of the learner's random streams: one per (the model's fit seed,
    purpose, model version, trial started on that version). The learner node and the
    in-process sessions both draw from these, so their sessions are the same."""
    sequence = np.random.SeedSequence([seed, PURPOSES[purpose], n_updates, trials_on_model])
    return int(sequence.generate_state(1)[0])


@dataclass(frozen=True)
class SessionSettings:
    """What a session is; a restart on its directory must ask for the same.

    ``model`` is the MultiDonut model of a parameter-space session (method ``multidonut``), ""
    for the velocity methods; its ``demo_bags`` are then players' bags of attempts.
    """

    task: str
    method: str
    demo_bags: tuple[str, ...]
    seed: int
    label_mode: str = "auto"
    reward_mode: bool = False
    model: str = ""

    def __post_init__(self) -> None:
        if self.label_mode not in LABEL_MODES:
            raise ValueError(f"label_mode must be one of {', '.join(LABEL_MODES)}, got "
                             f"{self.label_mode!r}")
        object.__setattr__(self, "demo_bags", tuple(str(b) for b in self.demo_bags))


@dataclass(frozen=True)
class TrialRecord:
    """A completed trial, as its bag records it.

    Attributes
    ----------
    trial_id : 1-based trial number
    bag_path : the trial's bag ("" for a trial kept in memory only)
    success, failure_mode, reward, grade, label_source, duration, note : its label and outcome
    trajectory : the model joints' (T, D) positions [rad] and (T,) stamps [s] of a trial kept
        in memory (an in-process session without a directory); None when it is in its bag
    parameters : a parameter-space trial's theta (its /lff/trial_parameters); () otherwise
    """

    trial_id: int
    bag_path: str
    success: bool
    failure_mode: str
    reward: float
    grade: int
    label_source: str
    duration: float
    note: str
    trajectory: tuple[np.ndarray, np.ndarray] | None = field(default=None, compare=False,
                                                             repr=False)
    parameters: tuple[float, ...] = ()

    @property
    def weight(self) -> float:
        """The update weight of its grade (:data:`GRADE_WEIGHTS`)."""
        return grade_weight(self.grade)

    @property
    def source(self) -> str:
        """What a model that merged it lists among its sources: the bag, or "trial <n>"."""
        return self.bag_path or f"trial {self.trial_id}"


@dataclass
class SessionDirectory:
    """The files of one session (see the module notes)."""

    path: Path
    settings_file: Path = field(init=False)

    def __post_init__(self) -> None:
        self.path = Path(self.path).expanduser()
        self.settings_file = self.path / "session.json"

    @property
    def model_dir(self) -> Path:
        return self.path / "model"

    @property
    def plot_path(self) -> Path:
        return self.path / "session.png"

    def trial_bag(self, trial_id: int) -> Path:
        return self.path / f"trial_{trial_id:04d}"

    def open(self, settings: SessionSettings) -> bool:
        """Create the directory for ``settings``, or check that it already holds them.

        Returns
        -------
        True when an existing session was found (a resume)

        Raises
        ------
        ValueError
            the directory holds another session (the message says what differs)
        OSError
            the directory cannot be created or written
        """
        remove_stale_temporaries(self.path)
        if self.settings_file.is_file():
            stored = self.settings()
            if stored != settings:
                differ = [k for k, v in asdict(settings).items() if asdict(stored)[k] != v]
                raise ValueError(
                    f"{self.path} holds another session (different {', '.join(differ)}: "
                    f"{', '.join(f'{k}={asdict(stored)[k]!r}' for k in differ)}); choose another "
                    "session_dir or the same settings")
            return True
        self.path.mkdir(parents=True, exist_ok=True)
        with atomic_write(self.settings_file) as handle:
            handle.write(json.dumps(asdict(settings), indent=2) + "\n")
        return False

    def settings(self) -> SessionSettings:
        try:
            data = json.loads(self.settings_file.read_text())
            return SessionSettings(**{**data, "demo_bags": tuple(data["demo_bags"])})
        except (OSError, ValueError, TypeError, KeyError) as exc:
            raise ValueError(f"{self.settings_file}: not a readable session file: {exc}") \
                from None

    def discard_partials(self) -> list[Path]:
        """Remove trials that were in progress when something stopped; returns what went."""
        gone = []
        for partial in sorted(self.path.glob(f"trial_*{PARTIAL_SUFFIX}")):
            shutil.rmtree(partial, ignore_errors=True)
            gone.append(partial)
        return gone

    def completed(self) -> list[TrialRecord]:
        """The completed trials, in order.

        Raises
        ------
        ValueError
            a trial bag cannot be read or the numbering has a gap
        """
        bags = sorted((int(m.group(1)), p) for p in self.path.iterdir()
                      if p.is_dir() and (m := _TRIAL_DIR.match(p.name))) \
            if self.path.is_dir() else []
        records = []
        for expected, (number, bag) in enumerate(bags, start=1):
            if number != expected:
                raise ValueError(f"{self.path}: trial {expected} is missing before {bag.name}")
            records.append(read_trial(bag))
        return records


def read_trial(bag: str | PathLike[str]) -> TrialRecord:
    """A trial bag's label and outcome.

    Raises
    ------
    BagError
        unreadable bag, or no /lff/demo_info or /lff/trial_outcome message (a parameter-space
        trial's /lff/trial_parameters is read when there)
    """
    contents = read_bag(bag, topics=[DEMO_INFO_TOPIC, TRIAL_OUTCOME_TOPIC,
                                     TRIAL_PARAMETERS_TOPIC])
    info = demo_info_data(contents.on(DEMO_INFO_TOPIC)[-1][1])
    outcome = trial_outcome_data(contents.on(TRIAL_OUTCOME_TOPIC)[-1][1])
    parameters = contents.messages.get(TRIAL_PARAMETERS_TOPIC) or []
    if not info.labelled:
        raise BagError(Path(bag), "the trial has no label")
    return TrialRecord(trial_id=outcome.trial_id, bag_path=str(bag), success=info.success,
                       failure_mode=info.failure_mode, reward=info.reward, grade=outcome.grade,
                       label_source=outcome.label_source, duration=outcome.duration,
                       note=outcome.note, parameters=tuple(
                           trial_parameters_data(parameters[-1][1]).values.tolist())
                       if parameters else ())
