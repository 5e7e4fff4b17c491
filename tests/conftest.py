"""Shared, compiled-once fixtures: MJX compiles slowly on a CPU, so every physics test reuses
one model and one rollout program (``sim.rollout_jit`` at 1500 steps). The session also shares
one persistent compilation cache, so a program rebuilt in another test, in the other worker
process, in a CLI subprocess or in a notebook's kernel loads instead of compiling again; the
notebooks run last for that."""

import os
import subprocess
import sys
import tempfile

if "JAX_COMPILATION_CACHE_DIR" not in os.environ:  # each worker inherits the controller's
    os.environ["JAX_COMPILATION_CACHE_DIR"] = tempfile.mkdtemp(prefix="pixels2legs-xla-")
os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", "1")
# The tests' programs are compiled with LLVM's optimizations and XLA's new CPU fusion emitters
# off: each takes about a third off a CPU compile (the tiny cliff iteration: 25 s -> 16 s with
# the emitters off). The programs and code paths are the same; their machine code differs, and
# with it the last bits of some floats, which no test compares across sessions.
FAST_COMPILE = "--xla_backend_optimization_level=0 --xla_llvm_disable_expensive_passes=true"
NO_FUSION_EMITTERS = "--xla_cpu_use_fusion_emitters=false"


def xla_accepts(flags: str) -> bool:
    """Whether this jaxlib's XLA starts with ``flags`` (it aborts on a flag it does not know)."""
    try:
        probe = subprocess.run([sys.executable, "-c", "import jax; jax.devices()"],
                               env={**os.environ, "XLA_FLAGS": flags}, capture_output=True,
                               timeout=120)
    except subprocess.TimeoutExpired:
        return False
    return probe.returncode == 0


if "xla_backend_optimization_level" not in os.environ.get("XLA_FLAGS", ""):  # once: the
    flags = f"{os.environ.get('XLA_FLAGS', '')} {FAST_COMPILE}".strip()  # workers inherit it
    with_emitters_off = f"{flags} {NO_FUSION_EMITTERS}"
    os.environ["XLA_FLAGS"] = with_emitters_off if xla_accepts(with_emitters_off) else flags

import jax  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from pixels2legs.apps import train  # noqa: E402
from pixels2legs.envs import pmtg, robot, sim  # noqa: E402  (before mujoco.mjx: it is quiet)
from mujoco import mjx  # noqa: E402, I001

ROLLOUT_STEPS = 1500
# The documented open-loop trot (also the demo's default and the benchmark's controls).
TROT = pmtg.make_params(**pmtg.NOMINAL)
STAND = pmtg.make_params(frequency=0.0, intensity=0.0, height=0.0)


@pytest.fixture(scope="session")
def model():
    return robot.load()


@pytest.fixture(scope="session")
def mx(model):
    return mjx.put_model(model)


def open_loop_rollout(model, mx, params):
    """(targets, trajectory) on the host of ``ROLLOUT_STEPS`` steps of the TG at ``params``."""
    targets = sim.pmtg_targets(params, ROLLOUT_STEPS, float(model.opt.timestep))
    _, trajectory = sim.rollout_jit(mx, sim.standing_data(model, mx), targets)
    return np.asarray(targets), jax.tree.map(np.asarray, trajectory)


@pytest.fixture(scope="session")
def stand_rollout(model, mx):
    """(targets, trajectory) of 1500 steps at the default pose."""
    return open_loop_rollout(model, mx, STAND)


@pytest.fixture(scope="session")
def trot_rollout(model, mx):
    """(targets, trajectory) of 1500 steps of the documented open-loop trot."""
    return open_loop_rollout(model, mx, TROT)


# Tiny training runs, one per task, shared by the training, probe and render tests.
TINY = ["--directions", "2", "--top", "1", "--episodes", "1", "--max-steps", "100",
        "--iterations", "2", "--checkpoint-every", "1"]
VARIANTS = {"cliff": [], "maze": ["--hl-period", "50"], "goal": ["--policy", "cnn"]}


def train_cli(run_dir, *extra):
    train.main(["--run-dir", str(run_dir), *TINY, *extra])
    return run_dir


def error_of(main, argv) -> str:
    """The one-line message ``main(argv)`` exits with (failing if it is longer)."""
    with pytest.raises(SystemExit) as info:
        main(argv)
    message = str(info.value.code)
    assert "\n" not in message
    return message


@pytest.fixture(scope="session")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("runs")
    return {name: train_cli(root / name, "--task", name, *extra)
            for name, extra in VARIANTS.items()}


def pytest_collection_modifyitems(items):
    """The notebooks last: their kernels then load the programs the other tests compiled.

    Under ``pytest -n 2`` (pytest-xdist, the README's command) each worker process builds its own
    session fixtures, so tests go to the workers in groups that share them: every user of
    ``runs`` together, every other module as a whole, each notebook alone."""
    def is_notebook(item) -> bool:
        return item.path.stem == "test_notebooks"

    items.sort(key=is_notebook)
    for item in items:
        group = ("runs" if "runs" in item.fixturenames
                 else item.name if is_notebook(item) else item.path.stem)
        item.add_marker(pytest.mark.xdist_group(group))
