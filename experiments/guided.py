"""How far the cliff's policy class gets with privileged steering: a hand-made HL.

``balance.py`` found a trot (2.5 Hz, intensity 0.5, with the balance reflex) that falls in no
world at 0.66 m/s but leaves the walkway, and ``steering.py`` found constant residual offsets
that turn it on flat ground. This closes the loop as an HL would: every ``period`` LL steps (50
is the HL's shortest duration) it reads the trunk's heading against the walkway ahead (from the
world's boxes: what the real HL has only through its depth image) and holds one of three
offsets on top of the reflex: turn right, go on, turn left. Each is a constant plus a linear map
of the LL's inputs, so an LL could hold it under a latent command. The return on the cliff's own
reward in fresh worlds is what this steering earns with perfect perception, next to the same
trot held straight (``none/none/none``) and the same offsets with their signs swapped (a check
that they steer). No training.

    python experiments/guided.py [--gait 2.5:0.5] [--reflex 0.5 0.05] [--worlds 32] \\
        [--controllers none/none/none abduction:lr:-0.1/none/hip:lr:0.1 ...] \\
        [--periods 50 100] [--table guided] [--small]

A controller is ``RIGHT/STRAIGHT/LEFT``, each offset ``JOINT:PATTERN:SIZE`` (pattern ``lr``
left legs + / right legs -, ``all``, ``fr`` front + / rear -, as in ``steering.py``) or
``none``. Writes ``<table>.csv``, ``<table>.md`` (one row per controller and period: return,
falls, leaving the walkway, and speed as progress over the whole episode time),
``<table>.png`` (the straight trot's and the best controller's paths over the walkways of the
first worlds) and ``meta.json`` into ``experiments/results/guided/``. The nominal trot, open
loop, with its own flat-ground turns:
``--gait 2.5:0.3 --reflex 0 0 --controllers none/none/none hip:fr:0.1/none/abduction:fr:-0.1
hip:fr:0.05/none/abduction:fr:-0.05 hip:fr:-0.05/none/abduction:fr:0.05 --table nominal``.
"""

import argparse

import jax
import jax.numpy as jnp
import numpy as np
from balance import THRESHOLD_SPEEDS, gait, reflex
from common import Experiment, parser, plt
from gaits import summary
from steering import PATTERNS, offset

from pixels2legs.apps import show
from pixels2legs.envs import pmtg, robot, sim, tasks

PATTERN_NAMES = dict(zip(("lr", "all", "fr"), PATTERNS))
STRAIGHT = "none/none/none"
LOOKAHEAD = 0.6  # m ahead of the trunk where the walkway's direction is read
DEADBAND = 0.05  # rad of heading error within which the controller goes straight
PATH_EVERY = 50  # LL steps between the recorded points of a path


def main() -> None:
    p = parser(__doc__)
    p.add_argument("--gait", type=gait, default=(2.5, 0.5), metavar="HZ:INTENSITY")
    p.add_argument("--reflex", type=float, nargs=2, default=[0.5, 0.05], metavar=("KP", "KD"))
    p.add_argument("--controllers", nargs="+", type=controller, metavar="RIGHT/STRAIGHT/LEFT",
                   default=[STRAIGHT, "abduction:lr:-0.1/none/hip:lr:0.1",
                            "abduction:lr:-0.05/none/hip:lr:0.05",
                            "abduction:lr:0.05/none/hip:lr:-0.05",
                            "hip:lr:-0.05/none/hip:lr:0.05", "hip:lr:0.05/none/hip:lr:-0.05"])
    p.add_argument("--periods", type=int, nargs="+", default=[50, 100],
                   help="LL steps between decisions")
    p.add_argument("--worlds", type=int, default=32)
    p.add_argument("--table", default="guided")
    args = p.parse_args()
    exp = Experiment("guided", args)
    task = tasks.make("cliff")
    worlds, steps = (2, 100) if args.small else (args.worlds, task.max_steps)
    dt = float(task.model.opt.timestep)
    params = pmtg.make_params(*args.gait, pmtg.NOMINAL["height"])
    targets = sim.pmtg_targets(params, steps, dt)
    run, gains = guided_episodes(task, worlds), jnp.asarray(args.reflex, jnp.float32)
    rows, results = [], {}
    for name in args.controllers:
        offsets = jnp.asarray(np.stack([turn(t) for t in name.split("/")]), jnp.float32)
        for period in [args.periods[0]] if name == STRAIGHT else args.periods:
            result = jax.device_get(run(targets, gains, offsets, period))
            rows.append({"controller": name, "period": period,
                         **controller_row(result, steps * dt)})
            results[(name, period)] = result
            print(rows[-1], flush=True)
    plot_paths(task, shown(rows, results), exp.results / f"{args.table}.png",
               worlds=min(worlds, 6))
    exp.add_tables({args.table: rows}, worlds=worlds, seconds=steps * dt,
                   lookahead_m=LOOKAHEAD, deadband_rad=DEADBAND)


def controller(text: str) -> str:
    """A ``RIGHT/STRAIGHT/LEFT`` controller, checked (an argparse type)."""
    parts = text.split("/")
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"{text!r} is not RIGHT/STRAIGHT/LEFT, e.g. {STRAIGHT}")
    for part in parts:
        turn(part)
    return text


