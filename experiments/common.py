"""What the experiment scripts share: where results go, seeds trained together as one sweep
(``python -m pixels2legs.sweep``), curves with their spread over seeds, and the record of the
card, date and command of every result.

Every script takes ``--small`` (a tiny config that runs on a CPU in minutes, to check the
script; its runs and results go to ``experiments/work/small/`` and mean nothing), ``--minutes``
(the cap of each training run: its iterations' wall-clock time, summed over the calls that
trained it, compilations apart) and ``--stop-after`` (end this call, to be run again, before its
wall clock passes that many minutes: for machines that hold a job for less than a whole run).
Run directories go to ``experiments/work/`` (not committed); the small CSV, JSON and PNG files
the report cites go to ``experiments/results/<name>/``. Scripts made with ``parser(...,
cpu_study=True)`` also take ``--cpu``: the short-episode config of the report's CPU studies
(``CPU_STUDY``, no time cap), its runs in ``experiments/work/cpu/`` and its results in
``experiments/results/<name>/cpu-1000/``.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import datetime
import json
import shlex
import shutil
import sys
import time
from pathlib import Path

import jax
import matplotlib

from pixels2legs import formatting
from pixels2legs.apps import sweep
from pixels2legs.learn import (checkpoints, compile_cache, figures, members, pretrained,
                                progress)
from pixels2legs.learn.trainer import TrainConfig

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = Path(__file__).resolve().parent
REPO = ROOT.parent
SEEDS = ("0", "1", "2")
# The experiments' population: the solving config's (the `cliff` preset: 32 directions, top 16,
# one episode each), which brought the cliff's three seeds past its threshold in 233 iterations
# (12.9 minutes on an H200, three seeds in one program); each setting's options come after it.
BUDGET = ["--config", "cliff"]
SMALL_POPULATION = ["--directions", "2", "--top", "1", "--episodes", "1", "--max-steps", "100"]
SMALL = [*SMALL_POPULATION, "--iterations", "2", "--checkpoint-every", "1"]
# The CPU studies: 32 directions (top 16), one episode of 1000 LL steps (2 s) each, 40 iterations,
# scored on 32 fresh worlds.
CPU_STUDY = ["--directions", "32", "--top", "16", "--episodes", "1", "--max-steps", "1000",
             "--iterations", "40"]
PROFILE_CONFIGS = {"small": SMALL, "cpu": CPU_STUDY}
EVAL_EPISODES = {"small": "4", "cpu": "32", "": "256"}
COMMAND_FILE = "command.txt"  # in each sweep directory: the command that began it
# each task's bar for "solved", scored on 256 fresh worlds: (the evaluation's key, its least value)
THRESHOLDS = {"cliff": ("mean_return", 8.0), "maze": ("mean_return", 5.0),
              "goal": ("success_rate", 0.6)}
HIERARCHICAL = "hierarchical (hrl)"  # hrl_vs_flat's label of the hierarchical policy


# what a sweep spends before its --minutes clock starts: loading, restoring and compiling (13.6
# to 42.6 s of compiling for the figures' 12-member programs on an H200, 2026-12-24)
SWEEP_START_MINUTES = 1.0
# each training run's cap: (minutes, iterations) of the figures' scripts (those with a CPU
# study), which train the solving config's population, and of the others
FIGURE_CAP, OTHER_CAP = (15.0, 240), (10.0, 200)


def parser(description: str, cpu_study: bool = False) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=description)
    minutes, iterations = FIGURE_CAP if cpu_study else OTHER_CAP
    size = p.add_mutually_exclusive_group()
    size.add_argument("--small", action="store_true",
                      help="a tiny CPU config that checks the script")
    if cpu_study:
        size.add_argument("--cpu", action="store_true",
                          help="the short-episode CPU study: 32 directions, 2 s episodes, "
                               "40 iterations, 32 evaluation worlds, no time cap")
    p.add_argument("--minutes", type=float, default=minutes, help="cap of each training run")
    p.add_argument("--iterations", type=int, default=iterations,
                   help="iterations of each run, at most")
    p.add_argument("--stop-after", type=float, default=None, metavar="MINUTES",
                   help="end this call before its wall clock passes MINUTES; run it again to "
                        "continue")
    return p


class Experiment:
    """One figure's runs and results: ``work`` holds run directories, ``results`` the files."""

    def __init__(self, name: str, args: argparse.Namespace):
        compile_cache.enable()
        self.name, self.args = name, args
        self.profile = "small" if args.small else "cpu" if getattr(args, "cpu", False) else ""
        self.work = ROOT / "work" / self.profile / name
        # --small checks a script; its numbers stay out of the committed results
        self.results = {"small": self.work / "results", "cpu": ROOT / "results" / name / "cpu-1000",
                        "": ROOT / "results" / name}[self.profile]
        self.results.mkdir(parents=True, exist_ok=True)
        self.commands: list[str] = []
        self.commands_of: dict[str, list[str]] = {}  # an entry's own commands (see entry)
        self.began = time.perf_counter()

    def trained_run(self, task: str) -> Path | str:
        """The trained policy on ``task`` that the analysis scripts use: the package's shipped
        policy of that task where there is one (its name), else the run of ``solve.py``; with
        ``--small`` always that run, with ``--cpu`` the best seed of ``hrl_vs_flat.py --cpu``."""
        if not self.profile and pretrained.is_shipped(task):
            return task
        if self.profile != "cpu":
            return self.work.parent / "solve" / task
        sweep_dir = self.work.parent / "hrl_vs_flat" / f"{task}-{slug(HIERARCHICAL)}"
        if not (sweep_dir / members.RESULTS_FILE).exists():
            sys.exit(f"{self.name}: no CPU-trained {task} policy in {sweep_dir}; run "
                     f"`python experiments/hrl_vs_flat.py --tasks {task} --cpu` first")
        best = max(evaluations(members_of(sweep_dir)), key=lambda r: float(r["mean_return"]))
        return sweep_dir / members.MEMBERS_DIR / best["member"]

    @property
    def config(self) -> list[str]:
        if self.profile:
            return PROFILE_CONFIGS[self.profile]
        return [*BUDGET, "--iterations", str(self.args.iterations)]

    def seeds(self, label: str, options: list[str], seeds=SEEDS) -> list[Path]:
        """Train ``seeds`` of one setting together (one sweep); their run directories."""
        out = self.work / label
        if self.finished(out):  # done in an earlier call
            self.commands.append(earlier_command(out))
            return members_of(out)
        argv = ["--seeds", *seeds, *self.config, *options, "--eval-episodes",
                EVAL_EPISODES[self.profile], "--out", str(out), "--quiet"]
        if (out / sweep.SWEEP_FILE).exists():  # begun in an earlier call
            self.commands.append(earlier_command(out))
            argv = ["--resume", str(out), "--quiet"]
            if not self.profile:  # on to this call's iterations, past any earlier scoring
                argv += ["--iterations", str(self.args.iterations)]
        else:
            shared = self.shared_members(argv)
            if shared:
                return shared
            out.mkdir(parents=True, exist_ok=True)
            # the whole run's cap: each call's --minutes below is what is left of it
            capped = argv if self.profile else [*argv, "--minutes", f"{self.args.minutes:g}"]
            (out / COMMAND_FILE).write_text(command_line("sweep", capped) + "\n")
        saved = checkpointed(out)  # a killed call may have logged iterations past its last
        left = self.args.minutes - trained_minutes(out, through=saved)
        call_left = self.call_minutes_left() - SWEEP_START_MINUTES
        if not self.profile:
            argv += ["--minutes", f"{max(min(left, call_left), 0.01):.2f}"]
        if call_left <= 0:
            self.stop_call(label)
        if not self.trained_to_cap(out, saved):  # (else trained, but killed before scoring)
            self.run_sweep(argv)
        if not self.finished(out):
            saved = checkpointed(out)
            if not self.trained_to_cap(out, saved):
                self.stop_call(label)  # this call's time ran out first
            self.run_sweep(["--resume", str(out), "--iterations", str(saved), "--quiet"])
        return members_of(out)

    def shared_members(self, argv: list[str]) -> list[Path]:
        """The run directories of the members that ``argv`` would train, where a finished
        sweep of this study (any figure's) trained them: the same config for every seed, the
        same cap and scoring. So a setting that two figures show trains once, even as the
        variant of another program (``hrl_vs_flat``'s maze HRL is ``ll_transfer``'s maze from
        scratch). [] where no sweep did."""
        if any(word.startswith("--variant") for word in argv):
            return []  # a program of variants: compare_members groups by its own labels
        try:
            configs = sweep.member_configs(argv)
        except ValueError:
            return []  # the sweep itself says what is wrong, in one line
        wanted = [comparable(config.to_dict()) for config in configs]
        for sweep_file in sorted(self.work.parent.glob(f"*/*/{sweep.SWEEP_FILE}")):
            sweep_dir = sweep_file.parent
            if not self.shareable(sweep_dir):
                continue
            found = {comparable(json.loads((d / "config.json").read_text())): d
                     for d in members_of(sweep_dir) if (d / "config.json").exists()}
            if all(w in found for w in wanted):
                runs = [found[w] for w in wanted]
                self.commands.append(f"{earlier_command(sweep_dir)} (its members "
                                     f"{', '.join(d.name for d in runs)})")
                return runs
        return []

    def shareable(self, sweep_dir: Path) -> bool:
        """Whether ``sweep_dir`` is a finished sweep, scored on as many worlds as this study's,
        whose command capped it as this call caps its own (a profile's: its iterations)."""
        record = json.loads((sweep_dir / sweep.SWEEP_FILE).read_text())
        if record.get("eval_episodes") != int(EVAL_EPISODES[self.profile]):
            return False
        if not self.profile and cap_of(sweep_dir) != (self.args.minutes, self.args.iterations):
            return False
        return self.finished(sweep_dir)

    def trained_to_cap(self, out: Path, through: int) -> bool:
        """Whether the sweep in ``out`` used up its minutes through iteration ``through`` (a
        profile's sweeps have no minutes' cap: they train to their iterations)."""
        return not self.profile and at_cap(out, self.args.minutes, through)

    def finished(self, out: Path) -> bool:
        """Whether the sweep in ``out`` is scored at this call's cap: its results are of an
        iteration at which ``--minutes`` or ``--iterations`` ran out. A capped sweep scored
        earlier, below the cap, trains on to it (its old results stand until it is scored)."""
        results = progress.read_rows(out / members.RESULTS_FILE)
        if not results:
            return False
        if self.profile:
            return True
        scored = min(int(r["iterations"]) for r in results)
        return scored >= self.args.iterations or self.trained_to_cap(out, scored)

    def call_minutes_left(self) -> float:
        if self.args.stop_after is None:
            return float("inf")
        return self.args.stop_after - (time.perf_counter() - self.began) / 60.0

    def stop_call(self, label: str) -> None:
        print(f"{self.name}: this call's --stop-after {self.args.stop_after} minutes are up "
              f"during {label}; the same command continues it", flush=True)
        raise SystemExit(0)

    def run_sweep(self, argv: list[str]) -> None:
        self.record("sweep", argv)
        sweep.main(argv)

    def record(self, module: str, argv: list[str]) -> None:
        """Note ``python -m pixels2legs.<module> argv`` in meta.json, paths from the repo root."""
        self.commands.append(command_line(module, argv))

    @contextlib.contextmanager
    def entry(self, key: str):
        """The commands run inside are ``key``'s own in ``meta.json`` (``finish_entries``)."""
        start = len(self.commands)
        yield
        self.commands_of[key] = self.commands[start:]

    def compare(self, file: str, settings: dict[str, list[str]], title: str,
                sweeps: str | None = None) -> dict:
        """Three seeds of every setting (label: sweep options), their curves in ``file``.png
        and .csv, and each setting's evaluation summary; its commands are ``file``'s entry.
        Sweep directories are named ``<sweeps>-<label>`` (``sweeps`` defaults to ``file``), so
        figures that give the same ``sweeps`` share the sweep of a setting they both show."""
        with self.entry(file):
            groups = {label: self.seeds(f"{sweeps or file}-{slug(label)}", options)
                      for label, options in settings.items()}
        self.curves(file, groups, title)
        for label, run_dirs in groups.items():
            write_evaluations(run_dirs, self.results, f"{file}-{slug(label)}-")
        return {label: summary(run_dirs) for label, run_dirs in groups.items()}

    def compare_members(self, file: str, options: list[str], variants: dict[str, list[str]],
                        title: str, alone: dict[str, list[str]] | None = None,
                        sweeps: str | None = None) -> dict:
        """Every setting of ``variants`` (label: train flags that leave the compiled program alone)
        as members of one sweep with ``options``, three seeds each, trained as one program
        (``sweep --variant``), and each of ``alone`` (label: options that change the program) as
        a sweep of its own, named as ``compare`` names it; curves and summaries as
        ``compare``'s, and the variants' evaluations as ``file``-results.csv and -untrained.csv."""
        argv = [*options, *(f"--variant={label}={shlex.join(flags)}"
                            for label, flags in variants.items())]
        with self.entry(file):
            run_dirs = self.seeds(file, argv)
            solo = {label: self.seeds(f"{sweeps or file}-{slug(label)}", opts)
                    for label, opts in (alone or {}).items()}
        sweep_dir = run_dirs[0].parent.parent
        rows = progress.read_rows(sweep_dir / members.RESULTS_FILE)
        groups = {label: [sweep_dir / members.MEMBERS_DIR / r["member"] for r in rows
                          if r["variant"] == label] for label in variants}
        self.curves(file, {**solo, **groups}, title)
        for table in (members.RESULTS_FILE, members.UNTRAINED_FILE):
            shutil.copy(sweep_dir / table, self.results / f"{file}-{table}")
        for label, dirs in solo.items():
            write_evaluations(dirs, self.results, f"{file}-{slug(label)}-")
        return {label: summary(dirs) for label, dirs in {**solo, **groups}.items()}

    def curves(self, file: str, groups: dict[str, list[Path]], title: str,
               x: str = "episodes") -> None:
        """``file``.png (mean and min-max band over seeds) and ``file``.csv (every run's rows)."""
        fig, axis = plt.subplots(figsize=(7, 4.2), constrained_layout=True)
        for label, run_dirs in groups.items():
            figures.seed_band(axis, run_dirs, label, x=x)
        axis.set_title(title)
        axis.legend(fontsize=8)
        fig.savefig(self.results / f"{file}.png", dpi=90)
        plt.close(fig)
        with (self.results / f"{file}.csv").open("w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["setting", "seed", "iteration", "episodes", "env_steps",
                             "mean_return", "max_return", "mean_length"])
            for label, run_dirs in groups.items():
                for run_dir in run_dirs:
                    write_run_rows(writer, label, run_dir)

    def table(self, name: str, rows: list[dict]) -> None:
        """``name``.csv and ``name``.md of ``rows`` (dicts with the same keys)."""
        progress.write_rows(self.results / f"{name}.csv", rows, list(rows[0]))
        table = formatting.markdown_table(list(rows[0]), [list(r.values()) for r in rows])
        (self.results / f"{name}.md").write_text(table + "\n")

    def add_tables(self, tables: dict[str, list[dict]], **shared) -> None:
        """Write each of ``tables`` (name: rows) and finish ``meta.json``: the results of earlier
        calls with ``shared`` and these tables added, each table beside its command."""
        results = self.earlier_results()
        results.update(shared)
        for name, rows in tables.items():
            self.table(name, rows)
            results[name] = rows
            results.setdefault("scripts", {})[name] = self.script
        self.finish(results)

    def finish_entries(self, results: dict[str, dict], **shared) -> None:
        """Finish ``meta.json`` with each entry (a task, or a setting's label) beside the card,
        date and commands that made it (its own, where it ran inside ``entry``, else all of this
        call's), and with ``shared`` (facts of no one run); the entries of earlier calls
        (``--tasks`` run one at a time) stay."""
        merged = {**self.earlier_results(), **shared}
        for key, result in results.items():
            merged[key] = {**result, **machine(), "script": self.script,
                           "commands": self.commands_of.get(key, self.commands)}
        self.finish(merged)

    def earlier_results(self) -> dict:
        """The results in this experiment's ``meta.json`` so far (for scripts that add to it)."""
        meta = self.results / "meta.json"
        return json.loads(meta.read_text())["results"] if meta.exists() else {}

    @property
    def script(self) -> str:
        """The command line of this invocation."""
        return shlex.join(["python", "experiments/" + Path(sys.argv[0]).name, *sys.argv[1:]])

    def finish(self, results: dict) -> None:
        """``meta.json``: the card, date, commands and the figures' numbers."""
        meta = {"experiment": self.name, **machine(), "small": self.args.small,
                "cpu_study": self.profile == "cpu",
                "script": self.script, "commands": self.commands, "results": results}
        (self.results / "meta.json").write_text(json.dumps(meta, indent=2) + "\n")
        print(json.dumps(results, indent=2))


