"""Evaluation: a trained policy (a checkpoint, or a shipped policy by name) run unperturbed on
fresh worlds, and the summary of its episodes (returns, success, how episodes ended)."""

from __future__ import annotations

import copy
import dataclasses
from pathlib import Path

import jax
import numpy as np

from pixels2legs.envs import tasks
from pixels2legs.learn import ars, checkpoints, pretrained
from pixels2legs.envs.tasks import Task
from pixels2legs.envs.world import Reason
from pixels2legs.learn.trainer import TrainConfig, Trainer, has_task_frame, trainer_for

EVALUATION_SEED = 1_000_003  # far from training seeds' world keys


class Evaluation:
    """A loaded checkpoint or shipped policy (``pixels2legs.learn.pretrained``, by its name): its
    config, trainer (program builder), parameters and normalizer. ``run_dir`` is where the
    tools write their pictures: the run's directory, or ``pretrained/<name>`` for a shipped
    policy."""

    def __init__(self, checkpoint: str | Path):
        if pretrained.is_shipped(checkpoint):
            shipped = pretrained.load(str(checkpoint))
            self.run_dir = Path("pretrained") / shipped.name
            self.run_dir.mkdir(parents=True, exist_ok=True)
            self.config, params, obs = shipped.config, shipped.params, shipped.obs
            self.iteration = shipped.iteration
        else:
            self.run_dir, iteration = checkpoints.run_dir_of(checkpoint)
            self.config = TrainConfig.from_dict(checkpoints.load_config_dict(self.run_dir))
            tree = checkpoints.restore(self.run_dir, iteration)
            params, obs = tree["params"], ars.RunningStats(**tree["obs"])
            self.iteration = int(tree["iteration"])
        self.trainer: Trainer = trainer_for(self.config)
        checkpoints.check_params(params, self.trainer.template, str(checkpoint))
        self.params = params
        self.normalizer = ars.normalizer(obs)

    def on(self, task: str | None = None, max_steps: int | None = None,
           pillars: int | None = None, goal_reward: str | None = None) -> Evaluation:
        """This policy on ``task`` with episodes of ``max_steps`` LL steps among ``pillars``
        pillars (each defaulting to the checkpoint's own); refuses a task the policy's inputs
        do not fit. A run trained on near goals (``goal_distance``) keeps them in the open
        arena; among pillars its goals are the corners. Goal finding is scored with the paper's
        reward, whatever reward the run trained on, unless ``goal_reward`` names another."""
        own = self.config
        task = task or own.task
        maze_like = has_task_frame(task)  # the check below says why these fall back
        if pillars is None:
            pillars = own.pillars if maze_like else None
        near_goals = own.goal_distance if task == "goal" and pillars == 0 else None
        config = dataclasses.replace(own, task=task, max_steps=max_steps or own.max_steps,
                                     task_frame=own.task_frame if maze_like else "world",
                                     hl_start=own.hl_start if maze_like else "fresh",
                                     pillars=pillars, goal_distance=near_goals).scoring
        if goal_reward is not None:
            config = dataclasses.replace(config, goal_reward=goal_reward)
        if config == own:
            return self
        moved = copy.copy(self)
        moved.config, moved.trainer = config, trainer_for(config)
        try:
            checkpoints.check_params(self.params, moved.trainer.template, str(self.run_dir))
        except checkpoints.CheckpointError:
            raise ValueError(f"{self.run_dir} was trained on the {own.task} task: its policy "
                             f"takes {self.trainer.task.task_obs_dim} task inputs and the "
                             f"{config.task} task gives {moved.trainer.task.task_obs_dim}; use "
                             f"--task {own.task}, or a checkpoint trained on {config.task}"
                             ) from None
        return moved

    def run(self, episodes: int, seed: int):
        keys = jax.random.split(jax.random.key(seed), (1, episodes))
        params = jax.tree.map(lambda x: x[None], self.params)
        return jax.device_get(self.trainer.episodes(params, self.normalizer, keys, True))


def summarize(task: Task | str, episodes) -> dict:
    """Mean and spread of the returns, the success rate (the task's ``success_reason``) and
    the share of episodes ending for each other reason; ``task`` is a task or its name."""
    returns = np.asarray(episodes.returns).reshape(-1)
    reason = np.asarray(episodes.reason).reshape(-1)
    success = (task if isinstance(task, Task) else tasks.task_class(task)).success_reason
    return {"episodes": int(returns.size), "mean_return": float(returns.mean()),
            "std_return": float(returns.std()),
            "mean_length": float(np.mean(episodes.length)),
            "success_rate": float(np.mean(reason == success)),
            "fall_rate": float(np.mean(reason == Reason.FELL)),
            "off_cliff_rate": float(np.mean(reason == Reason.OFF_CLIFF)),
            "collision_rate": float(np.mean(reason == Reason.COLLISION)),
            "unstable_rate": float(np.mean(reason == Reason.UNSTABLE)),
            "mean_hl_decisions": float(np.mean(episodes.decisions))}
