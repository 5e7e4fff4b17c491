"""Can the maze be walked with a given LL? A hand-written HL answers it: it steers towards the
side of the depth image with more free space, and the checkpoint's LL walks.

    python experiments/oracle_hl.py RUN/checkpoints/N --gain 4 --episodes 32
    python experiments/oracle_hl.py RUN/checkpoints/N --task goal --goal-gain 1

The rule is ``pixels2legs.learn.hl_rule.Rule`` with its straight command ``(forward, straight)``
and its left turn along the latent's second axis: ``(forward, clip(straight + clip(gain * (left
- right) + goal_gain * sin(bearing))))``, held for 50 LL steps; free space on a side is the mean
depth of that half's upper rows, and the bearing is the goal's (the origin's in maze traversal)
from the robot's heading, read from the raw task input (either frame). (Runs before
2026-12-20 clipped ``straight + gain * (left - right)`` first, then added the goal term.)
A high return means the design (LL, camera, HL rate, footprint) allows avoidance and ARS has
not found it; a low one means the design stops it. Prints the mean return and how episodes end.
"""

from __future__ import annotations

import argparse
import copy
import json

import jax.numpy as jnp

from pixels2legs.learn import hl_rule, policy
from pixels2legs.learn.evaluation import EVALUATION_SEED, Evaluation, summarize


def bearing_sin(task_obs, frame: str = "world"):
    """sin of the target's bearing from the robot's heading, from the task input: in the world
    frame (robot minus target, cos yaw, sin yaw), or in the robot frame, which holds it."""
    if frame == "robot":
        return task_obs[3]
    offset = -task_obs[:2]
    return (task_obs[2] * offset[1] - task_obs[3] * offset[0]) / (
        jnp.linalg.norm(offset) + 1e-6)


def with_hl(evaluation: Evaluation, command_of, duration: float = -1.0) -> Evaluation:
    """A copy of ``evaluation`` whose HL gives ``command_of(walker)`` for ``duration`` (the HL's
    output in [-1, 1]; -1, the default, the shortest). Its trainer and hierarchy are copies with
    their own compiled episodes: trainers are shared by shape within a process, and a compiled
    program would keep the HL it was traced with."""
    def think(params, norm, walker):
        return policy.HighOutput(command_of(walker), jnp.float32(duration))

    hierarchy = copy.copy(evaluation.trainer.hierarchy)
    hierarchy.think = think
    trainer = copy.copy(evaluation.trainer)
    trainer.hierarchy = hierarchy
    trainer.episodes = trainer.jit(hierarchy.run, static_argnums=3)
    driven = copy.copy(evaluation)
    driven.trainer = trainer
    return driven


def with_oracle(evaluation: Evaluation, rule: hl_rule.Rule):
    """``evaluation`` whose HL is ``rule`` (shortest duration)."""
    task, frame = evaluation.trainer.hierarchy.task, evaluation.config.task_frame
    return with_hl(evaluation, lambda walker: rule.command(
        task.depth(walker.env), bearing_sin(walker.env.task_obs, frame)))


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint", help="a maze or goal checkpoint with a 2-D latent")
    parser.add_argument("--gain", type=float, default=4.0)
    parser.add_argument("--straight", type=float, default=0.4,
                        help="the turn command that walks straight")
    parser.add_argument("--forward", type=float, default=0.0)
    parser.add_argument("--goal-gain", type=float, default=0.0,
                        help="turn towards the goal (maze: the origin; negative turns away)")
    parser.add_argument("--task", default=None, help="run on this task (default: its own)")
    parser.add_argument("--episodes", type=int, default=32)
    args = parser.parse_args(argv)
    evaluation = Evaluation(args.checkpoint).on(args.task)
    rule = hl_rule.Rule(straight=(args.forward, args.straight), left_turn=(0.0, 1.0),
                        gain=args.gain, goal_gain=args.goal_gain)
    evaluation = with_oracle(evaluation, rule)
    episodes = evaluation.run(args.episodes, EVALUATION_SEED)
    print(json.dumps({"task": evaluation.config.task, "gain": args.gain,
                      "goal_gain": args.goal_gain, "straight": args.straight,
                      "forward": args.forward,
                      **summarize(evaluation.config.task, episodes)}))


if __name__ == "__main__":
    main()
