"""The persistent compilation cache: a program compiled once is loaded from disk by later runs
of the same shape (another seed, a resumed run, an evaluation), skipping its compile.

``enable()`` points JAX at ``$PIXELS2LEGS_COMPILE_CACHE`` or ``~/.cache/pixels2legs/xla`` unless
``JAX_COMPILATION_CACHE_DIR`` is already set; ``PIXELS2LEGS_COMPILE_CACHE=off`` disables it.
It is not capped (a training program takes a few MB): delete the folder to clear it.
The training and evaluation CLIs enable it; the benchmarks do not, since they time compiles.
"""

from __future__ import annotations

import os
from pathlib import Path

import jax

ENV = "PIXELS2LEGS_COMPILE_CACHE"


def default_dir() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "pixels2legs" / "xla"


def enable() -> Path | None:
    """Turn the cache on (programs that compile in over a second); returns its folder."""
    if os.environ.get("JAX_COMPILATION_CACHE_DIR"):
        return Path(os.environ["JAX_COMPILATION_CACHE_DIR"])
    setting = os.environ.get(ENV, "")
    if setting.lower() == "off":
        return None
    path = Path(setting) if setting else default_dir()
    jax.config.update("jax_compilation_cache_dir", str(path))
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 1.0)
    return path
