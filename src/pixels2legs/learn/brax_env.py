"""Our tasks as brax environments, so that brax's own trainers (``brax.training.agents``) run on
our worlds: ``BraxTask(tasks.make("cliff"))`` is a ``brax.envs.base.Env``.

This module owns the adapter only: the world, the reward and the terminations stay the task's
(``pixels2legs.envs.tasks``), the trajectory generator stays ``pixels2legs.envs.pmtg``.

- Action: the LL's 15 outputs, clipped to [-1, 1] as our LL's are: 12 motor residuals
  (``policy.RESIDUAL_SCALE`` rad each) and the 3 PMTG parameters, turned into motor targets by
  ``rollout.ll_control``. An action of zeros runs the nominal open-loop trot (``pmtg.NOMINAL``).
- Observation (float32, flat): the LL's robot inputs (``robot.ll_observation``: roll, pitch,
  their rates, 12 motor angles), the TG's (cos phase, sin phase), the task input
  (``EnvState.task_obs``, empty on the cliff) and, with ``depth=True``, the HL's depth image
  flattened (``task.depth``). Raw values: brax's trainers normalize them if asked to.
- ``State.pipeline_state`` is a ``Walking``: our ``EnvState`` and the TG's state, so that brax's
  ``AutoResetWrapper`` restarts both together.
- reward: ``EnvState.reward`` (the capped progress); done: ``EnvState.done`` as float32. A
  finished episode stays frozen and earns 0, as in our own rollouts.
- metrics (summed per episode by brax's wrappers): ``progress``, the step's change of the task's
  progress (so its episode sum is the distance made), and ``ended_<reason>``, 1 at the step an
  episode ends for that ``world.Reason``. ``step`` keeps the metrics it did not write (brax's
  ``EvalWrapper`` adds ``reward`` to them and its scan needs the same keys back).

Keys: brax passes raw ``jax.random.PRNGKey`` keys (its wrappers read ``rng.shape[:-1]``); ``reset``
takes those or typed keys, and both draw the same world from the same bits.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
from flax import struct

from pixels2legs.envs import pmtg, robot, tasks  # first: they import MJX quietly
from pixels2legs.learn import policy, rollout
from pixels2legs.envs.world import EnvState, Reason
from brax.envs import base  # noqa: I001

ENDINGS = tuple(reason for reason in Reason if reason != Reason.RUNNING)


@struct.dataclass
class Walking:
    """brax's ``pipeline_state``: one env's episode and its TG."""

    env: EnvState
    tg: pmtg.PMTGState


class BraxTask(base.Env):
    """A pixels2legs task as a brax environment (one env; brax's wrappers batch it)."""

    def __init__(self, task: tasks.Task, depth: bool = False):
        self.task, self.depth = task, depth
        self.dt = float(task.model.opt.timestep)

    @property
    def observation_size(self) -> int:
        image = self.task.camera.resolution ** 2 if self.depth else 0
        return policy.LL_ROBOT_INPUTS + policy.TG_INPUTS + self.task.task_obs_dim + image

    @property
    def action_size(self) -> int:
        return policy.LL_OUTPUTS

    @property
    def backend(self) -> str:
        return "mjx"

    def reset(self, rng: jax.Array) -> base.State:
        walking = Walking(env=self.task.reset(rng), tg=pmtg.init())
        return base.State(pipeline_state=walking, obs=self.observe(walking),
                          reward=jnp.float32(0.0), done=jnp.float32(0.0),
                          metrics=metrics(walking.env, walking.env))

    def step(self, state: base.State, action: jax.Array) -> base.State:
        before: Walking = state.pipeline_state
        ctrl, tg = rollout.ll_control(before.tg, jnp.clip(action, -1.0, 1.0), self.dt)
        env = self.task.step(before.env, ctrl)
        tg = jax.tree.map(lambda old, new: jnp.where(before.env.done, old, new), before.tg, tg)
        walking = Walking(env=env, tg=tg)
        return state.replace(pipeline_state=walking, obs=self.observe(walking),
                             reward=env.reward.astype(jnp.float32),
                             done=env.done.astype(jnp.float32),
                             metrics={**state.metrics, **metrics(before.env, env)})

    def observe(self, walking: Walking) -> jax.Array:
        """Robot inputs, TG inputs, task input and (with ``depth``) the flat depth image."""
        env = walking.env
        parts = [robot.ll_observation(env.data), pmtg.observation(walking.tg), env.task_obs]
        if self.depth:
            parts.append(jnp.ravel(self.task.depth(env)))
        return jnp.concatenate(parts).astype(jnp.float32)


def metrics(before: EnvState, after: EnvState) -> dict[str, jax.Array]:
    """The step's progress and, for each ending, whether the episode ended with it here."""
    ended = after.done & ~before.done
    out = {"progress": (after.metrics.progress - before.metrics.progress).astype(jnp.float32)}
    for reason in ENDINGS:
        out[f"ended_{reason.name.lower()}"] = (ended & (after.metrics.reason == reason)
                                               ).astype(jnp.float32)
    return out
