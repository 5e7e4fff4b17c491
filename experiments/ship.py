"""Ship a trained policy inside the package: score a run's checkpoint on fresh worlds, then write
it as ``src/pixels2legs/policies/<name>.npz`` and ``.json`` with its record (``pretrained``).

    python experiments/ship.py RUN_DIR[/checkpoints/N] --name cliff --command "python -m ..."
        [--episodes 256]

The record holds the command that trained it (``--command``; default: the run's own
``command.txt`` or ``python -m pixels2legs.train --config RUN/config.json``), the card and
library versions of its training (the run's ``summary.json``), its iterations and training
minutes (the sum of ``progress.csv``'s iteration seconds, compilations apart; a ``--hl-start
free-space`` run adds its ``hl_start.json``, the clone's seconds among them) and the
evaluation of this call on ``--episodes`` fresh worlds (``EVALUATION_SEED``), with the card and
date it ran on. A run begun ``--init-from`` another run's checkpoint adds that run's record
(``began_from``, read where the path points from here) and the whole chain's iterations and
minutes. It refuses a policy that does not meet its task's threshold unless ``--force``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from common import COMMAND_FILE, THRESHOLDS, init_source, machine

from pixels2legs.learn import checkpoints, compile_cache, pretrained, progress, runs
from pixels2legs.learn.evaluation import EVALUATION_SEED, Evaluation, summarize


def training_record(run_dir: Path, iteration: int, command: str | None) -> dict:
    """How the run was trained: command, card (its latest call's) and cards (every call's),
    versions, iterations and minutes."""
    rows = [r for r in progress.read_rows(run_dir / progress.CSV_FILE)
            if int(r["iteration"]) <= iteration]
    summary = progress.read_summary(run_dir)
    own = run_dir / COMMAND_FILE
    default = (own.read_text().strip() if own.is_file() else
               f"python -m pixels2legs.train --config {run_dir / checkpoints.CONFIG_FILE}")
    record = {"command": command or default, "card": summary.get("device"),
              "cards": progress.cards_of(summary), "versions": summary.get("versions"),
              "iterations": iteration,
              "training_minutes": round(sum(float(r["seconds"]) for r in rows) / 60.0, 2)}
    hl_start = run_dir / runs.HL_START_FILE
    if hl_start.is_file():  # --hl-start free-space: the clone's seconds are not an iteration's
        record["hl_start"] = json.loads(hl_start.read_text())
    began = init_source(run_dir)
    if began is not None:
        record.update(began_from(run_dir, began, record))
    return record


def began_from(run_dir: Path, began: tuple[str, Path, int | None], record: dict) -> dict:
    """A run begun ``--init-from`` another run's checkpoint (``init_source``): that run's
    training record, and the iterations and minutes of the whole chain (each stage on its own
    card)."""
    source, source_dir, iteration = began
    if not source_dir.is_dir():
        raise checkpoints.CheckpointError(
            f"{run_dir} began --init-from {source}, which is not here; ship from the folder "
            "that path starts from (the repository root)")
    if iteration is None:
        iteration = int(checkpoints.restore(source_dir)["iteration"])
    before = {"checkpoint": str(source), **training_record(source_dir, iteration, None)}
    return {"began_from": before,
            "total_iterations": record["iterations"] + before.get("total_iterations",
                                                                  before["iterations"]),
            "total_training_minutes": round(record["training_minutes"] + before.get(
                "total_training_minutes", before["training_minutes"]), 2)}


def scored(checkpoint: str) -> Evaluation:
    """The policy as ``evaluate`` scores it: on its task's scoring config (goal finding on the
    paper's reward, whatever reward it trained on)."""
    return Evaluation(checkpoint).on()


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("checkpoint", help="run directory or RUN_DIR/checkpoints/<iteration>")
    p.add_argument("--name", required=True, help="the shipped policy's name, e.g. cliff")
    p.add_argument("--command", default=None, help="the command that trained it")
    p.add_argument("--episodes", type=int, default=256)
    p.add_argument("--force", action="store_true", help="ship it below its task's threshold")
    args = p.parse_args(argv)
    compile_cache.enable()
    try:
        evaluation = scored(args.checkpoint)
        trained = training_record(evaluation.run_dir, evaluation.iteration, args.command)
    except ValueError as error:
        sys.exit(f"ship: error: {error}")
    task = evaluation.config.task
    result = summarize(task, evaluation.run(args.episodes, EVALUATION_SEED))
    key, goal = THRESHOLDS[task]
    print(f"{task}: {key} {result[key]:.3f} on {args.episodes} fresh worlds (threshold {goal})")
    if result[key] < goal and not args.force:
        sys.exit(f"ship: {args.checkpoint} is below the {task} threshold ({key} {result[key]:.3f} "
                 f"< {goal}); train it longer, or pass --force to ship it anyway")
    record = {**trained, "evaluation": {**result, "seed": EVALUATION_SEED, **machine()}}
    path = pretrained.export(args.checkpoint, args.name, record)
    print(f"shipped {args.name}: {path}")


if __name__ == "__main__":
    main()
