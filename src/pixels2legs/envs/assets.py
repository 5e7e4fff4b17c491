"""Where the MJCF files live and how a model is loaded from them.

The files sit in ``mjcf/`` at the top of a checkout; a wheel carries them as
``pixels2legs/mjcf``. Both places are searched, so the package works installed or not.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import mujoco

ROBOT_FILE = "laikago.xml"
FLAT_SCENE = "scene_flat.xml"


def mjcf_dir() -> Path:
    """The folder holding the MJCF files: the installed package's copy, else the checkout's."""
    installed = Path(str(resources.files("pixels2legs"))) / "mjcf"
    if (installed / ROBOT_FILE).is_file():
        return installed
    checkout = Path(__file__).resolve().parents[3] / "mjcf"
    if (checkout / ROBOT_FILE).is_file():
        return checkout
    raise FileNotFoundError(
        f"pixels2legs cannot find its MJCF files (looked in {installed} and {checkout}); "
        "reinstall the package with `pip install .` from a full checkout"
    )


def resolve(path: str | Path) -> Path:
    """A path as given if it exists, else the file of that name among the package's MJCF files."""
    candidate = Path(path)
    if candidate.is_file():
        return candidate
    packaged = mjcf_dir() / candidate.name
    if candidate.parent == Path(".") and packaged.is_file():
        return packaged
    raise FileNotFoundError(
        f"MJCF file {str(path)!r} does not exist; give a path to an .xml file or one of "
        f"{sorted(p.name for p in mjcf_dir().glob('*.xml'))}"
    )


def load_model(path: str | Path = FLAT_SCENE) -> mujoco.MjModel:
    """Compile an MJCF file into a MuJoCo model, with a one-line error for a broken file."""
    resolved = resolve(path)
    try:
        return mujoco.MjModel.from_xml_path(str(resolved))
    except ValueError as err:
        reason = " ".join(str(err).split())
        raise ValueError(f"MJCF file {resolved} is malformed: {reason}") from None
