"""The compiled kernels: loaded once before a control loop, never compiled inside it."""
import numpy as np
import pytest

from lff_learner import kernels
from lff_learner.gmm import GaussianMixture
from lff_learner.policy import (BalancedMeanPolicy, DonutPolicy, MeanPolicy, PolicyOptions,
                                VelocityField)
from lff_learner.scaling import Standardizer

CACHED = (kernels.conditional_log_weights_and_means, kernels.mixture_moments,
          kernels.largest_eigenvalue, kernels.dmm_log_density_and_grad, kernels.dmm_bfgs,
          kernels.dmm_gradient_ascent, kernels.log_profiles)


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
    assert compiled == [1] * len(CACHED)
    rng = np.random.default_rng(0)
    for n_dims in (1, 7):
        fields = [read_only_field(n_dims, rng), read_only_field(n_dims, rng)]
        policy = POLICIES[method](fields, options)
        state, previous = [0] * n_dims, None          # ints: converted at the boundary
        for _ in range(5):
            previous, _ = policy.velocity(state, previous)
            assert np.isfinite(previous).all()
            state = list(np.asarray(state) + 0.002 * previous)
    # Another specialisation would have been compiled inside the control loop (seconds).
    assert [len(kernel.signatures) for kernel in CACHED] == compiled
