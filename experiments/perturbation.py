"""How much ARS's own perturbations hurt a policy: the unperturbed policy against the population.

ARS scores theta +- nu delta; when those perturbed policies mostly fall, the returns that ARS
compares say more about falling than about the task. This runs a fresh policy on the same worlds
unperturbed and with noise ``nu`` on the LL only, the HL only and both, under two observation
normalizers: the identity of the first iteration and one fitted to the unperturbed policy's own
episodes (what every later iteration uses). ``twin_gap`` is the mean |r+ - r-| of each
direction's antithetic twins on their shared world: the signal ARS steps on.
``--ll-command-init STD`` starts the LL's command weights at that std (zero by default, as the
paper), so that the HL's noise reaches the legs. No training.

    python experiments/perturbation.py [--task cliff] [--max-steps 1000] \\
        [--noise 0.005 0.01 0.02 0.05] [--directions 32] [--ll-command-init STD] [--small]

Writes ``<task>.csv``, ``<task>.md`` and ``meta.json`` into ``experiments/results/perturbation/``
(``<task>-command-<STD>.*`` with ``--ll-command-init``).
"""

import jax
import jax.numpy as jnp
import numpy as np
from common import Experiment, parser

from pixels2legs.learn.evaluation import summarize
from pixels2legs.learn import ars, policy
from pixels2legs.learn.trainer import TrainConfig, trainer_for

PARTS = ("LL", "HL", "all")
SHOWN = ("mean_return", "twin_gap", "fall_rate", "off_cliff_rate", "collision_rate", "success_rate")


def main() -> None:
    p = parser(__doc__)
    p.add_argument("--task", default="cliff")
    p.add_argument("--max-steps", type=int, default=1000)
    p.add_argument("--noise", type=float, nargs="+", default=[0.005, 0.01, 0.02, 0.05])
    p.add_argument("--directions", type=int, default=32)
    p.add_argument("--ll-command-init", type=float, default=0.0, metavar="STD")
    args = p.parse_args()
    exp = Experiment("perturbation", args)
    steps, directions = (100, 2) if args.small else (args.max_steps, args.directions)
    config = TrainConfig(task=args.task, max_steps=steps,
                         policy=policy.PolicyConfig(ll_command_init=args.ll_command_init),
                         ars=ars.ARSConfig(directions=directions, top=directions, episodes=1))
    rows, fitted_std = measure(config, args.noise)
    name = args.task + (f"-command-{args.ll_command_init:g}" if args.ll_command_init else "")
    exp.table(name, rows)
    exp.finish_entries({name: {"max_steps": steps, "directions": directions, "rows": rows,
                            "fitted_std": fitted_std}})


def measure(config: TrainConfig, noises: list[float]) -> tuple[list[dict], list[float]]:
    """One row per (part, noise, normalizer), the unperturbed policy's first; and the fitted
    normalizer's std per input (task inputs, roll, pitch, their rates, motor angles, TG)."""
    trainer = trainer_for(config)
    state = trainer.initial_state(config.seed)
    n, directions = state.theta.shape[0], config.ars.directions
    episodes = jax.jit(lambda pop, norm, keys: trainer.hierarchy.run(
        jax.vmap(trainer.unravel)(pop), norm, keys))
    keys = jax.random.split(jax.random.key(7), (directions, 1))
    deltas = jax.random.normal(jax.random.key(3), (directions, n))
    high = trainer.initial_state(config.seed, freeze_ll=True).trainable
    masks = {"LL": ~high, "HL": high, "all": jnp.ones(n, bool)}
    centre = jnp.broadcast_to(state.theta, (directions, n))
    identity = ars.normalizer(state.obs)
    first = episodes(centre, identity, keys)
    fitted = ars.normalizer(ars.merge(state.obs, first.sums))
    rows = [row(config.task, "none", 0.0, "identity", first, first)]
    for noise in noises:
        for part in PARTS:
            for label, norm in (("identity", identity), ("fitted", fitted)):
                step = noise * deltas * masks[part]
                rows.append(row(config.task, part, noise, label,
                                episodes(state.theta + step, norm, keys),
                                episodes(state.theta - step, norm, keys)))
    return rows, [round(float(x), 4) for x in fitted.std]


def row(task: str, part: str, noise: float, normalizer: str, plus, minus) -> dict:
    summary = summarize(task, plus)
    gap = np.asarray(plus.returns) - np.asarray(minus.returns)
    summary["twin_gap"] = float(np.mean(np.abs(np.mean(gap, axis=1))))
    return {"perturbed": part, "noise": noise, "normalizer": normalizer,
            **{key: round(summary[key], 4) for key in SHOWN}}


if __name__ == "__main__":
    main()