def command_line(module: str, argv: list[str]) -> str:
    """``python -m pixels2legs.<module> argv`` with its paths from the repo root."""
    return f"python -m pixels2legs.{module} {shlex.join(argv)}".replace(f"{REPO}/", "")


def earlier_command(sweep_dir: Path) -> str:
    """The command that began ``sweep_dir`` in an earlier call, as its ``command.txt`` keeps it
    (or a pointer to its config where it has none)."""
    kept = sweep_dir / COMMAND_FILE
    if kept.exists():
        return kept.read_text().strip()
    return (f"{from_repo(sweep_dir)}: begun in an earlier call (its {sweep.SWEEP_FILE} holds "
            "the config)")


def machine() -> dict:
    """The card, the date and the library versions of this call (a sweep trained in an earlier
    call has its own in its members' ``summary.json``; ``summary`` names its cards)."""
    return {"card": jax.devices()[0].device_kind, "date": datetime.date.today().isoformat(),
            "versions": progress.library_versions()}


def from_repo(path: Path | str) -> str:
    """``path`` as meta.json names it: from the repository's root (a shipped policy by name; a
    path outside the repository as it is)."""
    if isinstance(path, str) and pretrained.is_shipped(path):
        return f"the shipped policy {path!r}"
    resolved = Path(path).resolve()
    return str(resolved.relative_to(REPO)) if resolved.is_relative_to(REPO) else str(resolved)


