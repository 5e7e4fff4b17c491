"""How many goals can an LL reach at all? An upper bound for goal finding with a given LL.

    python experiments/goal_bound.py maze --episodes 32

The LL of ``CHECKPOINT`` (a maze or goal checkpoint, or a shipped policy: ``maze`` holds the
shipped cliff LL) is first held at every command of an 11 x 11 grid for 2 s from standing: its
fastest straight walk (``straight_speed`` over the whole 2 s, the start from standing included;
``steady_straight_speed`` over the second second) and fastest turns. Then the free-space rule
(``hl_rule.Rule``, calibrated on that LL) drives it with a strong turn towards the goal in the
goal-finding arena without pillars, and with the usual rule among the pillars. Without pillars
nothing but the LL's speed, turning and balance stops it: its success there bounds what any HL
can reach with that LL. ``--episodes 0`` measures the grid alone, of any task's checkpoint.
``--scales`` asks whether the LL turns faster when its weights on the command grow (as a larger
command would make it); ``--gains`` and ``--goal-gains`` run the rule among the pillars at each
pair of its turn towards free space and towards the goal.
Prints one JSON line per measurement.
"""

from __future__ import annotations

import argparse
import dataclasses
import json

import jax.numpy as jnp
import numpy as np

import map_oracle
import oracle_hl
from pixels2legs.envs import maze
from pixels2legs.learn import hl_rule
from pixels2legs.learn.evaluation import EVALUATION_SEED, Evaluation, summarize

PILLARS = maze.MazeConfig().num_pillars  # the goal-finding arena's own


def grid_summary(evaluation: Evaluation, scale: float = 1.0) -> dict:
    """The LL's fastest straight walk and its fastest turns over a grid of held commands, its
    weights on the command multiplied by ``scale`` (a wider command range)."""
    hierarchy = evaluation.trainer.hierarchy
    kernel = jnp.asarray(evaluation.params["low"]["kernel"])
    command_rows = kernel.at[:hierarchy.policy.command_dim]
    params = {**evaluation.params, "low": {"kernel": command_rows.multiply(scale)}}
    held = hl_rule.calibration_walks(hierarchy, params, evaluation.normalizer)
    turn, forward, upright, straight = hl_rule.outcomes(held)
    seconds = hl_rule.CALIBRATION_SECONDS
    return {"command_scale": scale, "commands": len(held.commands),
            "upright": int(upright.sum()),
            "straight_speed": float(forward[straight].max()) / seconds if straight.any() else 0.0,
            "steady_straight_speed": steady_straight_speed(map_oracle.moves_of(held)),
            "left_turn_rate": float(turn[upright].max()) / seconds,
            "right_turn_rate": float(turn[upright].min()) / seconds}


def steady_straight_speed(moves: map_oracle.Moves) -> float:
    """The fastest walk ahead (m/s) over the holds' second half among the moves that turn less
    than a straight walk may (``hl_rule.STRAIGHT_TURN`` over the whole hold); 0 if none."""
    straight = np.abs(moves.turn) < hl_rule.STRAIGHT_TURN / hl_rule.CALIBRATION_SECONDS
    return float(moves.ahead[straight].max()) if straight.any() else 0.0


def rule_on(evaluation: Evaluation, pillars: int, rule: hl_rule.Rule, episodes: int) -> dict:
    driven = oracle_hl.with_oracle(evaluation.on("goal", pillars=pillars), rule)
    return {"task": "goal", "pillars": pillars, "gain": rule.gain, "goal_gain": rule.goal_gain,
            **summarize("goal", driven.run(episodes, EVALUATION_SEED))}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint", nargs="?", default="maze",
                        help="a maze or goal checkpoint, or a shipped policy (default: maze)")
    parser.add_argument("--episodes", type=int, default=32,
                        help="episodes of each rule setting; 0: the LL's grid alone")
    parser.add_argument("--goal-gain", type=float, default=3.0,
                        help="the rule's turn towards the goal without pillars")
    parser.add_argument("--scales", type=float, nargs="+", default=[1.0],
                        help="also measure the grid with the LL's command weights scaled")
    parser.add_argument("--gains", type=float, nargs="+", default=[hl_rule.Rule.gain],
                        help="among the pillars: the rule's turn towards free space")
    parser.add_argument("--goal-gains", type=float, nargs="+", default=[1.0],
                        help="among the pillars: the rule's turn towards the goal")
    args = parser.parse_args(argv)
    if args.episodes < 0:
        parser.error(f"--episodes {args.episodes} must be 0 (the grid alone) or more")
    evaluation = Evaluation(args.checkpoint)
    for scale in args.scales:
        print(json.dumps({"checkpoint": args.checkpoint, **grid_summary(evaluation, scale)}),
              flush=True)
    if args.episodes == 0:
        return
    evaluation = evaluation.on("goal", pillars=PILLARS)
    rule = hl_rule.calibrate(evaluation.trainer.hierarchy, evaluation.params,
                             evaluation.normalizer)
    settings = [(0, 0.0, args.goal_gain)] + [(PILLARS, gain, goal_gain) for gain in args.gains
                                             for goal_gain in args.goal_gains]
    for pillars, gain, goal_gain in settings:
        rule = dataclasses.replace(rule, gain=gain, goal_gain=goal_gain)
        print(json.dumps(rule_on(evaluation, pillars, rule, args.episodes)), flush=True)


if __name__ == "__main__":
    main()
