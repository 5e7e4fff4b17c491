"""The free-space rule, a hand-written HL for the maze tasks, and the HL network cloned from it:
the warm start ``train --hl-start free-space`` (a deviation from the paper, whose HL starts at
random; it needs ``--ll-from``, an LL that walks).

The rule turns towards the half of the depth image with more free space. Free space on a side is
the mean depth of that half's upper rows (pillars and walls; the floor lies below the horizon).
The command is ``straight + clip(gain * (left - right) + goal_gain * sin(bearing)) * left_turn``,
clipped to [-1, 1] and held for the shortest duration; the bearing is the task's target (the
goal; in maze traversal the origin) seen from the robot's heading. ``straight`` (the command
that walks fastest with least turning) and ``left_turn`` (the unit direction in latent space
that turns left) belong to the LL that the rule drives: ``calibrate`` measures them on a grid of
commands held from standing on flat ground.

The clone is the paper's HL network fitted by Adam (optax) to the rule's outputs on depth images
at random free poses of random worlds. The task inputs' statistics are then frozen at those
views' moments, so that the inputs the clone was fitted on keep their scale in training.
"""

from __future__ import annotations

import dataclasses
import math

import jax
import jax.numpy as jnp
import numpy as np
import optax
from flax import struct

from pixels2legs.envs import robot, world
from pixels2legs.learn import ars, walks

HL_STARTS = ("fresh", "free-space")  # how a hierarchical run's HL starts
CALIBRATION_GRID = 11  # commands per latent axis (steps of 0.2)
CALIBRATION_SECONDS = 2.0
STRAIGHT_TURN = 0.15  # rad over the calibration's hold: what counts as walking straight
UPRIGHT_HEIGHT = 0.3  # m; a hold whose trunk drops below it fell
VIEWS = 8192  # random poses drawn for the clone (those touching a pillar or wall are left out)
FIT_STEPS = 2000  # Adam steps of the clone's fit


@dataclasses.dataclass(frozen=True)
class Rule:
    straight: tuple[float, ...]  # the latent command that walks straight
    left_turn: tuple[float, ...]  # unit direction in latent space that turns left
    gain: float = 4.0
    goal_gain: float = 0.0

    def command(self, image, bearing_sin=0.0):
        """The latent command for one depth image (rows x cols) and the target's bearing."""
        return self.steer(self.gain * free_space_difference(image)
                          + self.goal_gain * bearing_sin)

    def steer(self, offset):
        """The latent command that turns by ``offset`` (clipped to [-1, 1]; + is left)."""
        turn = jnp.clip(offset, -1.0, 1.0)
        return jnp.clip(jnp.asarray(self.straight) + turn * jnp.asarray(self.left_turn),
                        -1.0, 1.0)


