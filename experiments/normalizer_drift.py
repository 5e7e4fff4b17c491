"""How much of a fine-tuned run's change is its observation statistics, not its weights.

A policy's inputs are normalized by running statistics that keep updating in training. A run
that fine-tunes a loaded LL on a new task moves the LL's statistics to the new task's
observations. This scores a checkpoint with its own statistics and with those of another
checkpoint (for example the run's start), on the same fresh worlds.

    python experiments/normalizer_drift.py RUN/checkpoints/15 --stats-from START/checkpoints/0
"""

from __future__ import annotations

import argparse
import copy
import json
from pathlib import Path

import numpy as np

from pixels2legs.learn import ars, compile_cache, evaluation, runs

RESULTS = Path(__file__).resolve().parent / "results" / "normalizer_drift"


def parse_args() -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("checkpoint", help="RUN/checkpoints/N: the policy whose weights are scored")
    p.add_argument("--stats-from", required=True, metavar="CHECKPOINT",
                   help="the checkpoint (or shipped policy) whose observation statistics "
                        "replace the policy's own")
    p.add_argument("--episodes", type=int, default=64, help="fresh worlds of each scoring")
    p.add_argument("--out", type=Path, default=RESULTS / "drift.jsonl",
                   help="JSON lines file the two scorings are added to")
    return p.parse_args()


def shift(own: ars.Normalizer, other: ars.Normalizer) -> dict:
    """How far the two normalizers are apart, per input: mean shift in the other's std, and
    the ratio of the stds (own over other)."""
    moved = np.abs(np.asarray(own.mean) - np.asarray(other.mean)) / np.asarray(other.std)
    ratio = np.asarray(own.std) / np.asarray(other.std)
    return {"largest_mean_shift": float(moved.max()), "least_std_ratio": float(ratio.min()),
            "largest_std_ratio": float(ratio.max())}


def main() -> None:
    args = parse_args()
    compile_cache.enable()
    own = evaluation.Evaluation(args.checkpoint)
    swapped = copy.copy(own)
    _, _, stats = runs.ll_source(args.stats_from)  # a checkpoint's or shipped policy's
    swapped.normalizer = ars.normalizer(stats)
    rows = []
    for label, policy in (("own statistics", own), ("statistics of --stats-from", swapped)):
        episodes = policy.run(args.episodes, evaluation.EVALUATION_SEED)
        row = {"checkpoint": args.checkpoint, "stats_from": args.stats_from, "scored": label,
               **evaluation.summarize(own.config.task, episodes)}
        print(f"{label}: return {row['mean_return']:.2f}, success {row['success_rate']:.0%}, "
              f"fell {row['fall_rate']:.0%}, collision {row['collision_rate']:.0%}", flush=True)
        rows.append(row)
    rows[0]["normalizer_shift"] = shift(own.normalizer, swapped.normalizer)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with args.out.open("a") as f:
        f.writelines(json.dumps(row) + "\n" for row in rows)
    print(json.dumps(rows[0]["normalizer_shift"]))


if __name__ == "__main__":
    main()
