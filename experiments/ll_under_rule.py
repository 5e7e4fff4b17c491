"""Does the LL learn to follow a steering rule among the pillars? ARS trains only the LL of a
goal-finding checkpoint while the gap rule (``oracle_hl.py --rule gap``, from the depth image
and the goal's bearing, or ``--view map``) steers it; every ``--eval-every`` iterations the rule
and the trained LL are scored on fresh evaluation worlds.

    python experiments/ll_under_rule.py RUN/checkpoints/N --out experiments/work/runs/ll-gap \\
        --iterations 40 --directions 32 --top 16

The rule is the HL here, not a learned one: this asks whether the LL, not the HL, stops goal
finding (a bound, not a solution). ``--out`` is a run directory like any other (checkpoints,
``config.json``), so its LL loads with ``train --ll-from`` under a learned HL; ``--resume``
goes on from its last checkpoint. Prints one JSON line per scoring.
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import json
from pathlib import Path

import jax
import jax.numpy as jnp

from pixels2legs.learn import ars, checkpoints
from pixels2legs.learn.evaluation import EVALUATION_SEED, Evaluation, summarize
from pixels2legs.learn.trainer import Trainer

import oracle_hl


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint", help="a goal checkpoint trained with --task-frame robot")
    parser.add_argument("--out", required=True, help="the run directory to write")
    parser.add_argument("--resume", action="store_true", help="go on from --out's last checkpoint")
    parser.add_argument("--iterations", type=int, default=40)
    parser.add_argument("--directions", type=int, default=32)
    parser.add_argument("--top", type=int, default=16)
    parser.add_argument("--step-size", type=float, default=0.02)
    parser.add_argument("--noise", type=float, default=0.02)
    parser.add_argument("--pillars", type=int, default=40)
    parser.add_argument("--gain", type=float, default=2.0, help="the rule's turn per radian")
    parser.add_argument("--reach", type=float, default=1.5)
    parser.add_argument("--width", type=float, default=0.4)
    parser.add_argument("--view", choices=oracle_hl.VIEWS, default="camera")
    parser.add_argument("--eval-every", type=int, default=10)
    parser.add_argument("--eval-episodes", type=int, default=32)
    return parser.parse_args(argv)


def training_base(args) -> Evaluation:
    """The checkpoint on goal finding among ``--pillars``, with a fresh trainer of the training
    population (a private one: ``oracle_hl.with_hl`` copies it to replace its HL)."""
    base = Evaluation(args.checkpoint).on("goal", pillars=args.pillars)
    population = ars.ARSConfig(directions=args.directions, top=args.top, episodes=1,
                               step_size=args.step_size, noise=args.noise)
    # its record: both levels' noise at the one nu, the loaded LL (if any) trained on
    config = dataclasses.replace(base.config, ars=population, ll_noise_scale=1.0,
                                 finetune_ll=base.config.ll_from is not None)
    trained = copy.copy(base)
    trained.config, trained.trainer = config, Trainer(config)
    return trained


def first_state(trainer: Trainer, checkpoint: str, resume_from: Path | None = None):
    """``checkpoint``'s ARS state with only the LL trainable (at full noise), from iteration 0
    on whole episodes; or, with ``resume_from``, that run directory's last state as it is."""
    if resume_from is not None:
        tree = checkpoints.restore(resume_from)
    else:
        tree = checkpoints.restore(*checkpoints.run_dir_of(checkpoint))
    state = checkpoints.state_from_tree(tree, trainer.ravel, trainer.config.max_steps,
                                        trainer.strategy)
    if resume_from is not None:
        return state
    params = trainer.unravel(state.theta)
    return state.replace(trainable=trainer.per_level(params, 0.0, 1.0) > 0,
                         noise_scale=jnp.ones_like(state.theta),
                         iteration=jnp.int32(0), horizon=jnp.int32(trainer.config.max_steps))


def score(driven: Evaluation, state: ars.ARSState, episodes: int) -> dict:
    scored = copy.copy(driven)
    scored.params = driven.trainer.unravel(state.theta)
    scored.normalizer = ars.normalizer(state.obs)
    return summarize("goal", scored.run(episodes, EVALUATION_SEED))


def main(argv=None) -> None:
    args = parse_args(argv)
    driven, _ = oracle_hl.calibrated_gap(training_base(args), args.gain, args.reach, args.width,
                                         args.view)
    trainer = driven.trainer
    out = Path(args.out)
    if not args.resume:
        checkpoints.save_config_dict(out, trainer.config.to_dict())
    mgr = checkpoints.manager(out)
    state = first_state(trainer, args.checkpoint, out if args.resume else None)
    described = {"checkpoint": args.checkpoint, "view": args.view, "gain": args.gain,
                 "pillars": args.pillars, "directions": args.directions}
    if not args.resume:
        print(json.dumps({**described, "iteration": 0, **score(driven, state,
                                                                args.eval_episodes)}), flush=True)
    while int(state.iteration) < args.iterations:
        state, stats = trainer.iteration(state)
        stats = jax.device_get(stats)
        iteration = int(state.iteration)
        print(f"iteration {iteration}: mean return {float(stats.mean_return):.2f}", flush=True)
        if iteration % args.eval_every == 0 or iteration == args.iterations:
            checkpoints.save(mgr, state, trainer.unravel)
            print(json.dumps({**described, "iteration": iteration,
                              **score(driven, state, args.eval_episodes)}), flush=True)
    mgr.wait_until_finished()


if __name__ == "__main__":
    main()