def init_source(run_dir: Path) -> tuple[str, Path, int | None] | None:
    """What ``run_dir`` began ``--init-from``: the path as its config gives it, that run's
    directory and the iteration (None for its latest). None for a fresh start, or one from a
    shipped policy."""
    source = checkpoints.load_config_dict(run_dir).get("init_from")
    if not source or pretrained.is_shipped(source):
        return None
    return (source, *checkpoints.run_dir_of(source))


def cap_of(sweep_dir: Path) -> tuple[float, int] | None:
    """The minutes and iterations that the command in ``sweep_dir``'s ``command.txt`` capped it
    at (None without one, or without both)."""
    kept = sweep_dir / COMMAND_FILE
    words = shlex.split(kept.read_text()) if kept.exists() else []
    if "--minutes" not in words or "--iterations" not in words:
        return None
    return (float(words[words.index("--minutes") + 1]),
            int(words[words.index("--iterations") + 1]))


def comparable(config: dict) -> str:
    """A run's config (``config.json``'s form, with any fields it lacks at their defaults) as a
    key that two runs share when they train alike: all but its iterations, which resuming and
    scoring set."""
    full = TrainConfig.from_dict(config).to_dict()
    full.pop("iterations")
    return json.dumps(full, sort_keys=True)


def members_of(sweep_dir: Path) -> list[Path]:
    return sorted((sweep_dir / members.MEMBERS_DIR).iterdir())


