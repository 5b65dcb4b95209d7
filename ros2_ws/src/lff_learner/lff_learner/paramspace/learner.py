"""The session runner's :class:`~lff_learner.runner.Learner` in parameter space. ROS-free.

A parameter-space learner fits one of the seven models (:mod:`.models`) to a person's failed
attempts (the session's "demonstration" bags are the players' bags of attempts), draws one
theta per trial from its MultiDonut by rejection sampling, and merges each failed trial by its
theta (models 3 and 4 change, the others stay as fitted). Drawing is cheap (well under a
millisecond), so the learner lives in the process that runs the session: the trial manager node,
or an in-process session; it keeps no checkpoint, since the runner rebuilds it on resume from
the bags (the fit, then every completed failed trial's theta in order: its ``sources``).

Trial ``n`` of a session with seed ``s`` draws from its own random stream
(``SeedSequence([s, 4, n])``), so a resumed session draws what the interrupted one would have.
"""
from __future__ import annotations

import math

import numpy as np

from lff_learner.runner import SessionError, Unmergeable
from lff_learner.server import Logger, ModelSummary
from lff_learner.session import SessionSettings, TrialRecord
from lff_sim_bridge.parameter_task import ParameterSpace

from .attempts import read_attempts
from .models import PARAMETER_METHOD, ModelOptions, ParameterModel, check_model
from .sampling import Draw, sample

__all__ = ["PARAMETER_METHOD", "ParameterLearner"]
_STREAM = 4
"""The draws' random stream (after lff_learner.session.PURPOSES' 1..3)."""


class ParameterLearner:
    """One of the seven models as the runner's Learner (module notes).

    Parameters
    ----------
    space : the task's parameter space
    model : the model's name (:data:`~.models.MODEL_NAMES`)
    log : where it says what it did
    options : the models' settings

    Raises
    ------
    ValueError
        an unknown model (the message lists them)
    """

    def __init__(self, space: ParameterSpace, model: str, log: Logger,
                 options: ModelOptions = ModelOptions()) -> None:
        self.space, self.model_name = space, check_model(model)
        self.options, self.log = options, log
        self.model: ParameterModel | None = None
        self.sources: list[str] = []
        self.n_updates = 0
        self.message = "not fitted"

    def status(self) -> ModelSummary:
        model = self.model
        return ModelSummary(
            fitted=model is not None, method=PARAMETER_METHOD, joints=self.space.names,
            n_components=0 if model is None else model.distribution().n_holes,
            n_points=0 if model is None else model.attempts.shape[0],
            total_weight=math.nan if model is None else float(model.weights.sum()),
            log_likelihood=math.nan, bic=math.nan, n_updates=self.n_updates, checkpoint="",
            max_trial_duration=math.nan, reward_weighted=False, sources=tuple(self.sources),
            message=self.message)

    def fit(self, settings: SessionSettings) -> ModelSummary:
        """Build the model from the session's bags of attempts; SessionError when they cannot
        be used (the message says which bag and why)."""
        try:
            attempts = read_attempts(settings.demo_bags, settings.task, self.space)
            if attempts.failures.shape[0] == 0:
                raise ValueError("the attempts hold no failure before the first success")
            model = ParameterModel(self.model_name, attempts.failures, self.space.lower,
                                   self.space.upper, self.options)
        except ValueError as exc:  # BagError is a ValueError
            raise SessionError(f"cannot fit the {self.model_name} model: {exc}") from None
        self.model, self.sources, self.n_updates = model, list(settings.demo_bags), 0
        self.message = (f"{self.model_name} model of {attempts.failures.shape[0]} failed "
                        f"attempts from {len(settings.demo_bags)} bag(s): "
                        f"{model.distribution().n_holes} holes")
        return self.status()

    def update(self, record: TrialRecord, reward: float) -> ModelSummary:
        """Merge a failed trial by its theta; Unmergeable when it has none the space accepts."""
        if self.model is None:
            raise SessionError("the parameter-space learner has no model to merge into")
        if not record.parameters:
            raise Unmergeable(f"trial {record.trial_id} holds no parameters")
        try:
            theta = self.space.check(record.parameters, f"trial {record.trial_id}")
        except ValueError as exc:
            raise Unmergeable(str(exc)) from None
        change = self.model.observe(theta)
        self.sources.append(record.source)
        self.n_updates += 1
        self.message = f"trial {record.trial_id} merged: {change}"
        return self.status()

    def draw(self, trial_id: int, seed: int) -> Draw:
        """Trial ``trial_id``'s theta (module notes); SessionError when the MultiDonut cannot be
        sampled (or there is no model)."""
        if self.model is None:
            raise SessionError("the parameter-space learner has no model to draw from")
        rng = np.random.default_rng(np.random.SeedSequence([seed, _STREAM, trial_id]))
        try:
            return sample(self.model.distribution(), rng)
        except ValueError as exc:  # SamplingError
            raise SessionError(f"cannot draw trial {trial_id}'s parameters: {exc}") from None
