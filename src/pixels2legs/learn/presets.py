"""Named training configs shipped with the package: ``python -m pixels2legs.train --config
cliff``.

A preset is a JSON file in ``pixels2legs/configs/`` holding the fields of a ``TrainConfig``
that differ from the defaults (``TrainConfig.from_dict`` fills in the rest). ``--config`` takes
a preset's name or the path of any config file (a run's ``config.json``, a sweep's
``best.json``).
"""

from __future__ import annotations

from pathlib import Path


class ConfigFileError(ValueError):
    """A ``--config`` that names no file or preset, or one that holds no train config."""


PRESETS_DIR = Path(__file__).resolve().parents[1] / "configs"  # pixels2legs/configs


def names() -> list[str]:
    return sorted(p.stem for p in PRESETS_DIR.glob("*.json"))


def config_path(text: str | Path) -> Path:
    """The config file that ``--config text`` means: a path that exists, else a preset."""
    path = Path(text)
    if path.is_file():
        return path
    preset = PRESETS_DIR / f"{text}.json"
    if path.parent == Path(".") and preset.is_file():
        return preset
    raise ConfigFileError(f"--config {text}: no such file and no such preset; give a "
                          f"config.json or one of the presets {', '.join(names()) or '(none)'}")
