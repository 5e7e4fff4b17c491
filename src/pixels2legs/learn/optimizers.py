"""The optimizer strategies that training takes by name (``--optimizer NAME``).

A strategy owns ``init / ask / tell / observe`` over ``ars.ARSState``: the trainer, its sweeps
and the checkpoints call nothing else. ``ars.ARS`` is the paper's V2-t; a strategy that changes
the step subclasses it in a file of its own and adds one line to ``STRATEGIES``.
"""

from __future__ import annotations

from pixels2legs.learn import adam, ars

STRATEGIES: dict[str, type[ars.ARS]] = {
    "ars": ars.ARS,  # the V2-t step (the paper's)
    "adam": adam.Adam,  # Adam (optax) on the V2-t gradient estimate
}


def names() -> tuple[str, ...]:
    return tuple(STRATEGIES)


def check(name: str) -> None:
    """Refuse an optimizer name that no strategy has, naming those that exist."""
    if name not in STRATEGIES:
        raise ValueError(f"unknown optimizer {name!r}; choose one of {', '.join(STRATEGIES)}")


def make(config: ars.ARSConfig) -> ars.ARS:
    """The strategy that ``config.optimizer`` names, for ``config``'s numbers."""
    check(config.optimizer)
    return STRATEGIES[config.optimizer](config)
