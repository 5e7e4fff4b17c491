"""Many training runs as one program: the members of a sweep, stacked and vmapped.

A sweep's members are every combination of a ``Grid``'s seeds, step sizes, noises and
*variants* (named sets of train flags that leave the compiled program alone: ``--ll-from``,
``--finetune-ll``, ``--latent-active`` ...; ``--variant``). Their ARS
states are stacked along a leading axis and one jitted, vmapped ARS iteration
(``Trainer.step`` with each member's ``ars.Rates``) advances them all: M members cost one
compilation and give the accelerator M times the work of one run. Each member is an ordinary run
directory under ``OUT/members/`` (config.json, progress.csv, TensorBoard, checkpoints), so
``evaluate``, ``render`` and ``train --resume`` work on it like on any run; members that share a
seed start from the same policy and see the same worlds. ``run_sweep`` trains, scores every
member's unperturbed policy and every seed's starting policy (the untrained baseline) on the same
fresh worlds, and writes results.csv, untrained.csv, results.md, sweep.png and best.json.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import sys
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
from tqdm import tqdm

from pixels2legs import formatting
from pixels2legs.learn import ars, checkpoints, evaluation, figures, options, progress, runs
from pixels2legs.learn.trainer import iterate, TrainConfig, Trainer, trainer_for

SWEEP_FILE = "sweep.json"
RESULTS_FILE = "results.csv"
UNTRAINED_FILE = "untrained.csv"
BEST_FILE = "best.json"
MEMBERS_DIR = "members"


@dataclasses.dataclass(frozen=True)
class Grid:
    """The values a sweep combines: every seed with every step size, every noise and every
    variant, a (label, train flags) pair applied to the base config (none: the base alone)."""

    seeds: tuple[int, ...] = (0, 1, 2)
    step_sizes: tuple[float, ...] = (0.02,)
    noises: tuple[float, ...] = (0.02,)
    variants: tuple[tuple[str, tuple[str, ...]], ...] = ()

    def __post_init__(self):  # sweep.json gives the variants as lists
        object.__setattr__(self, "variants", tuple((str(label), tuple(flags))
                                                   for label, flags in self.variants))
        labels = tuple(label for label, _ in self.variants)
        for name, values in (("--seeds", self.seeds), ("--step-size", self.step_sizes),
                             ("--noise", self.noises), ("--variant", labels)):
            if not values and name != "--variant":  # no variants: the base alone
                raise ValueError(f"empty sweep range: {name} gives no value")
            if len(set(values)) != len(values):
                raise ValueError(f"{name} repeats a value: {' '.join(map(str, values))}")
        slugs = [variant_slug(label) for label in labels]
        if "" in slugs or len(set(slugs)) != len(slugs):
            raise ValueError(f"--variant labels {', '.join(map(repr, labels))} must name their "
                             "members apart (letters and digits; 'a b' and 'a-b' are one)")
        if min(self.seeds) < 0:
            raise ValueError(f"--seeds {min(self.seeds)} must be zero or positive")
        for value in self.step_sizes + self.noises:
            if not 0 < value < math.inf:
                raise ValueError(f"step size and noise {value} must be positive and finite")

    @property
    def settings(self) -> list[tuple[float, float, str | None]]:
        """(step size, noise, variant label); each is trained once per seed."""
        labels = [label for label, _ in self.variants] or [None]
        return list(itertools.product(self.step_sizes, self.noises, labels))

    def members(self, base: TrainConfig) -> list[TrainConfig]:
        """Each member's config, in the order of ``labels``; ValueError (one line) on a
        variant that sets a grid axis or changes the compiled program."""
        flags = dict(self.variants)
        return [with_variant(dataclasses.replace(
                    base, seed=seed,
                    ars=dataclasses.replace(base.ars, step_size=step_size, noise=noise)),
                    label, flags.get(label, ()))
                for (step_size, noise, label), seed in itertools.product(self.settings,
                                                                         self.seeds)]

    @property
    def labels(self) -> list[str | None]:
        """Each member's variant label (None without variants), in ``members``' order."""
        return [label for (_, _, label), _ in itertools.product(self.settings, self.seeds)]


# what every member of a sweep shares or takes from the sweep's axes, not from a variant
SWEEP_FIELDS = {"--seed": lambda c: c.seed, "--step-size": lambda c: c.ars.step_size,
                "--noise": lambda c: c.ars.noise, "--iterations": lambda c: c.iterations,
                "--checkpoint-every": lambda c: c.checkpoint_every}


def with_variant(config: TrainConfig, label: str | None, flags: tuple[str, ...]) -> TrainConfig:
    """``config`` with a variant's train flags; they may not set what the sweep sets for
    every member, nor change the compiled program."""
    try:
        varied = options.with_flags(config, list(flags))
    except ValueError as error:
        raise ValueError(f"--variant {label!r}: {error}") from None
    for flag, field in SWEEP_FIELDS.items():
        if field(varied) != field(config):
            raise ValueError(f"--variant {label!r} sets {flag}, which the sweep sets for every "
                             f"member; give it to the sweep")
    if varied.program != config.program:
        raise ValueError(f"--variant {label!r} changes the compiled program ({' '.join(flags)})"
                         "; train it as a sweep of its own")
    return varied


def parse_values(texts: list[str], kind: type) -> tuple:
    """Values from the command line: numbers, or ``LOW:HIGH:N`` for N geometric steps."""
    values = []
    for text in texts:
        if text.count(":") != 2:
            values.append(kind(text))
            continue
        low, high, count = text.split(":")
        low, high, count = float(low), float(high), int(count)
        if count < 1 or not 0 < low <= high:
            raise ValueError(f"empty sweep range: {text} (LOW:HIGH:N needs 0 < LOW <= HIGH "
                             "and N >= 1)")
        values.extend(kind(v) for v in np.geomspace(low, high, count))
    return tuple(values)


def member_name(config: TrainConfig, variant: str | None = None) -> str:
    name = f"seed{config.seed}-step{config.ars.step_size:g}-noise{config.ars.noise:g}"
    return name if variant is None else f"{name}-{variant_slug(variant)}"


def variant_slug(label: str) -> str:
    """A variant label as a directory name's end: its letters and digits, joined by '-'."""
    return "-".join("".join(c if c.isalnum() else " " for c in label).split())


