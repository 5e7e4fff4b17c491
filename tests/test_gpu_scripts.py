"""The GPU call scripts (``experiments/gpu/*.sh``): their arguments and the unpacking of a
call's files, run by bash in a scratch folder where ``common.sh`` and the figure scripts are
stubs that echo what they were given."""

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


def run(root: Path, script: str, *args: str, **env: str) -> subprocess.CompletedProcess:
    return subprocess.run(["bash", f"experiments/gpu/{script}", *args], cwd=root, text=True,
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


def test_unpack_untars_a_calls_files_and_keeps_each_figure_with_its_latest_checkpoint(tmp_path):
    root = scratch(tmp_path, "unpack.sh", "")
    shutil.copy(GPU.parent / "keep_run.py", root / "experiments" / "keep_run.py")
    (root / "experiments" / "fig.py").write_text("")
    sent = tmp_path / "sent"
    for folder in ("runs/r1", "fig/seed0/checkpoints/3", "fig/seed0/checkpoints/5", "empty"):
        (sent / "work" / folder).mkdir(parents=True)
    (sent / "work" / "fig" / "seed0" / "config.json").write_text("{}")
    (sent / "results" / "fig").mkdir(parents=True)
    (sent / "results" / "fig" / "meta.json").write_text("{}")
    at = tmp_path / "files_at"
    at.mkdir()
    subprocess.run(["tar", "czf", at / "runs.tgz", "-C", sent / "work", "runs", "fig", "empty"],
                   check=True)
    subprocess.run(["tar", "czf", at / "results.tgz", "-C", sent / "results", "fig"], check=True)
    python = str(Path(sys.executable).parent)
    done = run(root, "unpack.sh", str(at), PATH=f"{python}:/usr/bin:/bin")
    assert done.returncode == 0, done.stderr
    assert (root / "experiments" / "work" / "runs" / "r1").is_dir()
    assert (root / "experiments" / "results" / "fig" / "meta.json").is_file()
    kept = root / "experiments" / "results" / "fig" / "kept" / "seed0"
    assert sorted(p.name for p in (kept / "checkpoints").iterdir()) == ["5"]
    assert not (root / "experiments" / "results" / "empty").exists()
    missing = run(root, "unpack.sh", str(tmp_path / "nowhere"))
    assert missing.returncode == 2 and "is not a folder" in missing.stdout
