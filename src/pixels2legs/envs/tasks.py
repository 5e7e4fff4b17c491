"""The registry of tasks: ``make("cliff" | "maze" | "goal")``, ``names()`` and
``default_config``. A new task is one module with its ``Task`` subclass and config, and one line
in ``REGISTRY`` (or ``register`` at run time). The tasks themselves import ``task``, not this.
"""

from __future__ import annotations

import dataclasses

from pixels2legs.envs import cliff, maze
from pixels2legs.envs.task import Task

REGISTRY: dict[str, tuple[type, type]] = {
    "cliff": (cliff.Cliff, cliff.CliffConfig),
    "maze": (maze.Maze, maze.MazeConfig),
    "goal": (maze.Goal, maze.MazeConfig),
}


def register(name: str, task_class: type, config_class: type) -> None:
    """Add a task under ``name`` (a task defined outside the package, or in a test)."""
    if name in REGISTRY and REGISTRY[name] != (task_class, config_class):
        raise ValueError(f"task {name!r} is registered already")
    REGISTRY[name] = (task_class, config_class)


def names() -> tuple[str, ...]:
    return tuple(REGISTRY)


def task_class(name: str) -> type:
    """The ``Task`` subclass called ``name`` (nothing is built)."""
    return _lookup(name)[0]


def default_config(name: str):
    """The default config of the task called ``name`` (nothing is built)."""
    return _lookup(name)[1]()


def make(name: str, **overrides) -> Task:
    """The task called ``name``; keyword arguments override fields of its config."""
    task_class, config_class = _lookup(name)
    fields = {f.name for f in dataclasses.fields(config_class)}
    unknown = sorted(set(overrides) - fields)
    if unknown:
        raise ValueError(f"task {name!r} has no setting {', '.join(unknown)}; "
                         f"its settings are {', '.join(sorted(fields))}")
    return task_class(config_class(**overrides))


def _lookup(name: str):
    if name not in REGISTRY:
        raise ValueError(f"unknown task {name!r}; choose one of {', '.join(REGISTRY)}")
    return REGISTRY[name]
