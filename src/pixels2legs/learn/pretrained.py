"""Trained policies shipped with the package, by task name: ``pretrained.load("cliff")``.

A shipped policy is two files in ``pixels2legs/policies/``: ``<name>.npz`` (the parameters by
layer path, the observation statistics and which of them stay fixed in training) and
``<name>.json`` (the training config and the record: command, card, minutes, evaluation). The
command-line tools take a shipped policy where they take a checkpoint, by its bare name
(``python -m pixels2legs.evaluate cliff``); a path that exists wins over a name. ``export``
writes one from a run's checkpoint.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np

from pixels2legs.learn import ars, checkpoints
from pixels2legs.learn.trainer import TrainConfig

POLICIES_DIR = Path(__file__).resolve().parents[1] / "policies"  # pixels2legs/policies
SEPARATOR = "/"  # between the keys of a layer path in the .npz
FROZEN_KEY = f"obs{SEPARATOR}frozen"


@dataclasses.dataclass(frozen=True)
class Pretrained:
    name: str
    config: TrainConfig
    params: dict  # the policy's pytree of numpy arrays
    obs: ars.RunningStats
    iteration: int
    record: dict  # how it was trained and how it scored
    obs_frozen: np.ndarray  # (dim,) bool: statistics a run --init-from it keeps fixed

    @property
    def normalizer(self) -> ars.Normalizer:
        return ars.normalizer(self.obs)


def names(folder: Path | None = None) -> list[str]:
    return sorted(p.stem for p in (folder or POLICIES_DIR).glob("*.json"))


def is_shipped(text: str | Path, folder: Path | None = None) -> bool:
    """Whether ``text`` names a shipped policy (and no file or folder of that name exists)."""
    return not Path(text).exists() and str(text) in names(folder)


def load(name: str, folder: Path | None = None) -> Pretrained:
    """The shipped policy ``name``; ValueError naming the shipped ones if there is none."""
    folder = folder or POLICIES_DIR
    if name not in names(folder):
        raise ValueError(f"no shipped policy {name!r}; the package has "
                         f"{', '.join(names(folder)) or 'none'}")
    meta = json.loads((folder / f"{name}.json").read_text())
    with np.load(folder / f"{name}.npz") as arrays:
        flat = {key: arrays[key] for key in arrays.files}
    obs = ars.RunningStats(*(flat.pop(f"obs{SEPARATOR}{k}") for k in ("count", "mean", "m2")))
    frozen = flat.pop(FROZEN_KEY, np.zeros(np.shape(obs.mean), bool))  # older files: none
    return Pretrained(name=name, config=TrainConfig.from_dict(meta["config"]),
                      params=_unflatten(flat), obs=obs, iteration=int(meta["iteration"]),
                      record=meta["record"], obs_frozen=np.asarray(frozen, bool))


def export(checkpoint: str | Path, name: str, record: dict,
           folder: Path | None = None) -> Path:
    """Write the policy of ``checkpoint`` (a run directory or one of its checkpoints) as the
    shipped policy ``name`` with its ``record``; returns the .json path."""
    run_dir, iteration = checkpoints.run_dir_of(checkpoint)
    config = checkpoints.load_config_dict(run_dir)
    tree = checkpoints.restore(run_dir, iteration)
    flat = {SEPARATOR.join(path): np.asarray(leaf) for path, leaf in _flatten(tree["params"])}
    flat.update({f"obs{SEPARATOR}{k}": np.asarray(tree["obs"][k])
                 for k in ("count", "mean", "m2")})
    flat[FROZEN_KEY] = np.asarray(tree["obs_frozen"], bool)
    folder = folder or POLICIES_DIR
    folder.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(folder / f"{name}.npz", **flat)
    meta = {"config": config, "iteration": int(tree["iteration"]), "record": record}
    checkpoints.write_json(folder / f"{name}.json", meta)
    return folder / f"{name}.json"


def _flatten(tree: dict, prefix: tuple = ()):
    for key, value in tree.items():
        if isinstance(value, dict):
            yield from _flatten(value, prefix + (key,))
        else:
            yield prefix + (key,), value


def _unflatten(flat: dict) -> dict:
    tree: dict = {}
    for path, value in flat.items():
        *parents, leaf = path.split(SEPARATOR)
        node = tree
        for key in parents:
            node = node.setdefault(key, {})
        node[leaf] = value
    return tree
