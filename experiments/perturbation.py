"""How much ARS's own perturbations hurt a policy: the unperturbed policy against the population.

ARS scores theta +- nu delta; when those perturbed policies mostly fall, the returns that ARS
compares say more about falling than about the task. This runs a fresh policy on the same worlds
unperturbed and with noise ``nu`` on the LL only, the HL only and both, under two observation
normalizers: the identity of the first iteration and one fitted to the unperturbed policy's own
episodes (what every later iteration uses). No training.

    python experiments/perturbation.py [--task cliff] [--max-steps 1000] \\
        [--noise 0.005 0.01 0.02 0.05] [--directions 32] [--small]

Writes ``<task>.csv``, ``<task>.md`` and ``meta.json`` into ``experiments/results/perturbation/``.
"""

import jax
import jax.numpy as jnp
from common import Experiment, parser

from pixels2legs.apps import evaluate
from pixels2legs.learn import ars
from pixels2legs.learn.trainer import TrainConfig, trainer_for

PARTS = ("LL", "HL", "all")
SHOWN = ("mean_return", "fall_rate", "off_cliff_rate", "collision_rate", "success_rate")


def main() -> None:
    p = parser(__doc__)
    p.add_argument("--task", default="cliff")
    p.add_argument("--max-steps", type=int, default=1000)
    p.add_argument("--noise", type=float, nargs="+", default=[0.005, 0.01, 0.02, 0.05])
    p.add_argument("--directions", type=int, default=32)
    args = p.parse_args()
    exp = Experiment("perturbation", args)
    steps, directions = (100, 2) if args.small else (args.max_steps, args.directions)
    config = TrainConfig(task=args.task, max_steps=steps,
                         ars=ars.ARSConfig(directions=directions, top=directions, episodes=1))
    rows, fitted_std = measure(config, args.noise)
    exp.table(args.task, rows)
    exp.finish({args.task: {"max_steps": steps, "directions": directions, "rows": rows,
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
    rows = [row(config.task, "none", 0.0, "identity", first)]
    for noise in noises:
        for part in PARTS:
            for label, norm in (("identity", identity), ("fitted", fitted)):
                population = state.theta + noise * deltas * masks[part]
                rows.append(row(config.task, part, noise, label,
                                episodes(population, norm, keys)))
    return rows, [round(float(x), 4) for x in fitted.std]


def row(task: str, part: str, noise: float, normalizer: str, episodes) -> dict:
    summary = evaluate.summarize(task, episodes)
    return {"perturbed": part, "noise": noise, "normalizer": normalizer,
            **{key: round(summary[key], 4) for key in SHOWN}}


if __name__ == "__main__":
    main()