def free_space_difference(image):
    """Mean depth of the left half's upper rows minus the right half's."""
    rows, cols = image.shape
    upper = image[: rows // 2]
    return jnp.mean(upper[:, : cols // 2]) - jnp.mean(upper[:, cols // 2:])


def calibration_walks(hierarchy, params, normalizer) -> walks.LatentWalks:
    """``params``' LL held at every command of the calibration grid, from standing."""
    commands = walks.command_grid(CALIBRATION_GRID, hierarchy.policy.command_dim)
    return walks.hold_commands(hierarchy, params, normalizer, commands, CALIBRATION_SECONDS)


def outcomes(held: walks.LatentWalks):
    """Per held command: (heading change wrapped to (-pi, pi], forward distance in m, whether
    it stayed upright, whether it walked straight upright)."""
    turn = np.angle(np.exp(1j * held.yaw[:, -1]))
    forward = held.xy[:, -1, 0]
    upright = held.height.min(axis=1) > UPRIGHT_HEIGHT
    return turn, forward, upright, upright & (np.abs(turn) < STRAIGHT_TURN)


def calibrate(hierarchy, params, normalizer, goal_gain: float = 0.0) -> Rule:
    """The rule for ``params``' LL: its straight command and left-turn direction, measured."""
    held = calibration_walks(hierarchy, params, normalizer)
    commands = held.commands
    turn, forward, upright, straight = outcomes(held)
    if upright.sum() < 3:
        raise ValueError("the LL falls under almost every command; --hl-start free-space needs "
                         "an LL that walks (--ll-from a trained run)")
    design = np.concatenate([np.ones((len(commands), 1)), commands], axis=1)[upright]
    slope = np.linalg.lstsq(design, turn[upright], rcond=None)[0][1:]
    candidates = np.flatnonzero(straight) if straight.any() else np.flatnonzero(upright)
    best = candidates[np.argmax(forward[candidates])]
    left = slope / max(np.linalg.norm(slope), 1e-9)
    return Rule(straight=tuple(float(v) for v in commands[best]),
                left_turn=tuple(float(v) for v in left), goal_gain=goal_gain)


@struct.dataclass
class Views:
    images: jax.Array  # (V, rows, cols) depth images
    task_obs: jax.Array  # (V, task_obs_dim) raw task inputs
    bearing_sin: jax.Array  # (V,) sin of the target's bearing from the heading


def random_views(task, count: int, seed: int, chunk: int = 512) -> Views:
    """What the HL sees at random free poses of ``count`` random worlds (those touching a pillar
    or a wall left out), drawn ``chunk`` at a time by one compiled program."""
    keys = jax.random.split(jax.random.key(seed), (count, 3))
    half = task.config.arena / 2 - 1.0
    base = jnp.asarray(robot.standing_qpos(task.model))

    def view(k):
        state = task.reset(k[0])
        xy = jax.random.uniform(k[1], (2,), minval=-half, maxval=half)
        yaw = jax.random.uniform(k[2], (), maxval=2 * math.pi)
        state = task.teleport(state, base.at[:2].set(xy).at[3:7].set(world.heading_quat(yaw)))
        to_target = task.origin(state.world) - xy
        bearing = jnp.arctan2(to_target[1], to_target[0]) - yaw
        return (task.depth(state), state.task_obs, jnp.sin(bearing),
                ~task.touches(xy, yaw, state.world))

    views = jax.jit(jax.vmap(view))
    parts = [views(keys[i:i + chunk]) for i in range(0, count, chunk)]
    images, task_obs, bearing_sin, free = (jnp.concatenate(p) for p in zip(*parts))
    return Views(images[free], task_obs[free], bearing_sin[free])


def targets(rule: Rule, views: Views) -> jax.Array:
    """(V, 1 + latent_dim) HL outputs of the rule: the shortest duration, then the command."""
    command = jax.vmap(rule.command)(views.images, views.bearing_sin)
    return jnp.concatenate([-jnp.ones((len(command), 1)), command], axis=1)


def clone(net, high0, images, task_obs, wanted, steps: int = FIT_STEPS, lr: float = 3e-3,
          batch: int = 256, seed: int = 0):
    """HL parameters, from ``high0``, fitted to ``wanted`` outputs by Adam on minibatches of
    (image, normalized task input), an HL with a memory (``hl_memory``) from a zero one;
    returns them with the mean squared error over all views before and after."""
    opt = optax.adam(lr)

    def loss(high, rows):
        out, _ = jax.vmap(lambda i, t: net.apply({"params": high}, i, t))(images[rows],
                                                                           task_obs[rows])
        return jnp.mean((out - wanted[rows]) ** 2)

    @jax.jit
    def update(high, opt_state, key):
        rows = jax.random.randint(key, (batch,), 0, len(images))
        updates, opt_state = opt.update(jax.grad(loss)(high, rows), opt_state, high)
        return optax.apply_updates(high, updates), opt_state

    high, opt_state = high0, opt.init(high0)
    for key in jax.random.split(jax.random.key(seed), steps):
        high, opt_state = update(high, opt_state, key)
    every = jnp.arange(len(images))
    return high, float(jax.jit(loss)(high0, every)), float(jax.jit(loss)(high, every))


def view_stats(task_obs: jax.Array) -> ars.RunningStats:
    """Running statistics of the views' task inputs (one batch folded in by ``ars.merge``)."""
    sums = ars.ObservationSums(count=jnp.float32(len(task_obs)), total=jnp.sum(task_obs, 0),
                               squares=jnp.sum(task_obs ** 2, 0))
    return ars.merge(ars.stats_init(task_obs.shape[1]), sums)


def cloned_start(trainer, state: ars.ARSState, seed: int) -> tuple[ars.ARSState, dict]:
    """``state`` whose HL is a clone of the rule calibrated on its LL, with the task inputs'
    statistics frozen at the views' moments; and a report of the calibration and the fit."""
    params = trainer.unravel(state.theta)
    rule = calibrate(trainer.hierarchy, params, ars.normalizer(state.obs),
                     goal_gain=trainer.task.rule_goal_gain)
    seen = random_views(trainer.task, VIEWS, seed)
    dim = trainer.task.task_obs_dim
    stats = view_stats(seen.task_obs)
    high, before, after = clone(trainer.policy.high_net, params["high"], seen.images,
                                ars.normalizer(stats)(seen.task_obs), targets(rule, seen),
                                steps=FIT_STEPS, seed=seed)
    state = state.replace(
        theta=trainer.ravel({**params, "high": high}),
        obs=jax.tree.map(lambda mine, new: mine.at[:dim].set(new), state.obs, stats),
        obs_frozen=state.obs_frozen.at[:dim].set(True))
    return state, {"straight": rule.straight, "left_turn": rule.left_turn,
                   "goal_gain": rule.goal_gain, "views": int(len(seen.images)),
                   "loss_before": before, "loss_after": after}
