"""The GPU call scripts' argument handling (``experiments/gpu/*.sh``), run by bash in a scratch
folder where ``common.sh`` and the figure scripts are stubs that echo what they were given."""

import ast
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

GPU = Path(__file__).resolve().parents[1] / "experiments" / "gpu"
pytestmark = pytest.mark.skipif(shutil.which("bash") is None, reason="the scripts are bash")


def scratch(tmp_path: Path, script: str, common: str) -> Path:
    """``tmp_path`` as a checkout holding ``script`` and a stub ``common.sh``."""
    (tmp_path / "experiments" / "gpu").mkdir(parents=True)
    shutil.copy(GPU / script, tmp_path / "experiments" / "gpu" / script)
    (tmp_path / "experiments" / "gpu" / "common.sh").write_text(common)
    return tmp_path


def run(root: Path, script: str, **env: str) -> subprocess.CompletedProcess:
    return subprocess.run(["bash", f"experiments/gpu/{script}"], cwd=root, text=True,
                          capture_output=True, env={"PATH": "/usr/bin:/bin", **env})


def test_solve_reads_extra_as_shell_words_and_refuses_open_quotes_in_one_line(tmp_path):
    stub = 'sweep_and_score() { shift 5; printf "[%s]\\n" "$@"; }\n'
    root = scratch(tmp_path, "solve.sh", stub)
    done = run(root, "solve.sh", EXTRA='--variant "keep=--keep-ll-stats --hl-memory" --x y')
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[-4:] == ["[--variant]", "[keep=--keep-ll-stats --hl-memory]",
                                             "[--x]", "[y]"]
    assert run(root, "solve.sh").stdout.splitlines()[-1] == "[256]"  # no EXTRA: nothing added
    bad = run(root, "solve.sh", EXTRA='--variant "keep')
    assert bad.returncode == 2 and bad.stderr == ""
    assert bad.stdout.strip() == ('EXTRA does not parse as shell words (close its quotes): '
                                  '--variant "keep')


def test_figure_gives_each_script_its_own_args_and_every_script_the_shared_ones(tmp_path):
    root = scratch(tmp_path, "figure.sh", "quiet() { cat; }\n")
    for name in ("alpha", "beta"):
        (root / "experiments" / f"{name}.py").write_text(
            f"import sys\nprint('{name}', sys.argv[1:])\n")
    out = tmp_path / "out"
    out.mkdir()
    python = str(Path(sys.executable).parent)
    done = run(root, "figure.sh", FIGURES="alpha beta", OUT=str(out), ARGS="--shared",
               ARGS_beta="--task cliff", MINUTES="5", PATH=f"{python}:/usr/bin:/bin")
    assert done.returncode == 0, done.stderr
    said = [line.split(" ", 1) for line in done.stdout.splitlines() if "['" in line]
    assert [name for name, _ in said] == ["alpha", "beta"]
    given = [ast.literal_eval(argv) for _, argv in said]
    assert [argv[0] for argv in given] == ["--stop-after"] * 2
    assert given[0][2:] == ["--shared"] and given[1][2:] == ["--shared", "--task", "cliff"]