def checkpointed(sweep_dir: Path) -> int:
    """The last iteration that every member of the sweep has a checkpoint of (0: none)."""
    if not (sweep_dir / members.MEMBERS_DIR).is_dir():
        return 0
    return min((checkpoints.manager(d).latest_step() or 0 for d in members_of(sweep_dir)),
               default=0)


def iteration_minutes(sweep_dir: Path, through: int | None = None) -> list[float]:
    """Each iteration's wall-clock minutes so far, or up to iteration ``through`` (the members
    train together: the first's log)."""
    if not (sweep_dir / members.MEMBERS_DIR).is_dir() or not members_of(sweep_dir):
        return []
    rows = progress.read_rows(members_of(sweep_dir)[0] / progress.CSV_FILE)
    return [float(r["seconds"]) / 60.0 for r in rows
            if through is None or int(r["iteration"]) <= through]


def trained_minutes(sweep_dir: Path, through: int | None = None) -> float:
    return sum(iteration_minutes(sweep_dir, through))


# the share of a sweep's --minutes that goes to logging and checkpointing between iterations,
# which the iterations' times leave out (3.3% for 12 members on an H200, 2026-12-24)
BETWEEN_ITERATIONS = 0.05


def at_cap(sweep_dir: Path, cap: float, through: int | None = None) -> bool:
    """Whether the sweep has trained ``cap`` minutes, give or take its last iteration or the
    time it spends between iterations: a sweep stopped by its ``--minutes`` logs a little less
    than them."""
    minutes = iteration_minutes(sweep_dir, through)
    return bool(minutes) and sum(minutes) + max(minutes[-1], BETWEEN_ITERATIONS * cap) >= cap