def setting_of(row: dict) -> tuple:
    """A member row's setting: (step size, noise, variant label or None)."""
    return row["step_size"], row["noise"], row.get("variant")


def member_dirs(configs: list[TrainConfig], labels: list[str | None], out: Path) -> list[Path]:
    return [out / MEMBERS_DIR / member_name(c, label) for c, label in zip(configs, labels)]


@dataclasses.dataclass
class Members:
    """A sweep's members: their configs, run directories and variant labels, the shared
    trainer, the stacked ARS states (leading axis: member)."""

    configs: list[TrainConfig]
    run_dirs: list[Path]
    trainer: Trainer
    states: ars.ARSState
    variants: list[str | None]

    @property
    def rates(self) -> ars.Rates:
        return ars.Rates(step_size=jnp.array([c.ars.step_size for c in self.configs], jnp.float32),
                         noise=jnp.array([c.ars.noise for c in self.configs], jnp.float32))


def stack(states: list[ars.ARSState]) -> ars.ARSState:
    return jax.tree.map(lambda *xs: jnp.stack(xs), *states)


def start_members(base: TrainConfig, grid: Grid, out: Path) -> Members:
    """Fresh members (``--ll-from`` loaded as in ``train``, a run directory pinned to its
    latest checkpoint), each with its run directory."""
    configs = [runs.pinned(config) for config in grid.members(base)]
    trainer = trainer_for(configs[0])
    run_dirs = member_dirs(configs, grid.labels, out)
    states = [runs.fresh_state(c, trainer, d) for c, d in zip(configs, run_dirs)]
    for config, run_dir in zip(configs, run_dirs):
        checkpoints.save_config_dict(run_dir, config.to_dict())
    return Members(configs, run_dirs, trainer, stack(states), grid.labels)


def saved_steps(run_dirs: list[Path]) -> list[list[int]]:
    """The iterations each member has checkpoints of."""
    return [sorted(checkpoints.manager(d).all_steps()) for d in run_dirs]


