"""Full float32 precision for the package's programs, without a global setting.

On GPUs with TF32 matrix units JAX's default precision rounds float32 matrix products, which
makes MJX physics and the depth rays visibly inexact for a few percent of speed. ``precise``
traces a function under JAX's "highest" matmul precision, so every program built from it (the
physics, the rays, the rollouts, the training iteration) computes in full float32 whatever the
caller's setting; nothing outside those functions changes.
"""

from __future__ import annotations

import functools

import jax


def precise(function):
    """``function``, traced (and run eagerly) under ``jax.default_matmul_precision("highest")``."""
    @functools.wraps(function)
    def traced_precisely(*args, **kwargs):
        with jax.default_matmul_precision("highest"):
            return function(*args, **kwargs)

    return traced_precisely
