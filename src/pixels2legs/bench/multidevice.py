"""Training across the devices of one host: the ``devices`` part of ``python -m pixels2legs.bench``.

Weak scaling keeps ``--directions`` per device (n devices train n times the population); strong
scaling splits the same ``--directions`` over n devices. Each row times whole ARS iterations of
the train part's config on the first n devices (``Trainer(devices=n)``). Efficiency is the
computed steps/s against n times one device's. Strong rows also compare the parameters after the
timed iterations with one device's (same seed, same population): the largest difference.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import jax
import numpy as np
from matplotlib.figure import Figure

from pixels2legs import formatting
from pixels2legs.bench import timing

SCALINGS = ("weak", "strong")


def device_counts(requested: list[int] | None) -> list[int]:
    """The device counts to time, one first (the baseline); ValueError past what JAX sees."""
    available = jax.device_count()
    counts = requested or [n for n in (1, 2, 4, 8, 16, 32) if n <= available]
    if max(counts) > available or min(counts) < 1:
        raise ValueError(f"--device-counts {' '.join(map(str, counts))}: JAX sees {available} "
                         "device(s); hide or show GPUs with CUDA_VISIBLE_DEVICES, or fake CPU "
                         "devices with XLA_FLAGS=--xla_force_host_platform_device_count=N")
    return sorted({1, *counts})


def scaling_rows(args: argparse.Namespace, scaling: str, counts: list[int]) -> list[dict]:
    rows, one_device, one_params = [], None, None
    for n in counts:
        directions = args.directions[0] * (n if scaling == "weak" else 1)
        config = timing.train_config(args.train_task[0], directions, args.train_episodes,
                                    args.train_max_steps)
        row, state = timing.timed_training(config, args.train_iterations, devices=n)
        params = np.asarray(jax.device_get(state.theta))
        if n == 1:
            one_device, one_params = row, params
        row.update(scaling=scaling, efficiency=row["computed_steps_per_s"]
                   / (n * one_device["computed_steps_per_s"]),
                   max_param_diff=(float(np.max(np.abs(params - one_params)))
                                   if scaling == "strong" else None))
        rows.append(row)
        print(f"{scaling} x {n} device(s), {directions} directions: "
              f"{formatting.rate(row['computed_steps_per_s'])} computed steps/s, efficiency "
              f"{row['efficiency']:.0%}", flush=True)
    return rows


def devices_table(rows: list[dict]) -> str:
    def cells(r):
        diff = "n/a" if r["max_param_diff"] is None else f"{r['max_param_diff']:.1e}"
        return [r["scaling"], r["devices"], r["directions"], r["batch"],
                formatting.rate(r["env_steps_per_s"]), formatting.rate(r["computed_steps_per_s"]),
                f"{r['efficiency']:.0%}", f"{r['compile_s']:.1f}", diff]

    return formatting.markdown_table(["scaling", "devices", "directions", "batch",
                                 "lived env steps/s", "computed steps/s", "efficiency",
                                 "compile (s)", "max |params - 1 device|"],
                                [cells(r) for r in rows])


def plot_devices(rows: list[dict], path: Path) -> None:
    """Computed steps/s and efficiency against the number of devices, weak and strong."""
    fig = Figure(figsize=(10, 4), constrained_layout=True)
    speed, share = fig.subplots(1, 2)
    for scaling, marker in zip(SCALINGS, "os"):
        mine = [r for r in rows if r["scaling"] == scaling]
        if not mine:
            continue
        counts = [r["devices"] for r in mine]
        line, = speed.plot(counts, [r["computed_steps_per_s"] for r in mine], marker + "-",
                           label=f"{scaling} ({mine[0]['directions']} directions at 1)")
        speed.plot(counts, [n * mine[0]["computed_steps_per_s"] for n in counts], ":",
                   color=line.get_color(), label=f"{scaling}: ideal")
        share.plot(counts, [r["efficiency"] for r in mine], marker + "-", label=scaling)
    speed.set(xscale="log", yscale="log", xlabel="devices", ylabel="computed env steps per second")
    share.set(xscale="log", xlabel="devices", ylabel="efficiency", ylim=(0, 1.1))
    for axis in (speed, share):
        axis.set_xticks(sorted({r["devices"] for r in rows}), minor=False)
        axis.set_xticklabels([str(n) for n in sorted({r["devices"] for r in rows})])
        axis.grid(alpha=0.3)
        axis.legend(fontsize=8)
    fig.suptitle(f"{timing.device_name()} x {max(r['devices'] for r in rows)}")
    fig.savefig(path, dpi=90)


def run_devices(args: argparse.Namespace) -> None:
    counts = device_counts(args.device_counts)
    rows = []
    for scaling in args.scaling:
        rows += scaling_rows(args, scaling, counts)
        timing.write_results(args.out, "devices", rows, devices_table(rows))
    plot_devices(rows, args.out / "devices.png")
    print(devices_table(rows))
