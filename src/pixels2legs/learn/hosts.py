"""Training over several hosts with ``jax.distributed``: one process per host, and every host's
devices in the one mesh the population is sharded over. On host 0, then host 1:

    python -m pixels2legs.train --coordinator host0:8476 --num-processes 2 --process-id 0 ...
    python -m pixels2legs.train --coordinator host0:8476 --num-processes 2 --process-id 1 ...

Every process runs the same program on the same replicated ARS state, with the same options.
Process 0 writes the run directory's config, logs and plots; orbax writes the checkpoints
collectively (the primary host's files). Give every process the same ``--run-dir`` on a
filesystem all hosts see, so that ``--resume`` finds the checkpoints on each of them. Under
SLURM or Open MPI ``--distributed`` alone lets JAX read the cluster's own variables.
"""

from __future__ import annotations

import argparse

import jax
from jax.experimental import multihost_utils


def add_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("several hosts (jax.distributed)")
    group.add_argument("--coordinator", default=None, metavar="HOST:PORT",
                       help="process 0's address; every process of the run gives the same")
    group.add_argument("--num-processes", type=int, default=None)
    group.add_argument("--process-id", type=int, default=None)
    group.add_argument("--distributed", action="store_true",
                       help="join a multi-host run whose cluster (SLURM, Open MPI) JAX detects")


OPTIONS = {"coordinator", "num_processes", "process_id", "distributed"}


def requested(args: argparse.Namespace) -> bool:
    return args.distributed or any(getattr(args, name) is not None for name in OPTIONS
                                   - {"distributed"})


def check(args: argparse.Namespace) -> None:
    """Refuse an incomplete or inconsistent set of the options; ValueError."""
    given = [args.coordinator, args.num_processes, args.process_id]
    if any(v is not None for v in given) and None in given:
        raise ValueError("a multi-host run needs all of --coordinator, --num-processes and "
                         "--process-id (or --distributed alone on a SLURM or MPI cluster)")
    if args.num_processes is not None and args.num_processes < 1:
        raise ValueError(f"--num-processes {args.num_processes} must be at least 1")
    if args.num_processes is not None and not 0 <= args.process_id < args.num_processes:
        raise ValueError(f"--process-id {args.process_id} must be in 0..{args.num_processes - 1}")


def initialize(args: argparse.Namespace) -> None:
    """Join the run's processes (before anything touches a device), if the options ask to."""
    if not requested(args):
        return
    try:  # CPU processes exchange their collectives through gloo
        jax.config.update("jax_cpu_collectives_implementation", "gloo")
    except (AttributeError, ValueError):
        pass
    jax.distributed.initialize(args.coordinator, args.num_processes, args.process_id)


def primary() -> bool:
    """Whether this process writes the run directory's files (process 0, or the only one)."""
    return jax.process_index() == 0


def barrier(name: str) -> None:
    """Wait for every process to get here (nothing to wait for with one process)."""
    if jax.process_count() > 1:
        multihost_utils.sync_global_devices(name)
