"""Run directories and checkpoints.

A run directory holds ``config.json`` (the resolved ``TrainConfig``), ``progress.csv`` (one row
per iteration), ``tb/`` (TensorBoard) and ``checkpoints/<iteration>/`` written by orbax's
``CheckpointManager``, which writes each checkpoint to a temporary folder and renames it when
complete: a killed run leaves its last whole checkpoint behind. A latest checkpoint that cannot
be read all the same (a truncated file, a disk that filled up) is reported with a warning and the
one before it is used; ``--resume`` then discards the damaged ones and retrains from there.

A checkpoint holds the ARS state with the parameters as the policy's named pytree, so that a
checkpoint of another policy shape is refused naming the layer that differs, and the optimizer
strategy's own arrays (``step_state``) as a subtree.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import orbax.checkpoint as ocp

from pixels2legs.learn import ars, hosts

CONFIG_FILE = "config.json"
CHECKPOINT_DIR = "checkpoints"


class CheckpointError(ValueError):
    """A run directory or checkpoint that cannot serve the request (one-line message)."""


def run_dir_of(path: str | Path) -> tuple[Path, int | None]:
    """(run directory, iteration or None for the latest) of a run or a checkpoint path."""
    path = Path(path)
    if path.parent.name == CHECKPOINT_DIR and path.name.isdigit():
        return path.parent.parent, int(path.name)
    return path, None


def load_config_dict(run_dir: Path) -> dict:
    config = run_dir / CONFIG_FILE
    if not run_dir.is_dir():
        raise CheckpointError(f"{run_dir} does not exist; give a run directory written by "
                              "pixels2legs.train")
    if not config.is_file():
        raise CheckpointError(f"{run_dir} is not a pixels2legs run directory (no {CONFIG_FILE})")
    return json.loads(config.read_text())


def save_config_dict(run_dir: Path, config: dict) -> None:
    if hosts.primary():  # one writer per run directory
        write_json(run_dir / CONFIG_FILE, config)


def write_json(path: Path, data: dict) -> None:
    """``data`` as JSON at ``path``, atomically (a kill leaves the old file or the new one)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(path.name + ".tmp")
    temporary.write_text(json.dumps(data, indent=2) + "\n")
    temporary.replace(path)


def manager(run_dir: Path, keep: int = 3) -> ocp.CheckpointManager:
    options = ocp.CheckpointManagerOptions(max_to_keep=keep, create=True)
    return ocp.CheckpointManager((run_dir / CHECKPOINT_DIR).absolute(), options=options)


def state_tree(state: ars.ARSState, unravel) -> dict:
    return {"params": unravel(state.theta), "trainable": state.trainable,
            "noise_scale": state.noise_scale,
            "obs": {"count": state.obs.count, "mean": state.obs.mean, "m2": state.obs.m2},
            "obs_frozen": state.obs_frozen, "key": state.key, "iteration": state.iteration,
            "horizon": state.horizon, "step_state": state.step_state}


def save(mgr: ocp.CheckpointManager, state: ars.ARSState, unravel) -> None:
    # Host arrays carry no device layout: a checkpoint of an 8-GPU run restores on a laptop.
    tree = jax.device_get(state_tree(state, unravel))
    mgr.save(int(state.iteration), args=ocp.args.StandardSave(tree), force=True)


def restore(run_dir: Path, iteration: int | None = None) -> dict:
    """The raw checkpoint tree (numpy arrays) of ``iteration``, or of the latest readable one."""
    mgr = manager(run_dir)
    steps = sorted(mgr.all_steps())
    if not steps:
        raise CheckpointError(f"{run_dir} holds no checkpoint yet")
    if iteration is not None:
        if iteration not in steps:
            raise CheckpointError(f"{run_dir} has no checkpoint {iteration}; it has "
                                  f"{', '.join(map(str, steps))}")
        return _restore_step(mgr, run_dir, iteration)
    for step in reversed(steps):
        try:
            return _restore_step(mgr, run_dir, step)
        except CheckpointError as error:
            warnings.warn(f"{error}; using the checkpoint before it", stacklevel=2)
    raise CheckpointError(f"{run_dir}: no checkpoint can be read; start a new run")


