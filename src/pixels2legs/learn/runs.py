"""Training runs on disk: a run directory started from a config or continued from its last
checkpoint, the state a run starts from (a fresh policy, one with a transferred LL, or another
run's checkpoint under a new config), and the loop that iterates, logs and checkpoints it
(``pixels2legs.apps.train`` is its command line)."""

from __future__ import annotations

import dataclasses
import datetime
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

from pixels2legs.learn import ars, checkpoints, hl_rule, hosts, policy, pretrained, progress
from pixels2legs.learn.trainer import iterate, TrainConfig, Trainer, trainer_for


HL_START_FILE = "hl_start.json"  # how a --hl-start free-space run's HL was cloned
HL_START_STATE = "hl_start.npz"  # that clone's starting policy, reused instead of cloning again


@dataclasses.dataclass
class Run:
    config: TrainConfig
    trainer: Trainer
    state: ars.ARSState
    run_dir: Path


def default_run_dir(config: TrainConfig) -> Path:
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    return Path("runs") / f"{config.task}-{config.policy.kind}-seed{config.seed}-{stamp}"


def start(config: TrainConfig, run_dir: Path | None = None) -> Run:
    """A new run of ``config`` in ``run_dir`` (default: ``default_run_dir``), refused where
    the directory holds a run already."""
    run_dir = run_dir or default_run_dir(config)
    if (run_dir / checkpoints.CONFIG_FILE).exists():
        raise checkpoints.CheckpointError(f"{run_dir} already holds a run; continue it with "
                                          f"--resume {run_dir} or choose another --run-dir")
    hosts.barrier("run directory checked")  # by every process, before process 0 writes to it
    config = pinned(config)
    trainer = trainer_for(config)
    state = fresh_state(config, trainer, run_dir)
    checkpoints.save_config_dict(run_dir, config.to_dict())
    return Run(config, trainer, state, run_dir)


def resume(run_dir: Path, iterations: int | None) -> Run:
    try:
        config = TrainConfig.from_dict(checkpoints.load_config_dict(run_dir))
    except (TypeError, KeyError) as error:
        raise checkpoints.CheckpointError(f"{run_dir}/config.json is not a pixels2legs train "
                                          f"config ({error})") from None
    if iterations is not None:
        config = dataclasses.replace(config, iterations=iterations)
        checkpoints.save_config_dict(run_dir, config.to_dict())
    trainer = trainer_for(config)
    if not checkpoints.manager(run_dir).all_steps():  # killed before its first checkpoint
        return Run(config, trainer, fresh_state(config, trainer, run_dir), run_dir)
    return Run(config, trainer, restored_state(run_dir, trainer), run_dir)


def pinned(config: TrainConfig) -> TrainConfig:
    """``config`` with each ``--ll-from`` and ``--init-from`` run directory replaced by the
    checkpoint it names now (its latest readable one): the saved config then says which
    iteration the run began from, however far that run trains on."""
    return dataclasses.replace(config, ll_from=pinned_source(config.ll_from),
                               init_from=pinned_source(config.init_from))


def pinned_source(path: str | None) -> str | None:
    """A run directory's latest readable checkpoint, as a path; any other source unchanged (a
    checkpoint, a shipped policy's name, or a path ``policy_source`` refuses)."""
    if path is None or pretrained.is_shipped(path):
        return path
    run_dir, iteration = checkpoints.run_dir_of(path)
    if iteration is not None or not (run_dir / checkpoints.CONFIG_FILE).is_file():
        return path
    latest = int(checkpoints.restore(run_dir)["iteration"])
    return str(Path(path) / checkpoints.CHECKPOINT_DIR / str(latest))


def restored_state(run_dir: Path, trainer: Trainer, iteration: int | None = None) -> ars.ARSState:
    """The state saved at ``iteration`` (default: the last), checked against ``trainer``'s
    policy; checkpoints after it are discarded, since the run goes on from there."""
    tree = checkpoints.restore(run_dir, iteration)
    checkpoints.check_params(tree["params"], trainer.template, f"--resume {run_dir}")
    checkpoints.discard_after(run_dir, int(tree["iteration"]))
    return checkpoints.state_from_tree(tree, trainer.ravel, trainer.config.max_steps,
                                       trainer.strategy)


