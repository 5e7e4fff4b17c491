"""The horizon curriculum: training episodes that start short and lengthen as the population
survives them.

An iteration runs until the batch's last episode has ended, so its time grows with the episode
length: a 2 s episode costs a sixth of a whole 12 s one. ``Curriculum(start=1000)`` cuts the
training episodes at 1000 LL steps at first. After each iteration, where at least ``survival`` of
the population's episodes lived to the horizon (cut there, or ended by the time limit or at the
goal), the next iteration's horizon is ``growth`` times longer, rounded up to whole HL blocks and
capped at the task's episode length. An episode cut at the horizon keeps what it earned so far.

``start=None`` (the default, the paper's way) trains on whole episodes from the first iteration.
The horizon is part of the training state (``ars.ARSState.horizon``), so a checkpoint resumes it;
evaluation always runs whole episodes.
"""

from __future__ import annotations

import dataclasses
import math

import jax
import jax.numpy as jnp

from pixels2legs.envs.world import Reason

LIVED_TO_HORIZON = (Reason.RUNNING, Reason.TIME_LIMIT, Reason.GOAL)


@dataclasses.dataclass(frozen=True)
class Curriculum:
    start: int | None = None  # LL steps of the first iterations' episodes; None: whole episodes
    survival: float = 0.8  # share of episodes living to the horizon that lengthens it
    growth: float = 2.0  # factor by which the horizon lengthens

    def __post_init__(self):
        if self.start is not None and self.start < 1:
            raise ValueError(f"horizon start {self.start} must be at least 1 LL step")
        if not 0.0 < self.survival <= 1.0:
            raise ValueError(f"horizon survival {self.survival} must lie in (0, 1]")
        if not self.growth > 1.0:
            raise ValueError(f"horizon growth {self.growth} must be above 1")

    def first(self, max_steps: int, block: int) -> int:
        """The first iteration's horizon in LL steps."""
        if self.start is None:
            return max_steps
        return min(max_steps, _whole_blocks(self.start, block))

    def next(self, horizon, survived_share, max_steps: int, block: int) -> jax.Array:
        """The horizon after an iteration at ``horizon`` in which ``survived_share`` of the
        episodes lived to it (traceable)."""
        # the float32 quotient of an exact multiple may land just above it: 1e-3 keeps it
        blocks = jnp.ceil(horizon * self.growth / block - 1e-3)
        longer = jnp.maximum(blocks * block, horizon + block)
        longer = jnp.minimum(longer, max_steps).astype(jnp.int32)
        return jnp.where(survived_share >= self.survival, longer, horizon).astype(jnp.int32)


def _whole_blocks(steps: int, block: int) -> int:
    return int(math.ceil(steps / block) * block)


def survived_share(reasons: jax.Array) -> jax.Array:
    """The share of episodes whose end ``reasons`` (world.Reason) mean they lived to the
    horizon."""
    lived = jnp.zeros(reasons.shape, bool)
    for reason in LIVED_TO_HORIZON:
        lived = lived | (reasons == reason)
    return jnp.mean(lived)