def _restore_step(mgr: ocp.CheckpointManager, run_dir: Path, step: int) -> dict:
    try:
        tree = mgr.restore(step, args=ocp.args.StandardRestore())
        tree = jax.tree.map(np.asarray, tree)
        missing = {"params", "trainable", "obs", "obs_frozen", "key", "iteration"} - set(tree)
    except Exception as error:  # orbax and tensorstore raise many kinds for a damaged file
        raise CheckpointError(f"checkpoint {step} of {run_dir} is damaged "
                              f"({type(error).__name__})") from None
    if missing:
        raise CheckpointError(f"checkpoint {step} of {run_dir} is damaged (no "
                              f"{', '.join(sorted(missing))})")
    return tree


def discard_after(run_dir: Path, iteration: int) -> None:
    """Delete the checkpoints after ``iteration`` (damaged ones a resume has passed over)."""
    mgr = manager(run_dir)
    for step in mgr.all_steps():
        if step > iteration:
            mgr.delete(step)
    mgr.close()


def check_params(saved, expected, what: str) -> None:
    """Refuse saved parameters whose layers differ from ``expected`` (a pytree of shapes)."""
    saved_paths = dict(_leaves(saved))
    expected_paths = dict(_leaves(expected))
    for path in sorted(set(saved_paths) | set(expected_paths)):
        have, want = saved_paths.get(path), expected_paths.get(path)
        if have is None or want is None or tuple(have.shape) != tuple(want.shape):
            have_text = "missing" if have is None else str(tuple(have.shape))
            want_text = "absent" if want is None else str(tuple(want.shape))
            raise CheckpointError(f"{what}: layer {path} is {have_text} in the checkpoint but "
                                  f"{want_text} in this policy")


def _leaves(tree):
    for path, leaf in jax.tree_util.tree_leaves_with_path(tree):
        yield "/".join(str(getattr(k, "key", k)) for k in path), leaf


def state_from_tree(tree: dict, ravel, max_steps: int,
                    strategy: ars.ARS | None = None) -> ars.ARSState:
    """The state of a checkpoint; one written before the horizon curriculum existed trained on
    whole episodes of ``max_steps``, one written before ``noise_scale`` at one nu everywhere.
    With ``strategy``, its step state is the saved one where the checkpoint has it (Adam's
    moments were saved as ``mu`` and ``nu`` before the strategies had a state of their own) and
    its fresh one where not; without, the saved one as it is."""
    obs = tree["obs"]
    theta = ravel(tree["params"])
    saved = tree.get("step_state", {k: tree[k] for k in ("mu", "nu") if k in tree})
    step_state = {k: jnp.asarray(v) for k, v in saved.items()}
    if strategy is not None:
        fresh = strategy.step_state(theta)
        step_state = {k: step_state[k] if k in step_state and step_state[k].shape == v.shape
                      else v for k, v in fresh.items()}
    return ars.ARSState(theta=theta, trainable=jnp.asarray(tree["trainable"]),
                        noise_scale=jnp.asarray(tree.get("noise_scale", jnp.ones(theta.shape)),
                                                jnp.float32),
                        obs=ars.RunningStats(count=jnp.asarray(obs["count"]),
                                             mean=jnp.asarray(obs["mean"]),
                                             m2=jnp.asarray(obs["m2"])),
                        obs_frozen=jnp.asarray(tree["obs_frozen"]),
                        key=jnp.asarray(tree["key"]), iteration=jnp.asarray(tree["iteration"]),
                        horizon=jnp.asarray(tree.get("horizon", max_steps), jnp.int32),
                        step_state=step_state)