def fresh_state(config: TrainConfig, trainer: Trainer,
                run_dir: Path | None = None) -> ars.ARSState:
    """The state a run starts from: a new policy, or one with the ``--ll-from`` LL (and with
    ``--hl-start free-space``, an HL cloned from the free-space rule, whose report goes to
    ``run_dir/hl_start.json``); with ``--init-from``, that checkpoint's policy."""
    if config.ll_from is None:
        state = trainer.initial_state(config.seed, ll_noise_scale=config.ll_noise_scale,
                                      latent_active=config.policy.latent_active,
                                      hl_hold=config.policy.hl_hold)
    else:
        state = transfer_state(config, trainer)
    if config.init_from is not None:  # no --hl-start then (TrainConfig refuses one)
        return with_policy_of(config.init_from, state, trainer)
    if config.hl_start == "free-space":
        saved = saved_start(run_dir, state) if run_dir is not None else None
        if saved is not None:
            return saved
        began = time.perf_counter()
        state, report = hl_rule.cloned_start(trainer, state, config.seed)
        report["seconds"] = round(time.perf_counter() - began, 1)
        print(f"HL cloned from the free-space rule in {report['seconds']:.0f} s: straight "
              f"{_rounded(report['straight'])}, left turn {_rounded(report['left_turn'])}, fit "
              f"error {report['loss_before']:.3f} -> {report['loss_after']:.4f} on "
              f"{report['views']} views", flush=True)
        if run_dir is not None:  # a run started before the saved start keeps its report
            if not (run_dir / checkpoints.CONFIG_FILE).exists():
                checkpoints.write_json(run_dir / HL_START_FILE, report)
            save_start(run_dir, state)
    return state


def save_start(run_dir: Path, state: ars.ARSState) -> None:
    """The cloned starting policy and its input statistics, atomically."""
    if not hosts.primary():
        return
    run_dir.mkdir(parents=True, exist_ok=True)
    temporary = run_dir / (HL_START_STATE + ".tmp.npz")
    np.savez(temporary, theta=state.theta, count=state.obs.count, mean=state.obs.mean,
             m2=state.obs.m2, obs_frozen=state.obs_frozen)
    temporary.replace(run_dir / HL_START_STATE)


def saved_start(run_dir: Path, state: ars.ARSState) -> ars.ARSState | None:
    """``state`` with the run's saved cloned start, where the run (its config) and a start of
    the same shapes are on disk; None where the HL must be cloned."""
    path = run_dir / HL_START_STATE
    if not (run_dir / checkpoints.CONFIG_FILE).exists() or not path.exists():
        return None
    with np.load(path) as saved:
        arrays = {name: jnp.asarray(saved[name]) for name in saved.files}
    expected = {"theta": state.theta, "count": state.obs.count, "obs_frozen": state.obs_frozen}
    if any(arrays.get(k, np.empty(0)).shape != v.shape for k, v in expected.items()):
        return None
    return state.replace(theta=arrays["theta"], obs_frozen=arrays["obs_frozen"],
                         obs=ars.RunningStats(count=arrays["count"], mean=arrays["mean"],
                                              m2=arrays["m2"]))


def _rounded(values) -> str:
    return "(" + ", ".join(f"{v:.2f}" for v in values) + ")"


def transfer_state(config: TrainConfig, trainer: Trainer) -> ars.ARSState:
    """A fresh state whose LL (and its input statistics) come from ``config.ll_from``."""
    source, low, stats = ll_source(config.ll_from)
    if not source.policy.hierarchical:
        raise checkpoints.CheckpointError(f"--ll-from {config.ll_from}: a {source.policy.kind} "
                                          "policy has no LL to transfer")
    if source.policy.latent_dim != config.policy.latent_dim:
        raise checkpoints.CheckpointError(
            f"--ll-from {config.ll_from} has latent dimension {source.policy.latent_dim}; "
            f"this run uses {config.policy.latent_dim} (set --latent-dim to match)")
    if source.policy.latent_active != config.policy.latent_active:
        raise checkpoints.CheckpointError(
            f"--ll-from {config.ll_from} trains {source.policy.latent_active or 'all'} command "
            f"dimensions; this run {config.policy.latent_active or 'all'} (set --latent-active "
            "to match)")
    low = with_turn_output(low, source.policy, config.policy, config.ll_from)
    checkpoints.check_params(low, trainer.template["low"], f"--ll-from {config.ll_from}")
    return trainer.initial_state(config.seed, ll_params=low,
                                 freeze_ll=not config.finetune_ll, ll_stats=stats,
                                 ll_noise_scale=config.ll_noise_scale,
                                 keep_ll_stats=config.keep_ll_stats,
                                 latent_active=config.policy.latent_active,
                                 hl_hold=config.policy.hl_hold)


def with_turn_output(low: dict, source: policy.PolicyConfig, target: policy.PolicyConfig,
                     ll_from: str) -> dict:
    """The loaded LL's parameters, with a zero column for the TG's turning swing where this run
    has that output (``--tg-turn``) and the loaded LL has not: it starts as the paper's LL."""
    if source.tg_turn == target.tg_turn:
        return low
    if source.tg_turn:
        raise checkpoints.CheckpointError(f"--ll-from {ll_from} sets the TG's turning swing; "
                                          "add --tg-turn to load it")
    kernel = jnp.asarray(low["kernel"])
    return {**low, "kernel": jnp.pad(kernel, ((0, 0), (0, target.ll_outputs - kernel.shape[1])))}