def shown(rows: list[dict], results: dict) -> dict:
    """The straight trot's and the best other controller's results, by label."""
    picked = {"straight": next((k for k in results if k[0] == STRAIGHT), None)}
    others = [r for r in rows if r["controller"] != STRAIGHT]
    if others:
        best = max(others, key=lambda r: r["mean_return"])
        picked[f"{best['controller']}, every {best['period']} steps"] = (best["controller"],
                                                                          best["period"])
    return {label: results[key] for label, key in picked.items() if key is not None}


def turn(text: str) -> tuple:
    """An offset ``JOINT:PATTERN:SIZE`` or ``none`` as its 12 motor residuals; a malformed one
    raises argparse's error for ``controller``."""
    if text == "none":
        return tuple(offset("none", "", 0.0))
    try:
        joint, pattern, size = text.split(":")
        return tuple(offset(joint, PATTERN_NAMES[pattern], float(size)))
    except (ValueError, KeyError):
        raise argparse.ArgumentTypeError(
            f"{text!r} is not none or JOINT:PATTERN:SIZE with a joint of "
            f"{', '.join(robot.LEG_JOINTS)} and a pattern of {', '.join(PATTERN_NAMES)}, "
            "e.g. hip:lr:0.1") from None


def heading_error(task, state) -> jax.Array:
    """Heading (rad) towards the walkway's centre line ahead, less the trunk's heading."""
    xy, yaw = robot.trunk_xy(state.data), robot.trunk_yaw(state.data)
    centre, box_yaw = task.walkway_boxes(state.world)
    ahead = xy + LOOKAHEAD * jnp.array([jnp.cos(yaw), jnp.sin(yaw)])
    nearest = jnp.argmin(jnp.sum((centre - ahead) ** 2, axis=-1))
    d = xy - centre[nearest]
    left_of_centre = -d[0] * jnp.sin(box_yaw[nearest]) + d[1] * jnp.cos(box_yaw[nearest])
    wanted = box_yaw[nearest] - jnp.arctan2(left_of_centre, LOOKAHEAD)
    return jnp.arctan2(jnp.sin(wanted - yaw), jnp.cos(wanted - yaw))


def guided_episodes(task, worlds: int):
    """One jitted program ``(targets, gains, offsets (3, 12), period) -> per-world results``:
    the trot plus the reflex plus the offset (right, straight, left) chosen every ``period``
    steps."""
    keys = jax.random.split(jax.random.key(0), worlds)

    @jax.jit
    def episodes(targets, gains, offsets, period):
        def one(key):
            def advance(carry, step_target):
                state, choice, episode_return = carry
                step, target = step_target
                error = heading_error(task, state)
                decided = jnp.where(error < -DEADBAND, 0, jnp.where(error > DEADBAND, 2, 1))
                choice = jnp.where(step % period == 0, decided, choice)
                state = task.step(state, target + reflex(state.data, gains, offsets[choice]))
                tilt = jnp.max(jnp.abs(robot.roll_pitch(state.data)))
                return (state, choice, episode_return + state.reward), (robot.trunk_xy(
                    state.data), tilt)

            count = targets.shape[0]
            start = (task.reset(key), jnp.int32(1), jnp.float32(0.0))
            (state, _, episode_return), (xy, tilt) = jax.lax.scan(
                advance, start, (jnp.arange(count), targets))
            return {"reason": state.metrics.reason, "progress": state.metrics.progress,
                    "tilt": jnp.max(tilt), "return": episode_return, "path": xy[::PATH_EVERY],
                    "world": state.world}

        return jax.vmap(one)(keys)

    return episodes


def controller_row(result: dict, seconds: float) -> dict:
    """A controller's mean return and outcomes over the worlds (speed over the whole episode)."""
    returns = result["return"]
    return {"mean_return": round(float(np.mean(returns)), 3),
            "std_return": round(float(np.std(returns)), 3),
            "worlds_at_8": round(float(np.mean(returns >= 8.0)), 3),
            **summary(result["reason"], seconds, result["progress"], result["tilt"])}


def plot_paths(task, results: dict, path, worlds: int) -> None:
    """Each controller's trunk path over the walkway, in the first worlds."""
    fig, axes = plt.subplots(worlds, 1, figsize=(9, 1.6 * worlds), squeeze=False, sharex=True,
                             constrained_layout=True)
    world = next(iter(results.values()))["world"]  # the same worlds for every controller
    for i, axis in enumerate(axes[:, 0]):
        show.draw_world(axis, task, jax.tree.map(lambda x, i=i: np.asarray(x)[i], world))
        for (name, result), colour in zip(results.items(), ("tab:blue", "tab:orange")):
            axis.plot(*result["path"][i].T, c=colour, lw=1.2, label=name)
        axis.set(ylabel="y (m)", aspect="equal", xlim=(-0.5, 12.5))
    axes[0, 0].legend(fontsize=7, loc="upper left")
    axes[0, 0].set_title(f"walkway (sand) and trunk paths; a return of 8.0 needs x "
                         f"past {THRESHOLD_SPEEDS['cliff']['cliff, 8.0'] * 12:.0f} m")
    axes[-1, 0].set_xlabel("x (m)")
    fig.savefig(path, dpi=90)
    plt.close(fig)


if __name__ == "__main__":
    main()
