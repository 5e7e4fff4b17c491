"""How fast the open-loop trot walks in the tasks' own worlds, at other PMTG settings.

A zero LL runs the ``pmtg.NOMINAL`` trot. The cliff's threshold (a mean return of 8.0 in a 12 s
episode) needs at least 0.67 m/s along x from start to end, and goal finding needs 7.3 m in 12 s.
This runs the open-loop TG at a grid of frequencies and intensities (height as nominal) in fresh
worlds of each task, through the task's own reset, step and termination, and reports how many
episodes are still up after ``--seconds``, how they ended, and the mean speed of the task's
progress (cliff: x; maze: distance from the start). Then, on flat ground, the nominal trot and
the same trot at intensity 0.5 start from a few headings: the ground is the same in every
direction, so only the simulation's own direction dependence (its friction pyramid is aligned
with the world's axes) can tell those runs apart.
``--cone`` and ``--solver-iterations`` change the flat runs' contact model, to see how much their
balance owes to it. No policy, no training.

    python experiments/gaits.py [--tasks cliff maze] [--seconds 6] [--worlds 8] \\
        [--frequency 2 2.5 3] [--intensity 0.2 0.3 0.4 0.5] [--headings 0 0.1 0.2 0.4] \\
        [--cone pyramidal] [--solver-iterations 1] [--small]

Writes ``gaits.csv``, ``gaits.md``, ``headings.csv``, ``headings.md`` and ``meta.json`` into
``experiments/results/gaits/`` (with another contact model: ``headings-<cone>-<iterations>.*``).
"""

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from common import Experiment, parser
from mujoco import mjx

from pixels2legs.envs import pmtg, robot, sim, tasks, world
from pixels2legs.envs.world import Reason

FAST = 0.5  # the intensity of the fast trot that the flat runs set beside the nominal one


def main() -> None:
    p = parser(__doc__)
    p.add_argument("--tasks", nargs="+", default=["cliff", "maze"])
    p.add_argument("--seconds", type=float, default=6.0)
    p.add_argument("--worlds", type=int, default=8)
    p.add_argument("--frequency", type=float, nargs="+", default=[2.0, 2.5, 3.0])
    p.add_argument("--intensity", type=float, nargs="+", default=[0.2, 0.3, 0.4, 0.5])
    p.add_argument("--headings", type=float, nargs="+", default=[0.0, 0.1, 0.2, 0.4],
                   help="rad; start headings of the flat-ground runs")
    p.add_argument("--cone", choices=["pyramidal", "elliptic"], default=None,
                   help="friction cone of the flat runs alone (default: the model's)")
    p.add_argument("--solver-iterations", type=int, default=None,
                   help="solver iterations of the flat runs alone (default: the model's)")
    args = p.parse_args()
    exp = Experiment("gaits", args)
    seconds, worlds = (0.1, 2) if args.small else (args.seconds, args.worlds)
    model, name = flat_model(args.cone, args.solver_iterations)
    tables, shared = {}, {}
    if name == "headings":  # the tasks' grid runs with the tasks' own contact model
        settings = [(f, i) for f in args.frequency for i in args.intensity]
        tables["gaits"] = [{"task": task, "frequency_hz": f, "intensity": i, **result}
                           for task in args.tasks
                           for (f, i), result in zip(settings, walk(tasks.make(task), settings,
                                                                    seconds, worlds))]
        shared = {"seconds": seconds, "worlds": worlds, "nominal": pmtg.NOMINAL}
    trots = [(pmtg.NOMINAL["frequency"], i) for i in (pmtg.NOMINAL["intensity"], FAST)]
    tables[name] = on_flat(model, trots, args.headings, seconds)
    exp.add_tables(tables, **shared)


def walk(task: tasks.Task, settings, seconds: float, worlds: int) -> list[dict]:
    """Each setting's open-loop trot in the same ``worlds`` fresh worlds (one program)."""
    dt = float(task.model.opt.timestep)
    steps = max(1, round(seconds / dt))
    episodes = episodes_in_worlds(task, worlds)
    height = pmtg.NOMINAL["height"]
    rows = []
    for frequency, intensity in settings:
        targets = sim.pmtg_targets(pmtg.make_params(frequency, intensity, height), steps, dt)
        reason, length, progress, tilt = jax.device_get(episodes(targets, None))
        rows.append(summary(reason, length * dt, progress, tilt))
    return rows