def write_run_rows(writer, label: str, run_dir: Path) -> None:
    config = json.loads((run_dir / "config.json").read_text())
    per_iteration = 2 * config["ars"]["directions"] * config["ars"]["episodes"]
    for row in progress.read_rows(run_dir / progress.CSV_FILE):
        writer.writerow([label, config["seed"], row["iteration"],
                         int(row["iteration"]) * per_iteration, row["env_steps"],
                         row["mean_return"], row["max_return"], row["mean_length"]])


def slug(label: str) -> str:
    return "-".join("".join(c if c.isalnum() else " " for c in label).split())


def summary(run_dirs: list[Path]) -> dict:
    """The seeds' evaluation return (mean and each) and success rate, their iterations and the
    cards that trained them."""
    rows = evaluations(run_dirs)
    return {"eval_return": mean_of(rows, "mean_return"),
            "eval_return_per_seed": [float(r["mean_return"]) for r in rows],
            "success_rate": mean_of(rows, "success_rate"),
            "iterations": [int(r["iterations"]) for r in rows],
            "trained_on": trained_on(run_dirs)}


def trained_on(run_dirs: list[Path]) -> list[str]:
    """The cards that trained these runs, as their ``summary.json`` files name them (a figure's
    meta.json gives the card of the call that wrote it, which may only have drawn sweeps that
    earlier calls trained on other cards)."""
    summaries = [progress.read_summary(d) for d in run_dirs]
    return sorted({card for s in summaries for card in progress.cards_of(s)})


