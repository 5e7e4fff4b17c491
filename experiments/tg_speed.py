"""How fast does the trajectory generator alone carry the Laikago? Open-loop trots at fixed PMTG
parameters (no policy, no residuals) over a grid, each from standing for ``--seconds``.

    python experiments/tg_speed.py --seconds 12

Prints one JSON line per setting: the mean forward speed over the whole run and over its second
half, the sideways drift, the heading's change over the first second and its rate over the run,
and when the trunk fell (below 0.25 m; -1 where it never did). It asks whether the gait's
open-loop speed, not the learned LL, is what caps goal finding. ``--turn`` sets the TG's turning
swing (``pmtg``'s fourth parameter, not the paper's):

    python experiments/tg_speed.py --seconds 3 --frequency 2.5 --intensity 0.2 0.3 --turn -1 1
"""

from __future__ import annotations

import argparse
import itertools
import json

import jax
import jax.numpy as jnp
import numpy as np

from pixels2legs.envs import pmtg, robot, sim
from pixels2legs.envs._quiet_mjx import mjx

FALLEN_HEIGHT = 0.25  # m of trunk height


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=12.0)
    parser.add_argument("--frequency", type=float, nargs="+", default=[2.0, 2.25, 2.5, 2.75])
    parser.add_argument("--intensity", type=float, nargs="+",
                        default=[0.3, 0.4, 0.45, 0.5, 0.55, 0.6])
    parser.add_argument("--height", type=float, nargs="+", default=[-0.2, -0.1])
    parser.add_argument("--turn", type=float, nargs="+", default=[0.0])
    return parser.parse_args(argv)


def rollouts(settings: list[tuple[float, ...]], seconds: float):
    """Trajectories (leading axis S) of one open-loop trot per setting, in one vmapped scan."""
    model = robot.load()
    mx = mjx.put_model(model)
    dt = float(model.opt.timestep)
    num_steps = round(seconds / dt)
    columns = [jnp.array([s[i] for s in settings]) for i in range(pmtg.NUM_PARAMS)]
    targets = jax.vmap(lambda p: sim.pmtg_targets(p, num_steps, dt))(pmtg.PMTGParams(*columns))
    start = sim.standing_data(model, mx)
    _, trajectory = jax.jit(jax.vmap(lambda t: sim.rollout(mx, start, t)))(targets)
    return jax.tree.map(np.asarray, trajectory), dt


def summary(setting, position: np.ndarray, yaw: np.ndarray, dt: float) -> dict:
    steps, half = len(position), len(position) // 2
    fallen = position[:, 2] < FALLEN_HEIGHT
    late = (position[-1, :2] - position[half, :2]) / ((steps - half) * dt)
    heading = np.unwrap(yaw)
    first = min(steps, round(1.0 / dt)) - 1
    return {**dict(zip(pmtg.PARAM_NAMES, setting)),
            "speed": round(float((position[-1, 0] - position[0, 0]) / (steps * dt)), 3),
            "speed_late": round(float(late[0]), 3), "drift_late": round(float(late[1]), 3),
            "yaw_1s": round(float(heading[first] - heading[0]), 2),
            "yaw_rate": round(float((heading[-1] - heading[0]) / (steps * dt)), 2),
            "fell_s": round(float(np.argmax(fallen) * dt), 2) if fallen.any() else -1}


def main(argv=None) -> None:
    args = parse_args(argv)
    settings = list(itertools.product(args.frequency, args.intensity, args.height, args.turn))
    try:
        for setting in settings:
            pmtg.make_params(*setting)  # its one-line error names a value out of range
    except ValueError as error:
        raise SystemExit(str(error)) from None
    trajectory, dt = rollouts(settings, args.seconds)
    for setting, path, yaw in zip(settings, trajectory.trunk_position, trajectory.yaw):
        print(json.dumps(summary(setting, path, yaw, dt)), flush=True)


if __name__ == "__main__":
    main()