def check_resumable(base: TrainConfig, grid: Grid, out: Path) -> None:
    """ValueError where a member was trained on alone (``train --resume`` on its directory):
    it has more than one checkpoint past the last iteration every member has, where a sweep
    killed while saving leaves at most one. Resuming the sweep would throw that work away."""
    run_dirs = member_dirs(grid.members(base), grid.labels, out)
    saved = saved_steps(run_dirs)
    if not all(saved):
        return
    common = min(steps[-1] for steps in saved)
    ahead = [d for d, steps in zip(run_dirs, saved) if sum(s > common for s in steps) > 1]
    if ahead:
        raise ValueError(f"{ahead[0]} trained on alone past the sweep's iteration {common}; "
                         f"go on with python -m pixels2legs.train --resume {ahead[0]} (resuming "
                         "the sweep would take its members back to that iteration)")


def resume_members(base: TrainConfig, grid: Grid, out: Path) -> Members:
    """The members at the last iteration every one of them has a checkpoint of."""
    configs = grid.members(base)
    trainer = trainer_for(configs[0])
    run_dirs = member_dirs(configs, grid.labels, out)
    saved = saved_steps(run_dirs)
    if not all(saved):  # killed before the first checkpoints were whole
        return start_members(base, grid, out)
    common = min(steps[-1] for steps in saved)
    configs = [with_saved_sources(c, d) for c, d in zip(configs, run_dirs)]
    for config, run_dir in zip(configs, run_dirs):
        checkpoints.save_config_dict(run_dir, config.to_dict())
    states = [runs.restored_state(d, trainer, common) for d in run_dirs]
    return Members(configs, run_dirs, trainer, stack(states), grid.labels)


def with_saved_sources(config: TrainConfig, run_dir: Path) -> TrainConfig:
    """``config`` with the (pinned) ``--ll-from`` and ``--init-from`` its member began from: a
    resumed member restores its state, and its record keeps the checkpoint it started at."""
    saved = checkpoints.load_config_dict(run_dir)
    return dataclasses.replace(config, ll_from=saved.get("ll_from"),
                               init_from=saved.get("init_from"))


def sweep_program(trainer: Trainer, states: ars.ARSState, rates: ars.Rates):
    """One iteration of every member, ``(states, rates) -> (states, logs)``, compiled once per
    trainer and number of members (kept by the trainer); and the seconds the compilation took."""
    def build():
        program = trainer.jit(jax.vmap(trainer.step), donate_argnums=0)
        return program.lower(states, rates).compile()

    return trainer.program(("sweep", states.theta.shape[0]), build)


def score_program(trainer: Trainer, episodes: int, seed: int):
    """Every member's unperturbed policy on the same ``episodes`` fresh worlds (kept by the
    trainer)."""
    def build():
        keys = jax.random.split(jax.random.key(seed), (1, episodes))

        def one(theta, obs):
            params = jax.tree.map(lambda x: x[None], trainer.unravel(theta))
            return trainer.hierarchy.run(params, ars.normalizer(obs), keys)

        return trainer.jit(jax.vmap(one))

    return trainer.program(("score", episodes, seed), build)[0]


def member(stacked, i: int):
    """Member ``i``'s slice of a stacked pytree (states, iteration logs, episodes)."""
    return jax.tree.map(lambda x: x[i], stacked)


def save_members(managers, states: ars.ARSState, unravel, first: bool = False) -> None:
    """A checkpoint of every member (with ``first``, only of those that have none yet)."""
    for i, mgr in enumerate(managers):
        if not (first and mgr.all_steps()):
            checkpoints.save(mgr, member(states, i), unravel)


