"""What the benchmark parts share: the device's name, the default training config at another
population, timed training iterations, and writing a part's rows (JSON and a markdown table)."""

from __future__ import annotations

import dataclasses
import json
import platform
import sys
import time
from datetime import date
from pathlib import Path

import jax

from pixels2legs.learn import ars, progress, rollout, trainer, xla_options


def device_name() -> str:
    device = jax.devices()[0]
    return getattr(device, "device_kind", device.platform)


def train_config(name: str, directions: int, episodes: int, max_steps: int,
                 schedule: rollout.Schedule = rollout.Schedule()) -> trainer.TrainConfig:
    """The default training config at another population and episode length."""
    ars_config = dataclasses.replace(trainer.TrainConfig().ars, directions=directions,
                                     top=max(1, directions // 2), episodes=episodes)
    return trainer.TrainConfig(task=name, ars=ars_config, max_steps=max_steps,
                               schedule=schedule)


def timed_training(config: trainer.TrainConfig, iterations: int, devices: int | None = None,
                   xla: str = xla_options.DEFAULT) -> tuple[dict, ars.ARSState]:
    """``iterations`` timed ARS iterations from the config's seed on the first ``devices``
    devices (all by default), compiled with XLA option set ``xla``: the row of the train part,
    and the state they end in."""
    program = trainer.trainer_for(config, devices, xla)
    state = program.initial_state(config.seed)
    compiled = program.compiled(state)
    seconds, lived, computed, decisions = [], [], [], []
    for _ in range(iterations):
        began = time.perf_counter()
        state, log = compiled(state)
        log = jax.device_get(log)
        seconds.append(time.perf_counter() - began)
        lived.append(int(log.env_steps))
        computed.append(int(log.computed_steps))
        decisions.append(float(log.mean_decisions) * program.envs)
    return {"task": config.task, "directions": config.ars.directions, "batch": program.envs,
            "xla": xla, "unroll": config.schedule.unroll,
            "devices": program.mesh.size, "compile_s": program.compile_seconds,
            "iteration_s": seconds,
            "env_steps_per_s": sum(lived) / sum(seconds),
            "computed_steps_per_s": sum(computed) / sum(seconds),
            "mean_length": sum(lived) / (iterations * program.envs),
            "steps_per_decision": sum(lived) / max(sum(decisions), 1.0),
            "peak_device_bytes": progress.peak_device_bytes()}, state


def write_results(out: Path, part: str, rows: list[dict], table: str) -> None:
    out.mkdir(parents=True, exist_ok=True)
    meta = {"part": part, "device": device_name(), "date": date.today().isoformat(),
            "python": platform.python_version(), "versions": progress.library_versions(),
            "command": sys.argv}
    (out / f"{part}.json").write_text(json.dumps({**meta, "rows": rows}, indent=2))
    (out / f"{part}.md").write_text(f"{meta['device']}, {meta['date']}\n\n{table}\n")
