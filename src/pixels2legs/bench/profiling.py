"""Where a training iteration spends its time: the real iteration beside variants that each
leave one stage out (``python -m pixels2legs.bench profile``).

Stages:
  rays     the depth image (ray casts against the world)
  cnn      the HL network
  ll       the LL network and the normalization of its inputs
  physics  ``mjx.step`` with the world's reward, terminations and metrics
  ars      ask, tell and the observation statistics: an iteration whose rollout is empty

Each variant swaps its stage for a cheap stand-in that still depends on the state, so XLA can
neither hoist it out of the loop nor drop what feeds it; everything else is the trainer's own
code. Episode lengths differ between variants (without physics nobody falls), so the rollout
stages are compared per computed LL step, the ARS update per iteration.
"""

from __future__ import annotations

import time

import jax
import jax.numpy as jnp

from pixels2legs.learn import ars, policy, rollout, trainer
from pixels2legs.envs.world import Reason

STAGES = ("rays", "cnn", "ll", "physics", "ars")


class WithoutRays(rollout.Hierarchy):
    def think(self, params, norm, walker):
        task_obs = norm(self.observe(walker))[:self.task.task_obs_dim]
        size = self.task.camera.resolution
        image = jnp.full((size, size), walker.env.data.qpos[2])
        return self.policy.high(params, image, task_obs, walker.memory)


class WithoutCNN(rollout.Hierarchy):
    def think(self, params, norm, walker):
        level = jnp.mean(self.task.depth(walker.env))
        return policy.HighOutput(jnp.full(self.policy.command_dim, level), level, walker.memory)


class WithoutLL(rollout.Hierarchy):
    def act(self, params, norm, walker):
        raw = self.observe(walker)
        ll_out = jnp.zeros(policy.LL_OUTPUTS) + walker.command[0]
        ctrl, tg = rollout.ll_control(walker.tg, ll_out, self.dt)
        return ctrl, tg, raw


class StillTask:
    """A task whose step only applies the controls and counts: no physics, nobody falls."""

    def __init__(self, task):
        self._task = task

    def __getattr__(self, name):
        return getattr(self._task, name)

    def step(self, state, action):
        count = state.step + 1
        return state.replace(data=state.data.replace(ctrl=action), step=count,
                             reward=jnp.float32(0), done=count >= self._task.max_steps)


class WithoutPhysics(rollout.Hierarchy):
    def __init__(self, task, pol, schedule):
        super().__init__(StillTask(task), pol, schedule)


class WithoutRollout(rollout.Hierarchy):
    """Empty episodes of the right shapes: what is left is the ARS update."""

    def run(self, params, norm, keys, trace=False, horizon=None):
        shape, dim = keys.shape[:2], self.obs_dim
        zeros = jnp.zeros(shape)
        sums = ars.ObservationSums(zeros, jnp.zeros(shape + (dim,)), jnp.zeros(shape + (dim,)))
        length = jnp.zeros(shape, jnp.int32)
        return rollout.Episodes(returns=zeros, length=length,
                                reason=length + Reason.TIME_LIMIT, progress=zeros,
                                distance_to_goal=zeros, decisions=length, sums=sums,
                                blocks=jnp.int32(0), world=None, path=None)


VARIANTS = {None: rollout.Hierarchy, "rays": WithoutRays, "cnn": WithoutCNN, "ll": WithoutLL,
            "physics": WithoutPhysics, "ars": WithoutRollout}


def time_variant(config: trainer.TrainConfig, stage: str | None, iterations: int) -> dict:
    """Compile and run ``iterations`` iterations of the trainer without ``stage``."""
    program = (trainer.trainer_for(config) if stage is None  # shares the training compile
               else trainer.Trainer(config, VARIANTS[stage]))
    state = program.initial_state(config.seed)
    compiled = program.compiled(state)
    seconds, computed = 0.0, 0
    for _ in range(iterations):
        began = time.perf_counter()
        state, log = compiled(state)
        computed += int(jax.device_get(log.computed_steps))
        seconds += time.perf_counter() - began
    return {"left_out": stage or "nothing", "compile_s": program.compile_seconds,
            "iteration_s": seconds / iterations, "computed_steps": computed / iterations}


def stage_shares(rows: list[dict]) -> list[dict]:
    """Each stage's share of the full iteration, from the variants' times.

    Per computed step, a rollout stage costs (full - variant); the ARS update costs its
    iteration time. What no stage explains is the loop itself (selects, observation sums,
    the TG) and what XLA overlaps."""
    by = {r["left_out"]: r for r in rows}
    full = by["nothing"]
    update_s = by["ars"]["iteration_s"] if "ars" in by else 0.0

    def per_step(r):
        return (r["iteration_s"] - update_s) / max(r["computed_steps"], 1.0)

    out = []
    for r in rows:
        if r["left_out"] == "nothing":
            continue
        if r["left_out"] == "ars":
            seconds = update_s
        else:
            seconds = (per_step(full) - per_step(r)) * full["computed_steps"]
        out.append({**r, "stage_s": seconds, "share": seconds / full["iteration_s"]})
    return out