def with_policy_of(init_from: str, state: ars.ARSState, trainer: Trainer) -> ars.ARSState:
    """``state`` (what the run's config starts from: what trains, with what noise) with the
    weights and input statistics of ``init_from``. Statistics fixed in the checkpoint stay fixed
    (a cloned HL's task inputs), as do those the config fixes; key, iteration and step state
    are the run's own fresh ones."""
    source, params, stats, frozen = policy_source(init_from, "--init-from")
    params = with_memory_layer(params, source.policy, trainer, state, init_from)
    checkpoints.check_params(params, trainer.template, f"--init-from {init_from}")
    return state.replace(theta=trainer.ravel(params), obs=jax.tree.map(jnp.asarray, stats),
                         obs_frozen=state.obs_frozen | frozen)


def with_memory_layer(params: dict, source: policy.PolicyConfig, trainer: Trainer,
                      state: ars.ARSState, init_from: str) -> dict:
    """The loaded parameters, with ``state``'s zero HL memory where this run has one
    (``--hl-memory``) and the loaded HL has not: it starts as the saved policy."""
    if source.hl_memory == trainer.policy.config.hl_memory:
        return params
    if source.hl_memory:
        raise checkpoints.CheckpointError(f"--init-from {init_from}: its HL has a memory; add "
                                          "--hl-memory to load it")
    return policy.with_memory_of(params, trainer.unravel(state.theta))


def ll_source(ll_from: str) -> tuple[TrainConfig, dict, ars.RunningStats]:
    """(config, LL parameters, observation statistics) of a checkpoint or shipped policy."""
    source, params, stats, _ = policy_source(ll_from, "--ll-from")
    return source, params["low"], stats


def policy_source(path: str, flag: str) -> tuple[TrainConfig, dict, ars.RunningStats, jax.Array]:
    """(config, parameters, observation statistics, which of them stay fixed) of a checkpoint
    or shipped policy named by ``flag``, refused in one line where there is none."""
    if pretrained.is_shipped(path):
        shipped = pretrained.load(path)
        return shipped.config, shipped.params, shipped.obs, jnp.asarray(shipped.obs_frozen)
    if not Path(path).exists():
        raise checkpoints.CheckpointError(
            f"{flag} {path} does not exist; give a run directory or checkpoint written by "
            f"pixels2legs.train, or a shipped policy: {', '.join(pretrained.names())}")
    source_dir, iteration = checkpoints.run_dir_of(path)
    source = TrainConfig.from_dict(checkpoints.load_config_dict(source_dir))
    tree = checkpoints.restore(source_dir, iteration)
    return (source, tree["params"], ars.RunningStats(**tree["obs"]),
            jnp.asarray(tree["obs_frozen"], bool))


def train(run: Run, quiet: bool = False, minutes: float | None = None) -> ars.ARSState:
    """Iterate to ``config.iterations`` (or for ``minutes``), logging and checkpointing. A run
    already there compiles nothing (a resume at its target, or ``--iterations 0``)."""
    config, trainer, state = run.config, run.trainer, run.state
    mgr = checkpoints.manager(run.run_dir)
    start = int(state.iteration)
    if not mgr.all_steps():
        checkpoints.save(mgr, state, trainer.unravel)
    if start >= config.iterations:
        compiled, compile_s = None, 0.0
        what = f"at iteration {start} of {config.iterations} already: nothing to train"
    else:
        compiled = trainer.compiled(state)
        compile_s = trainer.compile_seconds
        what = (f"{config.task} / {config.policy.kind} / HL {config.schedule.hl_period}: "
                f"{trainer.envs} envs per iteration on {jax.device_count()} "
                f"{jax.devices()[0].platform} device(s); compiled in {compile_s:.1f} s")
    log = progress.ProgressLog(run.run_dir, start, config.iterations, trainer.envs, quiet,
                               minutes)  # its clock starts after compiling
    log.message(what)
    for state, stats, seconds, out_of_time in iterate(compiled, state, config.iterations,
                                                      minutes):
        iteration = int(state.iteration)
        log.record(iteration, stats, seconds)
        if (iteration % config.checkpoint_every == 0 or iteration == config.iterations
                or out_of_time):
            checkpoints.save(mgr, state, trainer.unravel)
        if out_of_time:
            log.message(f"stopping after {minutes} minutes at iteration {iteration}")
    mgr.wait_until_finished()
    log.close(compile_s)
    return state
