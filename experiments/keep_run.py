"""Keep a run that is still training in the repository, so that a new checkout resumes it.

    python experiments/keep_run.py RUN_DIR DEST

``experiments/work/`` is not committed, and a new checkout starts without it. This copies a run
or a sweep (every member) into DEST, which is committed: each run's files and its latest
checkpoint only (about 90 kB for a goal policy), without TensorBoard logs. DEST's older
checkpoints go; its scorings (``evaluation-*.json``, written there on the CPU) stay where the
run has none of that name. ``experiments/gpu/resume.sh`` takes DEST as ``FROM`` and copies it
back into ``experiments/work/`` where the run is missing there.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from pixels2legs.learn import checkpoints

LEFT_OUT = ("tb", "*.png")  # TensorBoard logs and the pictures train redraws
SCORINGS = "evaluation-*.json"  # what evaluate wrote into the kept copy


def older_checkpoints(folder: str, names: list[str]) -> set[str]:
    """Inside a ``checkpoints/`` folder every iteration but the latest; elsewhere nothing."""
    if Path(folder).name != checkpoints.CHECKPOINT_DIR:
        return set()
    steps = sorted((int(n) for n in names if n.isdigit()), reverse=True)
    return {str(s) for s in steps[1:]}


def keep(run_dir: Path, dest: Path) -> list[Path]:
    """Copy RUN_DIR into DEST (replacing it) as described above; the checkpoints kept."""
    def ignore(folder, names):
        return older_checkpoints(folder, names) | shutil.ignore_patterns(*LEFT_OUT)(folder, names)

    staging = dest.with_name(dest.name + ".tmp")
    shutil.rmtree(staging, ignore_errors=True)
    shutil.copytree(run_dir, staging, ignore=ignore)
    for scoring in dest.rglob(SCORINGS):
        kept = staging / scoring.relative_to(dest)
        if not kept.exists():
            kept.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(scoring, kept)
    shutil.rmtree(dest, ignore_errors=True)
    staging.rename(dest)
    return sorted(dest.rglob(f"{checkpoints.CHECKPOINT_DIR}/*[0-9]"))


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("run_dir", type=Path, help="a run or sweep directory in experiments/work/")
    p.add_argument("dest", type=Path, help="its committed copy, e.g. experiments/results/X/run")
    args = p.parse_args(argv)
    if not any(args.run_dir.glob(f"**/{checkpoints.CONFIG_FILE}")):  # the run's own or members
        sys.exit(f"keep_run: error: {args.run_dir} holds no run (no {checkpoints.CONFIG_FILE}); "
                 "give a run or sweep directory")
    for kept in keep(args.run_dir, args.dest):
        print(f"kept {kept}")


if __name__ == "__main__":
    main()
