"""Numbers and tables as the package prints them: step rates in k or M, markdown tables."""

from __future__ import annotations


def rate(steps_per_s: float) -> str:
    """A rate or count in the short form that reads at any size: 950, 12.3 k, 4.56 M."""
    if steps_per_s >= 1e6:
        return f"{steps_per_s / 1e6:.2f} M"
    return f"{steps_per_s / 1e3:.1f} k" if steps_per_s >= 1e3 else f"{steps_per_s:.0f}"


count = rate  # the same short form for a number of steps


def markdown_table(header: list[str], rows: list[list]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
    return "\n".join(lines + ["| " + " | ".join(map(str, row)) + " |" for row in rows])
