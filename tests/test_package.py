"""The package installs as a wheel and finds its MJCF files and presets there, not in the
checkout; importing it prints nothing of MJX's unused Warp backend."""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from pixels2legs.envs import assets
from pixels2legs.learn import presets

ROOT = Path(__file__).resolve().parents[1]

PROBE = """
import pixels2legs, pixels2legs.envs.assets as a, pixels2legs.envs.robot as r
m = r.load()
print(a.mjcf_dir())
print(m.nu, round(float(m.body_mass.sum()), 3))
"""


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(out),
                    str(ROOT)], check=True)
    (path,) = out.glob("pixels2legs-*.whl")
    return path


def test_the_wheel_carries_the_mjcf_files_and_the_presets(wheel):
    names = zipfile.ZipFile(wheel).namelist()
    assert "pixels2legs/mjcf/laikago.xml" in names
    assert "pixels2legs/mjcf/scene_flat.xml" in names
    assert {f"pixels2legs/configs/{name}.json" for name in presets.names()} <= set(names)


def test_the_wheel_installs_a_console_script_per_command_line_tool(wheel):
    archive = zipfile.ZipFile(wheel)
    (entry_points,) = [n for n in archive.namelist() if n.endswith("entry_points.txt")]
    text = archive.read(entry_points).decode()
    for tool in ("train", "evaluate", "sweep", "latent", "probe_hl", "show", "demo"):
        assert f"pixels2legs-{tool.replace('_', '-')} = pixels2legs.apps.{tool}:main" in text
    assert "pixels2legs-render = pixels2legs.render:main" in text  # it chooses OpenGL first
    assert "pixels2legs-bench = pixels2legs.bench.parts:main" in text


def test_an_installed_wheel_loads_the_model_outside_the_checkout(wheel, tmp_path):
    site = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target",
                    str(site), str(wheel)], check=True)
    env = {**os.environ, "PYTHONPATH": str(site)}
    result = subprocess.run([sys.executable, "-c", PROBE], cwd=tmp_path, env=env, check=True,
                            capture_output=True, text=True)
    mjcf_dir, counts = result.stdout.strip().splitlines()[-2:]
    assert Path(mjcf_dir) == site / "pixels2legs" / "mjcf"
    assert counts.split()[0] == "12"


def test_the_package_in_use_finds_its_mjcf_files():
    assert (assets.mjcf_dir() / assets.ROBOT_FILE).is_file()


def test_importing_the_package_prints_no_warp_lines():
    probe = "import pixels2legs.envs.tasks; print('imported')"
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                            check=True, cwd=ROOT)
    assert result.stdout.strip() == "imported"
    assert "warp" not in result.stderr.lower()