def evaluations(run_dirs: list[Path]) -> list[dict]:
    """The sweep's own evaluation rows (256 fresh worlds each) of these members."""
    sweep_dir = run_dirs[0].parent.parent
    rows = progress.read_rows(sweep_dir / members.RESULTS_FILE)
    names = {d.name for d in run_dirs}
    return [r for r in rows if r["member"] in names]


def write_evaluations(run_dirs: list[Path], folder: Path, prefix: str) -> None:
    """The evaluations of these members (``results.csv``) and of their seeds' untrained
    policies (``untrained.csv``), as ``folder/<prefix><table>``: their rows only, since a sweep
    that another figure shares holds other members too."""
    mine = evaluations(run_dirs)
    seeds, variants = ({r.get(key) for r in mine} for key in ("seed", "variant"))
    untrained = [r for r in progress.read_rows(run_dirs[0].parent.parent / members.UNTRAINED_FILE)
                 if r.get("seed") in seeds and r.get("variant") in variants]
    for table, rows in ((members.RESULTS_FILE, mine), (members.UNTRAINED_FILE, untrained)):
        if rows:
            progress.write_rows(folder / f"{prefix}{table}", rows, list(rows[0]))


def mean_of(rows: list[dict], key: str) -> float:
    return sum(float(r[key]) for r in rows) / max(len(rows), 1)
