"""Can a linear LL steer the trot? Constant offsets on the motor targets, on flat ground.

The LL is one linear layer, so a latent command held for a while adds a constant to its outputs:
to the PMTG parameters (frequency, intensity and height, the same for every leg, which cannot
turn the robot) and to the 12 motor residuals. This adds constant residuals of a few patterns
(left legs against right, all legs, front against rear) on each joint to the nominal open-loop
trot, and measures after ``--seconds`` how far the heading turned, how far the trunk went
along the start heading, and whether the robot stayed up (never lost its balance by the tasks'
own rule, ``world.lost_balance``: trunk height and tilt). No training, MJX on flat ground.
``--gait`` runs another trot instead of the nominal one, and ``--reflex KP KD`` adds the balance
reflex of ``balance.py`` to it (with the offsets: both are what a linear LL could hold).

    python experiments/steering.py [--seconds 4] [--offsets -0.25 -0.1 0.1 0.25] \\
        [--gait 2.5:0.3] [--reflex 0 0] [--small]

Writes ``steering.csv``, ``steering.md`` and ``meta.json`` into
``experiments/results/steering/``; another gait or reflex writes
``steering-<hz>-<intensity>-reflex-<kp>-<kd>.*``.
"""

import math

import jax
import jax.numpy as jnp
import numpy as np
from balance import gait, reflex
from common import Experiment, parser
from mujoco import mjx

from pixels2legs.envs import pmtg, robot, sim, world
from pixels2legs.learn import policy

PATTERNS = {"left + / right -": (-1, 1, -1, 1),  # legs FR, FL, RR, RL
            "all legs": (1, 1, 1, 1),
            "front + / rear -": (1, 1, -1, -1)}


def main() -> None:
    p = parser(__doc__)
    p.add_argument("--seconds", type=float, default=4.0)
    p.add_argument("--offsets", type=float, nargs="+", default=[-0.25, -0.1, 0.1, 0.25],
                   help="rad; the LL's largest residual is policy.RESIDUAL_SCALE")
    p.add_argument("--gait", type=gait, metavar="HZ:INTENSITY",
                   default=(pmtg.NOMINAL["frequency"], pmtg.NOMINAL["intensity"]),
                   help="the trot (height as nominal)")
    p.add_argument("--reflex", type=float, nargs=2, default=[0.0, 0.0], metavar=("KP", "KD"),
                   help="gains of balance.py's reflex, added to every case")
    args = p.parse_args()
    exp = Experiment("steering", args)
    seconds = 0.2 if args.small else args.seconds
    frequency, intensity = args.gait
    trot = pmtg.make_params(frequency, intensity, pmtg.NOMINAL["height"])
    cases = [("none", "", 0.0)] + [(joint, pattern, size) for joint in robot.LEG_JOINTS
                                   for pattern in PATTERNS for size in args.offsets]
    rows = [{"joint": joint, "pattern": pattern, "offset_rad": size, **result}
            for (joint, pattern, size), result in zip(cases, walk(cases, seconds, trot,
                                                                  args.reflex))]
    exp.add_tables({table_name(frequency, intensity, args.reflex): rows}, seconds=seconds,
                   residual_scale=policy.RESIDUAL_SCALE)


def table_name(frequency: float, intensity: float, gains) -> str:
    if (frequency, intensity) == (pmtg.NOMINAL["frequency"], pmtg.NOMINAL["intensity"]) \
            and not any(gains):
        return "steering"
    return f"steering-{frequency:g}-{intensity:g}-reflex-{gains[0]:g}-{gains[1]:g}"


def offset(joint: str, pattern: str, size: float) -> np.ndarray:
    """The 12 motor offsets (documented order) of one case."""
    out = np.zeros(robot.NUM_MOTORS)
    if joint != "none":
        column = robot.LEG_JOINTS.index(joint)
        for leg, sign in enumerate(PATTERNS[pattern]):
            out[leg * len(robot.LEG_JOINTS) + column] = sign * size
    return out


def walk(cases, seconds: float, gait: pmtg.PMTGParams, gains) -> list[dict]:
    """Every case's trot (with the reflex's ``gains``) from the standing pose, one vmapped MJX
    rollout."""
    model = robot.load()
    mx, dt = mjx.put_model(model), float(model.opt.timestep)
    steps = max(1, round(seconds / dt))
    trot = sim.pmtg_targets(gait, steps, dt)
    offsets = jnp.asarray(np.stack([offset(*case) for case in cases]), jnp.float32)
    start = sim.standing_data(model, mx)
    gains = jnp.asarray(gains, jnp.float32)

    def one(extra):
        def physics_step(data, target):
            data = mjx.step(mx, data.replace(ctrl=target + reflex(data, gains, extra)))
            return data, world.lost_balance(data)

        data, lost = jax.lax.scan(physics_step, start, trot)
        return robot.trunk_xy(data), robot.trunk_yaw(data), jnp.any(lost)

    xy, yaw, fell = jax.device_get(jax.jit(jax.vmap(one))(offsets))
    return [{"turned_deg": round(math.degrees(float(y)), 1), "forward_m": round(float(p[0]), 2),
             "sideways_m": round(float(p[1]), 2), "stayed_up": not bool(f)}
            for p, y, f in zip(xy, yaw, fell)]


if __name__ == "__main__":
    main()
