"""Does an LL go where the map planner expects, once its command changes?

    python experiments/switch_error.py CHECKPOINT [--pairs 256] [--warm 1.0] [--horizon 0.6]

``map_oracle.py --plan`` predicts each move's end from the LL's steady walk under that command
held (``map_oracle.steady_moves``), and re-plans every 0.1 s. This walks the LL from standing
under a random upright command A for ``--warm`` s, then under a random upright command B for
``--horizon`` s, on flat ground, and compares where B took it (in the frame at the switch) with
the planner's prediction for B. The same pairs with A = B are the control: a steady walk. Prints
one JSON line: the median and 90th percentile of the position error (m) and heading error (rad),
switched and steady, the median predicted distance for scale, and the share that stayed upright.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

import map_oracle
from pixels2legs.learn import hl_rule, walks
from pixels2legs.learn.evaluation import Evaluation


def schedules_of(moves: map_oracle.Moves, first, then, warm_steps: int, steps: int):
    """(K, warm_steps + steps, latent_dim): command ``first`` then ``then`` (indices)."""
    commands = np.asarray(moves.commands, np.float32)
    return np.concatenate([np.repeat(commands[first][:, None], warm_steps, 1),
                           np.repeat(commands[then][:, None], steps, 1)], 1)


def errors(walked: walks.LatentWalks, moves: map_oracle.Moves, then, warm_steps: int,
           horizon: float):
    """(position error (K,), heading error (K,), predicted distance (K,), upright (K,))."""
    yaw0 = walked.yaw[:, warm_steps]
    step = walked.xy[:, -1] - walked.xy[:, warm_steps]
    actual = walks.in_start_frame(step[:, None], yaw0)[:, 0]
    turned = np.angle(np.exp(1j * (walked.yaw[:, -1] - yaw0)))
    picked = map_oracle.Moves(moves.commands[then], moves.turn[then], moves.ahead[then],
                              moves.left[then])
    end, end_yaw = map_oracle.move_ends(np.zeros(2), 0.0, picked, horizon)
    end, end_yaw = np.asarray(end), np.asarray(end_yaw)
    upright = walked.height.min(axis=1) > hl_rule.UPRIGHT_HEIGHT
    return (np.linalg.norm(actual - end, axis=1), np.abs(np.angle(np.exp(1j * (turned - end_yaw)))),
            np.linalg.norm(end, axis=1), upright)


def measure(evaluation: Evaluation, pairs: int, warm: float, horizon: float, seed: int) -> dict:
    moves = map_oracle.steady_moves(evaluation)
    hierarchy = evaluation.trainer.hierarchy
    warm_steps, steps = round(warm / hierarchy.dt), round(horizon / hierarchy.dt)
    rng = np.random.default_rng(seed)
    first, then = rng.integers(len(moves.commands), size=(2, pairs))
    row = {"moves": int(len(moves.commands)), "pairs": pairs, "warm_s": warm, "horizon_s": horizon}
    for name, start in (("switched", first), ("steady", then)):
        walked = walks.follow_schedules(hierarchy, evaluation.params, evaluation.normalizer,
                                        schedules_of(moves, start, then, warm_steps, steps))
        position, heading, predicted, upright = errors(walked, moves, then, warm_steps, horizon)
        row[name] = {"position_m": _quantiles(position[upright]),
                     "heading_rad": _quantiles(heading[upright]),
                     "predicted_m": float(np.median(predicted)),
                     "upright": float(upright.mean())}
    return row


def _quantiles(values: np.ndarray) -> dict:
    if not len(values):
        return {"median": None, "p90": None}
    return {"median": float(np.median(values)), "p90": float(np.quantile(values, 0.9))}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint", nargs="?", default="maze",
                        help="a maze or goal checkpoint, or a shipped policy (default: maze)")
    parser.add_argument("--pairs", type=int, default=256)
    parser.add_argument("--warm", type=float, default=1.0, help="s under command A")
    parser.add_argument("--horizon", type=float, default=0.6, help="s under command B")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    if args.pairs < 1 or args.warm <= 0 or args.horizon <= 0:
        parser.error("--pairs, --warm and --horizon must be positive")
    evaluation = Evaluation(args.checkpoint).on("goal")
    print(json.dumps({"checkpoint": args.checkpoint,
                      **measure(evaluation, args.pairs, args.warm, args.horizon, args.seed)}),
          flush=True)


if __name__ == "__main__":
    main()
