"""``python -m pixels2legs.evaluate CHECKPOINT --episodes 256``: a trained policy on fresh worlds.

CHECKPOINT is a run directory (its latest checkpoint), ``RUN_DIR/checkpoints/<iteration>``, or
the name of a policy shipped with the package (``python -m pixels2legs.evaluate cliff``).
Runs the unperturbed policy for ``--episodes`` episodes (of the run's length, or ``--max-steps``)
on worlds drawn from ``--seed`` (not the training worlds; maze tasks: among ``--pillars``),
prints mean and std return, success rate (the goal reached, or for cliff and maze the whole
episode survived), fall, off-cliff and collision rates, writes them as JSON and draws a top view
of the first episodes' paths with a dot at every HL decision.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from pixels2legs.learn import compile_cache
from pixels2legs.plots import worlds
from pixels2legs.learn.evaluation import Evaluation, EVALUATION_SEED, summarize


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m pixels2legs.evaluate", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("checkpoint", help="run directory, RUN_DIR/checkpoints/<iteration>, or "
                                           "a shipped policy's name")
    parser.add_argument("--episodes", type=int, default=256)
    parser.add_argument("--seed", type=int, default=EVALUATION_SEED,
                        help=f"the worlds' seed (default {EVALUATION_SEED}, far from training's)")
    parser.add_argument("--max-steps", type=int, default=None,
                        help="LL steps per episode (default: the run's own)")
    parser.add_argument("--pillars", type=int, default=None, metavar="N",
                        help="maze tasks: among N pillars (default: the run's own)")
    parser.add_argument("--out", type=Path, default=None,
                        help="PNG path (default: <run>/evaluation-<iteration>.png; with "
                             "--pillars N or --seed S, evaluation-<iteration>-pillarsN-seedS.png)")
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error("--episodes must be at least 1")
    if args.max_steps is not None and args.max_steps < 1:
        parser.error("--max-steps must be at least 1")
    return args


def suffix(args: argparse.Namespace) -> str:
    """What sets an evaluation's default file name apart from the run's own, which it sits beside:
    other pillars or other worlds."""
    among = "" if args.pillars is None else f"-pillars{args.pillars}"
    return among + ("" if args.seed == EVALUATION_SEED else f"-seed{args.seed}")


def main(argv=None) -> None:
    args = parse_args(argv)
    compile_cache.enable()
    try:
        evaluation = Evaluation(args.checkpoint).on(max_steps=args.max_steps,
                                                    pillars=args.pillars)
    except ValueError as error:
        sys.exit(f"pixels2legs.evaluate: error: {error}")
    episodes = evaluation.run(args.episodes, args.seed)
    result = {"checkpoint": str(args.checkpoint), "iteration": evaluation.iteration,
              "world_seed": args.seed, **summarize(evaluation.config.task, episodes)}
    if evaluation.config.pillars is not None:
        result["pillars"] = evaluation.config.pillars
    out = args.out or evaluation.run_dir / f"evaluation-{evaluation.iteration}{suffix(args)}.png"
    worlds.draw_paths(evaluation, episodes, out)
    out.with_suffix(".json").write_text(json.dumps(result, indent=2) + "\n")
    width = max(map(len, result))
    for name, value in result.items():
        text = f"{value:.4g}" if isinstance(value, float) and not math.isnan(value) else value
        print(f"{name:<{width}}  {text}")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
