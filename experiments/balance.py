"""Whether linear balance feedback, which a linear LL can express, keeps faster trots up.

``gaits.py`` found that no open-loop trot faster than the nominal one stays up in the tasks'
worlds. The LL sees roll, pitch and their rates and adds residuals to the TG's targets, so the
simplest thing it could learn is a proportional-derivative reflex: lengthen the legs on the side
that sinks. This runs the open-loop TG at the nominal and faster settings with that reflex added,

    e_roll  = kp * roll  + kd * roll rate      (right legs +e_roll,  left legs -e_roll)
    e_pitch = kp * pitch + kd * pitch rate     (front legs +e_pitch, rear legs -e_pitch)

as leg extension (hip -e/2, knee +e, as the TG extends a leg), each residual clipped to the LL's
largest, ``policy.RESIDUAL_SCALE`` rad. Roll is positive with the left side up and pitch with the
nose down (``robot.roll_pitch``). The reflex is linear in the LL's inputs and the faster TG
parameters are a constant offset of its outputs (through the held latent command), so every
setting here is a policy the LL could hold between HL decisions. No training: a grid of gains.

    python experiments/balance.py [--tasks cliff maze] [--seconds 6] [--worlds 8] \\
        [--gaits 2.5:0.3 2.5:0.4 2.5:0.5 2.5:0.6 3:0.3 3:0.4 3:0.5 3.5:0.4] \\
        [--kp 0 0.5 1 2] [--kd 0 0.05 0.1] [--table balance] [--small]

Writes ``<table>.csv``, ``<table>.md``, ``<table>.png`` (speed against falls) and ``meta.json``
into ``experiments/results/balance/``. The signs reversed, as a check that the reflex is what
keeps the trot up: ``--gaits 2.5:0.5 --kp 0 -0.5 --kd -0.05 --table reversed``.
"""

import argparse

import jax
import jax.numpy as jnp
from common import Experiment, parser, plt
from gaits import episodes_in_worlds, summary

from pixels2legs.envs import pmtg, robot, sim, tasks
from pixels2legs.learn import policy

RIGHT_SIDE = jnp.array([1.0, -1.0, 1.0, -1.0])  # legs FR, FL, RR, RL
FRONT = jnp.array([1.0, 1.0, -1.0, -1.0])
# The least mean speed of each threshold: cliff 8 m along x in 12 s; maze traversal 5 m and goal
# finding 7.3 m (to the goal, in the maze's worlds) from the start
THRESHOLD_SPEEDS = {"cliff": {"cliff, 8.0": 8.0 / 12},
                    "maze": {"maze, 5.0": 5.0 / 12, "goal": 7.3 / 12}}


def main() -> None:
    p = parser(__doc__)
    p.add_argument("--tasks", nargs="+", default=["cliff", "maze"])
    p.add_argument("--seconds", type=float, default=6.0)
    p.add_argument("--worlds", type=int, default=8)
    p.add_argument("--gaits", nargs="+", type=gait, metavar="HZ:INTENSITY",
                   default=[(2.5, 0.3), (2.5, 0.4), (2.5, 0.5), (2.5, 0.6), (3.0, 0.3),
                            (3.0, 0.4), (3.0, 0.5), (3.5, 0.4)])
    p.add_argument("--kp", type=float, nargs="+", default=[0.0, 0.5, 1.0, 2.0])
    p.add_argument("--kd", type=float, nargs="+", default=[0.0, 0.05, 0.1])
    p.add_argument("--table", default="balance",
                   help="name of the table and figure; other names add to meta.json")
    args = p.parse_args()
    exp = Experiment("balance", args)
    seconds, worlds = (0.1, 2) if args.small else (args.seconds, args.worlds)
    gains = [(kp, kd) for kp in args.kp for kd in args.kd]
    rows = []
    for task in args.tasks:
        rows += walk_with_reflex(tasks.make(task), args.gaits, gains, seconds, worlds)
    plot(rows, exp.results / f"{args.table}.png")
    exp.add_tables({args.table: rows}, seconds=seconds, worlds=worlds)


def gait(text: str) -> tuple[float, float]:
    """A trot's ``HZ:INTENSITY`` as given on the command line (an argparse type)."""
    try:
        frequency, intensity = (float(v) for v in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not HZ:INTENSITY, e.g. 2.5:0.5") from None
    return frequency, intensity


def reflex(data, gains: jax.Array, offset=0.0) -> jax.Array:
    """The 12 motor residuals of the balance reflex with gains (kp, kd) plus a constant
    ``offset``, clipped as the LL's residuals are."""
    tilt = gains[0] * robot.roll_pitch(data) + gains[1] * robot.roll_pitch_rate(data)
    extension = tilt[0] * RIGHT_SIDE + tilt[1] * FRONT
    per_leg = jnp.stack([jnp.zeros(4), -0.5 * extension, extension], axis=-1)
    return jnp.clip(per_leg.reshape(-1) + offset, -policy.RESIDUAL_SCALE, policy.RESIDUAL_SCALE)


def walk_with_reflex(task: tasks.Task, gaits, gains, seconds: float, worlds: int) -> list[dict]:
    """Every gait with every pair of gains in the same ``worlds`` fresh worlds (one program)."""
    dt = float(task.model.opt.timestep)
    steps = max(1, round(seconds / dt))
    episodes = episodes_in_worlds(task, worlds, reflex)
    rows = []
    for frequency, intensity in gaits:
        params = pmtg.make_params(frequency, intensity, pmtg.NOMINAL["height"])
        targets = sim.pmtg_targets(params, steps, dt)
        for kp, kd in gains:
            reason, length, progress, tilt = jax.device_get(
                episodes(targets, jnp.array([kp, kd], jnp.float32)))
            rows.append({"task": task.name, "frequency_hz": frequency, "intensity": intensity,
                         "kp": kp, "kd": kd, **summary(reason, length * dt, progress, tilt)})
            print(rows[-1], flush=True)
    return rows


def plot(rows: list[dict], path) -> None:
    """Speed against the share of episodes that fell, one panel per task: open loop and reflex."""
    names = sorted({r["task"] for r in rows})
    fig, axes = plt.subplots(1, len(names), figsize=(5 * len(names), 4), squeeze=False,
                             constrained_layout=True)
    for axis, task in zip(axes[0], names):
        mine = [r for r in rows if r["task"] == task]
        for label, chosen, style in (
                ("open loop", lambda r: r["kp"] == r["kd"] == 0, dict(marker="x", c="k")),
                ("reflex, kd 0", lambda r: r["kd"] == 0 and r["kp"] != 0,
                 dict(marker="o", c="tab:blue", alpha=0.6)),
                ("reflex, kd not 0", lambda r: r["kd"] != 0,
                 dict(marker="o", c="tab:orange", alpha=0.6))):
            picked = [r for r in mine if chosen(r)]
            axis.scatter([r["fell"] for r in picked], [r["speed_m_per_s"] for r in picked],
                         label=label, **style)
        for name, speed in THRESHOLD_SPEEDS.get(task, {}).items():
            axis.axhline(speed, ls="--", lw=0.8, c="grey")
            axis.annotate(f"{name}: {speed:.2f} m/s", (1.0, speed), ha="right", va="bottom",
                          fontsize=7, color="grey")
        axis.set(title=f"{task}: trot with and without the reflex", xlabel="share fallen",
                 ylabel="mean speed (m/s)")
        axis.legend(fontsize=7, loc="lower left")
    fig.savefig(path, dpi=90)
    plt.close(fig)


if __name__ == "__main__":
    main()
