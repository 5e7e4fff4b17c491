"""``python -m pixels2legs.evaluate CHECKPOINT --episodes 256``: a trained policy on fresh worlds.

CHECKPOINT is a run directory (its latest checkpoint), ``RUN_DIR/checkpoints/<iteration>``, or
the name of a policy shipped with the package (``python -m pixels2legs.evaluate cliff``).
Runs the unperturbed policy for ``--episodes`` episodes (of the run's length, or ``--max-steps``)
on worlds drawn from ``--seed`` (not the training worlds), prints mean and std return, success
rate (the goal reached, or for cliff and maze the whole episode survived), fall, off-cliff and
collision rates, writes them as JSON and draws a top view of the first episodes' paths with a
dot at every HL decision.
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import json
import math
import sys
from pathlib import Path

import jax
import matplotlib
import numpy as np

from pixels2legs import ars, checkpoints, compile_cache, pretrained, show
from pixels2legs.trainer import TrainConfig, Trainer, trainer_for
from pixels2legs.world import Reason

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

EVALUATION_SEED = 1_000_003  # far from training seeds' world keys
DRAWN_EPISODES = 4


class Evaluation:
    """A loaded checkpoint or shipped policy (``pixels2legs.pretrained``, by its name): its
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

    def on(self, task: str | None = None, max_steps: int | None = None) -> Evaluation:
        """This policy on ``task`` with episodes of ``max_steps`` LL steps (each defaulting to
        the checkpoint's own); refuses a task the policy's inputs do not fit."""
        own = self.config
        config = dataclasses.replace(own, task=task or own.task,
                                     max_steps=max_steps or own.max_steps)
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


def summarize(task_name: str, episodes) -> dict:
    returns = np.asarray(episodes.returns).reshape(-1)
    reason = np.asarray(episodes.reason).reshape(-1)
    success = Reason.GOAL if task_name == "goal" else Reason.TIME_LIMIT
    return {"episodes": int(returns.size), "mean_return": float(returns.mean()),
            "std_return": float(returns.std()),
            "mean_length": float(np.mean(episodes.length)),
            "success_rate": float(np.mean(reason == success)),
            "fall_rate": float(np.mean(reason == Reason.FELL)),
            "off_cliff_rate": float(np.mean(reason == Reason.OFF_CLIFF)),
            "collision_rate": float(np.mean(reason == Reason.COLLISION)),
            "unstable_rate": float(np.mean(reason == Reason.UNSTABLE)),
            "mean_hl_decisions": float(np.mean(episodes.decisions))}


def draw_paths(evaluation: Evaluation, episodes, path: Path) -> None:
    task = evaluation.trainer.task
    count = min(DRAWN_EPISODES, np.asarray(episodes.returns).shape[1])
    fig, axes = plt.subplots(1, count, figsize=(4.5 * count, 4.5), constrained_layout=True,
                             squeeze=False)
    for i, axis in enumerate(axes[0]):
        axis.set_facecolor("#20242a" if task.name == "cliff" else "#eeeeee")
        show.draw_world(axis, task, jax.tree.map(lambda x, i=i: np.asarray(x)[0, i],
                                                 episodes.world))
        trace = np.asarray(episodes.path)[0, i]
        trace = trace[~np.isnan(trace[:, 0])]
        axis.plot(trace[:, 0], trace[:, 1], color="tab:orange", lw=1.5)
        axis.plot(trace[:1, 0], trace[:1, 1], "s", color="tab:blue", ms=7, label="start")
        decided = trace[trace[:, 2] > 0]
        axis.plot(decided[:, 0], decided[:, 1], "o", color="white", mec="black", ms=4)
        reason = Reason(int(np.asarray(episodes.reason)[0, i])).name.lower()
        axis.set_title(f"episode {i}: return {float(np.asarray(episodes.returns)[0, i]):.2f}, "
                       f"{reason}")
        show.frame(axis, task, trace[:, :2])
    fig.suptitle(f"{evaluation.config.task} / {evaluation.config.policy.kind}, iteration "
                 f"{evaluation.iteration}: dots are HL decisions")
    fig.savefig(path, dpi=80)
    plt.close(fig)


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m pixels2legs.evaluate", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("checkpoint", help="run directory, RUN_DIR/checkpoints/<iteration>, or "
                                           "a shipped policy's name")
    parser.add_argument("--episodes", type=int, default=256)
    parser.add_argument("--seed", type=int, default=EVALUATION_SEED)
    parser.add_argument("--max-steps", type=int, default=None,
                        help="LL steps per episode (default: the run's own)")
    parser.add_argument("--out", type=Path, default=None,
                        help="PNG path (default: <run>/evaluation-<iteration>.png)")
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error("--episodes must be at least 1")
    if args.max_steps is not None and args.max_steps < 1:
        parser.error("--max-steps must be at least 1")
    return args


def main(argv=None) -> None:
    args = parse_args(argv)
    compile_cache.enable()
    try:
        evaluation = Evaluation(args.checkpoint).on(max_steps=args.max_steps)
    except ValueError as error:
        sys.exit(f"pixels2legs.evaluate: error: {error}")
    episodes = evaluation.run(args.episodes, args.seed)
    result = {"checkpoint": str(args.checkpoint), "iteration": evaluation.iteration,
              **summarize(evaluation.config.task, episodes)}
    out = args.out or evaluation.run_dir / f"evaluation-{evaluation.iteration}.png"
    draw_paths(evaluation, episodes, out)
    out.with_suffix(".json").write_text(json.dumps(result, indent=2) + "\n")
    width = max(map(len, result))
    for name, value in result.items():
        text = f"{value:.4g}" if isinstance(value, float) and not math.isnan(value) else value
        print(f"{name:<{width}}  {text}")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