def episodes_in_worlds(task: tasks.Task, worlds: int, feedback=None):
    """One jitted program ``(targets, gains) -> (reason, steps, progress, largest tilt)`` per
    world: the targets (T, 12), plus ``feedback(data, gains)`` at every step where given, in
    the same ``worlds`` fresh worlds of ``task``."""
    keys = jax.random.split(jax.random.key(0), worlds)

    @jax.jit
    def episodes(targets, gains):
        def one(key):
            def advance(state, target):
                if feedback is not None:
                    target = target + feedback(state.data, gains)
                state = task.step(state, target)
                return state, jnp.max(jnp.abs(robot.roll_pitch(state.data)))

            state, tilt = jax.lax.scan(advance, task.reset(key), targets)
            return state.metrics.reason, state.step, state.metrics.progress, jnp.max(tilt)

        return jax.vmap(one)(keys)

    return episodes


def flat_model(cone: str | None, iterations: int | None) -> tuple[mujoco.MjModel, str]:
    """The flat-ground model with its friction cone and solver iterations as asked, and the
    name of its table: ``headings``, or ``headings-<cone>-<iterations>`` for another model."""
    model = robot.load()
    if cone is None and iterations is None:
        return model, "headings"
    if cone is not None:
        model.opt.cone = getattr(mujoco.mjtCone, f"mjCONE_{cone.upper()}")
    if iterations is not None:
        model.opt.iterations = iterations
    cone_name = mujoco.mjtCone(model.opt.cone).name.removeprefix("mjCONE_").lower()
    return model, f"headings-{cone_name}-{model.opt.iterations}"


def on_flat(model: mujoco.MjModel, trots, headings, seconds: float) -> list[dict]:
    """Each (frequency, intensity) trot on flat ground from each start heading (one program):
    its largest roll and pitch, how far the trunk got from the start, and whether it stayed up."""
    mx, dt = mjx.put_model(model), float(model.opt.timestep)
    steps = max(1, round(seconds / dt))
    start = sim.standing_data(model, mx)
    yaws = jnp.asarray(headings, jnp.float32)

    @jax.jit
    def from_each_heading(targets):
        def one(yaw):
            turned = start.replace(qpos=start.qpos.at[3:7].set(world.heading_quat(yaw)))
            end, record = sim.rollout(mx, mjx.forward(mx, turned), targets)
            tilt = jnp.max(jnp.abs(record.roll_pitch), axis=0)
            return (tilt, jnp.min(record.trunk_position[:, 2]),
                    jnp.linalg.norm(robot.trunk_xy(end)))

        return jax.vmap(one)(yaws)

    rows = []
    for frequency, intensity in trots:
        params = pmtg.make_params(frequency, intensity, pmtg.NOMINAL["height"])
        tilt, lowest, distance = jax.device_get(
            from_each_heading(sim.pmtg_targets(params, steps, dt)))
        rows += [{"frequency_hz": frequency, "intensity": intensity, "heading_rad": h,
                  "max_roll_rad": round(float(t[0]), 3), "max_pitch_rad": round(float(t[1]), 3),
                  "distance_m": round(float(d), 2),
                  "stayed_up": bool(z > world.MIN_TRUNK_HEIGHT and t.max() <= world.MAX_TILT)}
                 for h, t, z, d in zip(headings, tilt, lowest, distance)]
    return rows


def summary(reason, seconds, progress, tilt) -> dict:
    up = (reason == Reason.RUNNING) | (reason == Reason.TIME_LIMIT)
    share = {name: round(float(np.mean(reason == code)), 3) for name, code in
             (("fell", Reason.FELL), ("off_cliff", Reason.OFF_CLIFF),
              ("collision", Reason.COLLISION))}
    return {"still_up": round(float(np.mean(up)), 3), **share,
            "speed_m_per_s": round(float(np.mean(progress / seconds)), 3),
            "median_max_tilt_rad": round(float(np.median(tilt)), 3)}


if __name__ == "__main__":
    main()
