"""Does a trained HL use its memory (``--hl-memory``)? The checkpoint scored on the same fresh
worlds twice: as trained, and with its memory matrix U set to zero, which leaves every other
weight as it is and makes the HL read no memory. Prints one JSON line for each.

    python experiments/memory_ablation.py CHECKPOINT [--episodes 256] [--seed S]

The worlds are ``evaluate``'s (``--seed``, default its own). A gap larger than the worlds'
noise (about 3 points of success for 256 goals) says the HL relies on what it remembers.
"""

from __future__ import annotations

import argparse
import json
import sys

import jax.numpy as jnp

from pixels2legs.learn import policy
from pixels2legs.learn.evaluation import EVALUATION_SEED, Evaluation, summarize


def without_memory(params: dict) -> dict:
    """``params`` with the HL's memory matrix U at zero."""
    memory = params["high"]["ConvFeatures_0"]["memory"]
    zero = {"high": {"ConvFeatures_0": {"memory": {"kernel": jnp.zeros_like(memory["kernel"])}}}}
    return policy.with_memory_of(params, zero)


def ablate(checkpoint: str, episodes: int, seed: int) -> list[dict]:
    """The checkpoint's evaluation as trained and with U = 0, on the same worlds (scored as
    ``evaluate`` scores: goal finding on the paper's reward)."""
    evaluation = Evaluation(checkpoint).on()
    if not evaluation.trainer.policy.config.hl_memory:
        raise ValueError(f"{checkpoint} has no HL memory to take away (it trained without "
                         "--hl-memory); give a run that has one")
    results = []
    for name, params in (("trained", evaluation.params),
                         ("U = 0", without_memory(evaluation.params))):
        evaluation.params = params
        results.append({"memory": name, "world_seed": seed,
                        **summarize(evaluation.config.task, evaluation.run(episodes, seed))})
    return results


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("checkpoint", help="a run or one of its checkpoints, trained --hl-memory")
    p.add_argument("--episodes", type=int, default=256)
    p.add_argument("--seed", type=int, default=EVALUATION_SEED)
    args = p.parse_args(argv)
    try:
        results = ablate(args.checkpoint, args.episodes, args.seed)
    except ValueError as error:
        sys.exit(f"memory_ablation.py: error: {error}")
    for result in results:
        print(json.dumps(result))


if __name__ == "__main__":
    main()
