"""``python -m pixels2legs.demo``: an open-loop PMTG trot of the Laikago in MJX.

Prints how far and how steadily the robot went, and writes a PNG with the top view of the trunk
path and the 12 joint-angle traces (measured and commanded).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import jax
import numpy as np
from matplotlib.figure import Figure

from pixels2legs.envs import pmtg, robot, sim
from pixels2legs.envs._quiet_mjx import mjx


# The documented open-loop trot: it walks forward about 1.2 m in 3 s in MJX (tests/test_physics.py).
TROT = pmtg.NOMINAL


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m pixels2legs.demo", description=__doc__)
    parser.add_argument("--steps", type=int, default=1500, help="physics steps of 2 ms")
    for name, value in TROT.items():
        low, high = pmtg.RANGES[name]
        parser.add_argument(f"--{name}", type=float, default=value, help=f"in [{low}, {high}]")
    parser.add_argument("--out", type=Path, default=Path("demo-output"),
                        help="folder for the PNG (default: demo-output/, which git ignores)")
    args = parser.parse_args(argv)
    if args.steps < 1:
        parser.error(f"--steps must be at least 1, got {args.steps}")
    try:
        args.params = pmtg.make_params(args.frequency, args.intensity, args.height)
    except ValueError as err:
        parser.error(str(err))
    return args


def run_trot(params: pmtg.PMTGParams, num_steps: int):
    """Roll the trot out from the standing pose; returns (targets, trajectory, dt) as numpy."""
    model = robot.load()
    mx = mjx.put_model(model)
    targets = sim.pmtg_targets(params, num_steps, float(model.opt.timestep))
    _, trajectory = sim.rollout_jit(mx, sim.standing_data(model, mx), targets)
    trajectory = jax.tree.map(np.asarray, trajectory)
    return np.asarray(targets), trajectory, float(model.opt.timestep)


def summary(trajectory: sim.Trajectory, dt: float) -> str:
    position = trajectory.trunk_position
    seconds = len(position) * dt
    forward = position[-1, 0] - position[0, 0]
    tilt = np.abs(trajectory.roll_pitch).max(axis=0)
    return (f"trotted {seconds:.2f} s: forward {forward:+.3f} m ({forward / seconds:.2f} m/s), "
            f"sideways {position[-1, 1]:+.3f} m, trunk height {position[:, 2].min():.3f}.."
            f"{position[:, 2].max():.3f} m, max |roll| {tilt[0]:.3f} rad, "
            f"max |pitch| {tilt[1]:.3f} rad")


def plot(targets: np.ndarray, trajectory: sim.Trajectory, dt: float, path: Path) -> None:
    fig = Figure(figsize=(15, 8), constrained_layout=True)
    grid = fig.add_gridspec(3, 5)
    top = fig.add_subplot(grid[0:2, 0:2])
    xy = trajectory.trunk_position[:, :2]
    top.plot(xy[:, 0], xy[:, 1], color="tab:blue")
    top.plot(*xy[0], "go", label="start")
    top.plot(*xy[-1], "rs", label="end")
    top.set(xlabel="x (m)", ylabel="y (m)", title="trunk path, top view", aspect="equal")
    top.legend()
    time_s = np.arange(len(targets)) * dt
    trunk = fig.add_subplot(grid[2, 0:2])
    trunk.plot(time_s, trajectory.trunk_position[:, 2], label="height (m)")
    trunk.plot(time_s, trajectory.roll_pitch[:, 0], label="roll (rad)")
    trunk.plot(time_s, trajectory.roll_pitch[:, 1], label="pitch (rad)")
    trunk.set(xlabel="time (s)", title="trunk")
    trunk.legend(loc="center right", fontsize="small")
    for j, joint in enumerate(robot.LEG_JOINTS):
        axis = fig.add_subplot(grid[j, 2:])
        for k, leg in enumerate(robot.LEGS):
            index = 3 * k + j
            line, = axis.plot(time_s, trajectory.motor_angles[:, index], label=leg)
            axis.plot(time_s, targets[:, index], "--", color=line.get_color(), linewidth=0.8)
        axis.set(ylabel=f"{joint} (rad)")
        axis.legend(loc="upper right", ncol=4, fontsize="small")
    axis.set(xlabel="time (s); solid: measured, dashed: commanded")
    fig.savefig(path, dpi=80)


def main(argv=None) -> Path:
    args = parse_args(argv)
    p = args.params
    print(f"open-loop PMTG trot: frequency {float(p.frequency):g} Hz, intensity "
          f"{float(p.intensity):g}, height {float(p.height):g} rad, {args.steps} steps "
          f"on {jax.devices()[0].platform} (the first run compiles: about a minute on a CPU)",
          flush=True)
    start = time.perf_counter()
    targets, trajectory, dt = run_trot(args.params, args.steps)
    print(summary(trajectory, dt) + f" [{time.perf_counter() - start:.1f} s wall]")
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "trot.png"
    plot(targets, trajectory, dt, path)
    print(f"wrote {path}")
    return path


if __name__ == "__main__":
    main()
