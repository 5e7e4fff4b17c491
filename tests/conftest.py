"""Shared, compiled-once fixtures: MJX compiles slowly on a CPU, so every physics test reuses
one model and one rollout program (``sim.rollout_jit`` at 1500 steps)."""

import jax
import numpy as np
import pytest
from mujoco import mjx

from pixels2legs import pmtg, robot, sim

ROLLOUT_STEPS = 1500
# The documented open-loop trot (also the demo's default and the benchmark's controls).
TROT = pmtg.make_params(**pmtg.NOMINAL)
STAND = pmtg.make_params(frequency=0.0, intensity=0.0, height=0.0)


@pytest.fixture(scope="session")
def model():
    return robot.load()


@pytest.fixture(scope="session")
def mx(model):
    return mjx.put_model(model)


def _rollout(model, mx, params):
    targets = sim.pmtg_targets(params, ROLLOUT_STEPS, float(model.opt.timestep))
    _, trajectory = sim.rollout_jit(mx, sim.standing_data(model, mx), targets)
    return np.asarray(targets), jax.tree.map(np.asarray, trajectory)


@pytest.fixture(scope="session")
def stand_rollout(model, mx):
    """(targets, trajectory) of 1500 steps at the default pose."""
    return _rollout(model, mx, STAND)


@pytest.fixture(scope="session")
def trot_rollout(model, mx):
    """(targets, trajectory) of 1500 steps of the documented open-loop trot."""
    return _rollout(model, mx, TROT)