def train_members(members: Members, iterations: int, minutes: float | None = None,
                  quiet: bool = False) -> Members:
    """Iterate every member to ``iterations`` together, logging and checkpointing each. Members
    already there are returned as they are, with no program compiled (a resume that only
    scores)."""
    trainer, every = members.trainer, members.configs[0].checkpoint_every
    start = int(members.states.iteration[0])
    managers = [checkpoints.manager(d) for d in members.run_dirs]
    if start == 0:
        save_members(managers, members.states, trainer.unravel, first=True)
    if start >= iterations:
        for mgr in managers:
            mgr.wait_until_finished()
        return members
    program, compile_s = sweep_program(trainer, members.states, members.rates)
    logs = [progress.ProgressLog(d, start, iterations, trainer.envs, quiet=True)
            for d in members.run_dirs]
    bar = tqdm(total=iterations, initial=start, unit="it", disable=quiet, dynamic_ncols=True,
               mininterval=1.0 if sys.stderr.isatty() else 30.0)
    bar.write(f"{len(members.configs)} members x {trainer.envs} envs in one program on "
              f"{jax.devices()[0].platform}; compiled in {compile_s:.1f} s")
    states, rates = members.states, members.rates
    for states, stats, seconds, out_of_time in iterate(lambda s: program(s, rates), states,
                                                       iterations, minutes):
        iteration = int(states.iteration[0])
        for i, log in enumerate(logs):
            log.record(iteration, member(stats, i), seconds)
        if iteration % every == 0 or iteration == iterations or out_of_time:
            save_members(managers, states, trainer.unravel)
        bar.set_postfix_str(f"return {np.mean(stats.mean_return):.3f} (best member "
                            f"{np.max(stats.mean_return):.3f}) "
                            f"{formatting.rate(np.sum(stats.env_steps) / seconds)} steps/s",
                            refresh=False)
        bar.update(1)
        if out_of_time:
            bar.write(f"stopping after {minutes} minutes at iteration {iteration}")
    bar.close()
    for mgr, log in zip(managers, logs):
        mgr.wait_until_finished()
        log.close(compile_s)
    return dataclasses.replace(members, states=states)


Start = tuple[int, "str | None"]  # an untrained baseline's (seed, variant label)


def starting_states(members: Members) -> tuple[list[Start], ars.ARSState]:
    """The starting policy of every seed and variant (each of its members starts from it),
    stacked."""
    first: dict[Start, tuple] = {}  # (seed, variant): its first member's (config, run directory)
    for config, run_dir, label in zip(members.configs, members.run_dirs, members.variants):
        first.setdefault((config.seed, label), (config, run_dir))
    order = {label: i for i, label in enumerate(dict.fromkeys(members.variants))}
    starts = sorted(first, key=lambda start: (order[start[1]], start[0]))  # then by seed
    return starts, stack([runs.fresh_state(config, members.trainer, run_dir)
                          for config, run_dir in map(first.get, starts)])


def score_members(members: Members, episodes: int, seed: int = evaluation.EVALUATION_SEED
                  ) -> tuple[list[dict], dict[Start, dict]]:
    """Each member's evaluation summary (``evaluation.summarize``), and each seed's and
    variant's starting policy's (the untrained baseline): one program, the same fresh worlds."""
    starts, start = starting_states(members)
    theta = jnp.concatenate([members.states.theta, start.theta])
    obs = jax.tree.map(lambda a, b: jnp.concatenate([a, b]), members.states.obs, start.obs)
    theta, obs = members.trainer.replicated((theta, obs))
    scorer = members.trainer
    if members.configs[0].scoring.program != scorer.config.program:  # another reward trained
        scorer = trainer_for(members.configs[0].scoring)
    results = jax.device_get(score_program(scorer, episodes, seed)(theta, obs))
    task, count = members.configs[0].task, len(members.configs)
    summaries = [evaluation.summarize(task, member(results, i))
                 for i in range(count + len(starts))]
    return summaries[:count], dict(zip(starts, summaries[count:]))


@dataclasses.dataclass(frozen=True)
class SweepResult:
    rows: list[dict]  # one per member: its values, training return and evaluation summary
    best: TrainConfig  # the setting with the best mean score over seeds (seed: the first)
    best_score: float
    untrained: dict[Start, dict] = dataclasses.field(default_factory=dict)


def member_rows(members: Members, summaries: list[dict]) -> list[dict]:
    rows = []
    for config, run_dir, label, summary in zip(members.configs, members.run_dirs,
                                               members.variants, summaries):
        trained = progress.read_rows(run_dir / progress.CSV_FILE)
        rows.append({"member": run_dir.name, "seed": config.seed,
                     "step_size": config.ars.step_size, "noise": config.ars.noise,
                     **({} if label is None else {"variant": label}),
                     "directions": config.ars.directions, "top": config.ars.top,
                     "iterations": int(members.states.iteration[0]),
                     "train_return": float(trained[-1]["mean_return"]) if trained else math.nan,
                     **summary})
    return rows


def by_setting(rows: list[dict]) -> dict[tuple, list[dict]]:
    settings: dict[tuple, list[dict]] = {}
    for row in rows:
        settings.setdefault(setting_of(row), []).append(row)
    return settings


