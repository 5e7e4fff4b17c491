"""Adam on ARS's gradient estimate: ``--optimizer adam``, an option, not the paper's.

The strategy keeps ARS V2-t's sampling, ranking and gradient estimate (``ars.ARS``) and steps
alpha times Adam's direction (optax's ``scale_by_adam``) instead of alpha times the estimate.
Adam's moments are this strategy's step state, checkpointed with the rest of the ARS state.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import optax

from pixels2legs.learn import ars


class Adam(ars.ARS):
    """ARS's gradient estimate, stepped by Adam; the iteration counts Adam's steps."""

    def step_state(self, theta: jax.Array) -> dict:
        # two buffers: the iteration donates its state, and one buffer cannot be donated twice
        return {"mu": jnp.zeros(theta.shape, jnp.float32),
                "nu": jnp.zeros(theta.shape, jnp.float32)}

    def step(self, gradient, step_size, state: ars.ARSState):
        moments = optax.ScaleByAdamState(count=state.iteration, mu=state.step_state["mu"],
                                         nu=state.step_state["nu"])
        direction, moments = optax.scale_by_adam().update(gradient, moments)
        return step_size * direction, state.replace(step_state={"mu": moments.mu,
                                                                "nu": moments.nu})
