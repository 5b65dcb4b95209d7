"""The compiled kernels: loaded once before a control loop, never compiled inside it."""
import numpy as np
import pytest
from numba.core.dispatcher import Dispatcher

from lff_learner import kernels
from lff_learner.envelope import Envelope, Limits
from lff_learner.gmm import GaussianMixture
from lff_learner.policy import (BalancedMeanPolicy, DonutPolicy, MeanPolicy, PolicyOptions,
                                VelocityField)
from lff_learner.scaling import Standardizer

# Every kernel compiled and cached on its own (the inlined optimiser loops are part of theirs).
CACHED = [kernel for kernel in vars(kernels).values()
          if isinstance(kernel, Dispatcher) and kernel.targetoptions.get("inline") != "always"]


def read_only_field(n_dims, rng):
    """A K = 3 state-velocity model of D joints whose arrays are read-only, as loaded data
    may be."""
    d = 2 * n_dims
    factors = rng.normal(size=(3, d, d))
    arrays = [np.full(3, 1 / 3), rng.normal(size=(3, d)),
              factors @ np.swapaxes(factors, 1, 2) + np.eye(d)]
    for a in arrays:
        a.flags.writeable = False
    scaler = Standardizer.from_parameters(np.zeros(d), np.ones(d))
    return VelocityField(GaussianMixture.from_parameters(*arrays), scaler)


POLICIES = {
    "dmm": lambda fields, options: DonutPolicy(fields[0], options, random_state=0),
    "mean": lambda fields, options: MeanPolicy(fields[0], options),
    "balanced": lambda fields, options: BalancedMeanPolicy(fields, [1.0, 2.0], options),
}


@pytest.mark.parametrize("method, options", [
    ("dmm", PolicyOptions()), ("dmm", PolicyOptions(optimizer="gradient")),
    ("dmm", PolicyOptions(first_step="random", multiway="always")),
    ("mean", PolicyOptions()), ("balanced", PolicyOptions())])
def test_policy_queries_after_warm_up_compile_nothing(method, options):
    kernels.warm_up()
    compiled = [len(kernel.signatures) for kernel in CACHED]
    assert max(compiled) == 1  # (0: called by other kernels only)
    rng = np.random.default_rng(0)
    for n_dims in (1, 7):
        fields = [read_only_field(n_dims, rng), read_only_field(n_dims, rng)]
        policy = POLICIES[method](fields, options)
        joints = [f"j{i}" for i in range(n_dims)]
        region = np.column_stack([np.full(n_dims, -1.0), np.ones(n_dims)])
        region.flags.writeable = False
        envelope = Envelope(joints, region, Limits.given(joints, [0.01] * n_dims))
        state, previous = [0] * n_dims, None          # ints: converted at the boundary
        for _ in range(5):
            previous, _ = policy.velocity(state, previous)
            assert np.isfinite(previous).all()
            state = list(np.asarray(state) + 0.002 * previous)
            assert envelope.check(np.asarray(state))[1] is None
            assert envelope.bound(previous)[1] > 0
    # Another specialisation would have been compiled inside the control loop (seconds).
    assert [len(kernel.signatures) for kernel in CACHED] == compiled
