"""The XLA options the package compiles its GPU programs with, by name.

A training iteration is thousands of LL steps run one after another, each a chain of small
kernels and nested loops (the inner scan, MJX's constraint solver). On a GPU each loop turn
costs a launch and a host round trip for its condition unless XLA records the loop into a CUDA
graph (a command buffer with ``WHILE`` and ``CONDITIONAL``), which then runs on the device alone.

``SETS`` names the option sets the benchmark compares (``python -m pixels2legs.bench train --xla
...``); ``DEFAULT`` is the one the package's programs use, chosen by that measurement
(docs/benchmarks.md). The options apply per program, through ``jax.jit(...,
compiler_options=...)``: nothing global is set, and on a CPU no option is passed.
"""

from __future__ import annotations

import jax

# XLA's own default command buffer holds these; the sets below add the loops to them.
_BASE_COMMANDS = "FUSION,CUBLAS,CUBLASLT,CUSTOM_CALL,CUDNN"

SETS: dict[str, dict[str, str | int | bool]] = {
    "xla": {},  # XLA's defaults
    "no-graphs": {"xla_gpu_enable_command_buffer": ""},
    "loop-graphs": {"xla_gpu_enable_command_buffer": f"{_BASE_COMMANDS},WHILE,CONDITIONAL"},
    "loop-graphs-all": {"xla_gpu_enable_command_buffer": f"{_BASE_COMMANDS},WHILE,CONDITIONAL",
                        "xla_gpu_graph_min_graph_size": 1},
    # no autotuning: calls that compiled afresh, autotuning with the warning "Delay kernel timed
    # out", ran 15% to 17% slower than calls compiled from the cache (docs/benchmarks.md, H100);
    # on an H200 it changed no iteration time and compiled some 20 s faster
    "no-autotune": {"xla_gpu_autotune_level": 0},
}
DEFAULT = "xla"


def check(name: str) -> str:
    if name not in SETS:
        raise ValueError(f"unknown XLA option set {name!r}; choose one of {', '.join(SETS)}")
    return name


def compiler_options(name: str = DEFAULT, platform: str | None = None) -> dict:
    """The options of set ``name`` for ``platform`` (default: JAX's default backend); none
    off a GPU."""
    options = dict(SETS[check(name)])
    return options if (platform or jax.default_backend()) == "gpu" else {}