def best_setting(rows: list[dict], configs: list[TrainConfig]) -> tuple[TrainConfig, float]:
    """The first member's config of the setting with the best mean evaluation return (rows
    and configs in the members' order)."""
    scores = {key: float(np.mean([r["mean_return"] for r in group]))
              for key, group in by_setting(rows).items()}
    setting = max(scores, key=scores.get)
    best = next(c for c, r in zip(configs, rows) if setting_of(r) == setting)
    return best, scores[setting]


def run_sweep(base: TrainConfig, grid: Grid, out: Path, eval_episodes: int,
              minutes: float | None = None, resume: bool = False, quiet: bool = False
              ) -> SweepResult:
    """Train, score and report one sweep in ``out`` (resuming what is there with ``resume``).
    The caller writes its record (``sweep_record``) to ``out/sweep.json`` first."""
    members = (resume_members if resume else start_members)(base, grid, out)
    members = train_members(members, base.iterations, minutes, quiet)
    if int(members.states.iteration[0]) < base.iterations:  # out of time: --resume goes on
        return SweepResult([], members.configs[0], math.nan)
    summaries, untrained = score_members(members, eval_episodes)
    rows = member_rows(members, summaries)
    best, score = best_setting(rows, members.configs)
    write_results(out, rows, members, untrained)
    checkpoints.write_json(out / BEST_FILE, best.to_dict())
    return SweepResult(rows, best, score, untrained)


def sweep_record(base: TrainConfig, grid: Grid, eval_episodes: int) -> dict:
    """What ``sweep.json`` holds to resume a sweep (a search adds its space and trials)."""
    return {"base": base.to_dict(), "grid": dataclasses.asdict(grid),
            "eval_episodes": eval_episodes}


def write_results(out: Path, rows: list[dict], members: Members,
                  untrained: dict[Start, dict]) -> None:
    baseline = [{"seed": seed, **({} if label is None else {"variant": label}), **summary}
                for (seed, label), summary in untrained.items()]
    progress.write_rows(out / UNTRAINED_FILE, baseline, list(baseline[0]))
    (out / "results.md").write_text(results_table(rows, untrained) + "\n")
    c = members.configs[0]
    figures.draw_sweep(out / "sweep.png", rows, members.run_dirs,
                       f"{c.task} / {c.policy.kind} / HL {c.schedule.hl_period}: "
                       f"{c.ars.directions} directions, top {c.ars.top}, {c.iterations} "
                       f"iterations, {len(rows)} members")
    progress.write_rows(out / RESULTS_FILE, rows, list(rows[0]))  # last: it marks the sweep done


def results_table(rows: list[dict], untrained: dict[Start, dict] | None = None) -> str:
    """One row per setting, best first: evaluation return and success over seeds; then the
    starting policies on the same worlds, where given (one row, or one per variant). A
    variant column where the sweep has variants."""
    variants = any("variant" in r for r in rows)
    head, rule = ("| variant ", "| --- ") if variants else ("", "")
    lines = [f"| step size | noise {head}| seeds | eval return (mean +- std over seeds) | "
             "success rate | training return |", f"| --- | --- {rule}| --- | --- | --- | --- |"]
    groups = sorted(by_setting(rows).items(),
                    key=lambda kv: -np.mean([r["mean_return"] for r in kv[1]]))
    for (step_size, noise, label), group in groups:
        lines.append(table_row([f"{step_size:g}", f"{noise:g}"] + [label] * variants, group,
                               np.mean([r["train_return"] for r in group])))
    starts: dict = {}
    for (_, label), summary in (untrained or {}).items():
        starts.setdefault(label, []).append(summary)
    for label, group in starts.items():
        lines.append(table_row(["untrained", "-"] + [label] * variants, group, None))
    return "\n".join(lines)


def table_row(cells: list[str], group: list[dict], train_return: float | None) -> str:
    """A results.md row: the setting's cells, then seeds, return, success and training return."""
    returns = [r["mean_return"] for r in group]
    trained = "-" if train_return is None else f"{train_return:.3f}"
    return (f"| {' | '.join(cells)} | {len(group)} | {np.mean(returns):.3f} +- "
            f"{np.std(returns):.3f} | {np.mean([r['success_rate'] for r in group]):.2f} | "
            f"{trained} |")
