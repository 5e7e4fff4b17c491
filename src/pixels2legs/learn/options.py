"""The command line's view of a ``TrainConfig``: one table of flags, each naming the config
field it sets. The options a parser takes, the config that parsed flags give and the flags of a
config (``--config FILE`` defaults, resume checks) are all derived from that table, so a new
config field is one more row. ``train``, ``sweep`` and resume use it alike.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from typing import Any, Callable

from pixels2legs.envs import maze, tasks
from pixels2legs.learn import hl_rule, optimizers, policy, presets, rollout
from pixels2legs.learn.trainer import TrainConfig


def _same(value):
    return value


@dataclasses.dataclass(frozen=True)
class Flag:
    name: str  # "--hl-period"
    path: tuple[str, ...]  # the field it sets in TrainConfig.to_dict(): ("schedule", "hl_period")
    kwargs: dict  # argparse's, but the default (the config's own)
    to_config: Callable[[Any], Any] = _same  # the parsed value as the field's
    to_flag: Callable[[Any], Any] = _same  # the field's value as the flag's
    optional: bool = False  # its default is None: "not given", which keeps the config's value

    @property
    def dest(self) -> str:
        return self.name[2:].replace("-", "_")


def _optional_str(value):
    return None if value is None else str(value)


def flags() -> list[Flag]:
    """Every flag of a ``TrainConfig``, in the order ``--help`` lists them."""
    F = Flag
    return [
        F("--task", ("task",), dict(help=f"one of {', '.join(tasks.names())}")),
        F("--policy", ("policy", "kind"), dict(help=", ".join(policy.KINDS))),
        F("--hl-period", ("schedule", "hl_period"),
          dict(help="variable or a fixed period of 1, 50, 150 or 300 LL steps (the cnn "
                    "policy: 1)"), rollout.parse_period, str),
        F("--hl-hold", ("policy", "hl_hold"),
          dict(type=int, metavar="P", help="hold the variable schedule's duration at P LL "
               "steps (on its grid, 50 to 300): a fixed HL period P in the variable "
               "schedule's program, so that a sweep trains periods as variants of one program"),
          optional=True),
        F("--hl-grid", ("schedule", "grid"),
          dict(type=int, help="LL steps between HL passes of the variable period")),
        F("--latent-dim", ("policy", "latent_dim"), dict(type=int, help="1, 2, 4, 8")),
        F("--latent-active", ("policy", "latent_active"),
          dict(type=int, metavar="N", help="train only the first N command dimensions, the "
               "rest held at zero: an N-D policy in --latent-dim's shapes, so that a sweep "
               "trains several N in one program"), optional=True),
        F("--ll-command-init", ("policy", "ll_command_init"),
          dict(type=float, metavar="STD", help="start the LL's weights on the command at this "
                                               "std (default 0: zero, as the paper)")),
        F("--tg-turn", ("policy", "tg_turn"),
          dict(action="store_true", help="give the LL a 16th output: the TG's turning swing, "
               "a sideways step of the front and rear feet in opposite senses (not the paper's; "
               "--ll-from a 15-output LL starts it at zero)")),
        F("--hl-memory", ("policy", "hl_memory"),
          dict(action="store_true", help="give the HL a memory: its tanh feature, carried from "
               "one HL decision to the next, feeds the next one's through a trained matrix "
               "that starts at zero (not the paper's; hierarchical policies; --init-from a "
               "checkpoint without it starts from that policy exactly)")),
        F("--seed", ("seed",), dict(type=int)),
        F("--iterations", ("iterations",),
          dict(type=int, help=f"ARS iterations (default {TrainConfig.iterations})"),
          optional=True),
        F("--max-steps", ("max_steps",), dict(type=int, help="LL steps per episode")),
        F("--horizon-start", ("curriculum", "start"),
          dict(type=int, metavar="STEPS", help="start training on episodes cut at STEPS LL "
               "steps, lengthened as the population survives them (default: whole episodes; "
               "pixels2legs.learn.curriculum)")),
        F("--horizon-survival", ("curriculum", "survival"),
          dict(type=float, help="share of episodes living to the horizon that lengthens it")),
        F("--horizon-growth", ("curriculum", "growth"),
          dict(type=float, help="factor by which the horizon lengthens")),
        F("--unroll", ("schedule", "unroll"),
          dict(type=int, help="LL steps per turn of the rollout's scan (speed only)")),
        F("--directions", ("ars", "directions"), dict(type=int, help="ARS N")),
        F("--top", ("ars", "top"), dict(type=int, help="ARS b, directions kept")),
        F("--step-size", ("ars", "step_size"), dict(type=float, help="ARS alpha")),
        F("--noise", ("ars", "noise"), dict(type=float, help="ARS nu")),
        F("--episodes", ("ars", "episodes"), dict(type=int, help="per perturbation")),
        F("--optimizer", ("ars", "optimizer"),
          dict(choices=optimizers.names(), help="ars: the V2-t step (the paper's); adam: Adam on "
               "its gradient estimate, --step-size being Adam's (try 0.002)")),
        F("--checkpoint-every", ("checkpoint_every",), dict(type=int)),
        F("--ll-from", ("ll_from",), dict(metavar="CHECKPOINT", help="load this run's (or "
                                          "checkpoint's, or shipped policy's: cliff) LL and "
                                          "freeze it; a run's latest checkpoint is the one "
                                          "saved in config.json"), _optional_str),
        F("--task-frame", ("task_frame",),
          dict(choices=maze.TASK_FRAMES, help="axes of the HL's task input (maze tasks): "
               "world, the paper's reading, or robot (the target ahead and to the left)")),
        F("--pillars", ("pillars",),
          dict(type=int, metavar="N", help="pillars in the maze tasks' arena (default: the "
               f"task's {maze.MazeConfig.num_pillars}); 0 is an open arena, a first stage for "
               "--ll-from (not the paper's)"),
          optional=True),
        F("--goal-distance", ("goal_distance",),
          dict(type=float, metavar="M", help="goal finding with --pillars 0: each goal M m from "
               "the start in a random direction instead of a corner, so the LL learns to turn "
               "both ways (a first stage for --ll-from; not the paper's)"),
          optional=True),
        F("--goal-reward", ("goal_reward",),
          dict(choices=maze.GOAL_REWARDS, help="goal finding's reward: paper, w = |x| / |g| "
               "mixing progress to the goal with walking away from the start; progress, w = 1, "
               "the progress to the goal alone from the first step (not the paper's; evaluate "
               "still scores the paper's)")),
        F("--init-from", ("init_from",),
          dict(metavar="CHECKPOINT", help="start from this run's (or checkpoint's, or shipped "
               "policy's) whole policy and input statistics instead of a fresh one; this run's "
               "own flags say what trains and how (e.g. another --goal-reward); a run's latest "
               "checkpoint is the one saved in config.json"), _optional_str),
        F("--hl-start", ("hl_start",),
          dict(choices=hl_rule.HL_STARTS, help="fresh: a random HL (the paper's); free-space "
               "(maze tasks, with --ll-from): the HL cloned from a hand-written rule that turns "
               "towards free space, calibrated on the loaded LL (pixels2legs.learn.hl_rule)")),
        F("--finetune-ll", ("finetune_ll",),
          dict(action="store_true", help="train the loaded LL too")),
        F("--keep-ll-stats", ("keep_ll_stats",),
          dict(action="store_true", help="with --finetune-ll: the LL's input statistics stay "
               "as loaded, as a frozen LL's do (default: they update on the new task, which a "
               "large population does within a few iterations; not the paper's)")),
        F("--ll-noise-scale", ("ll_noise_scale",),
          dict(type=float, metavar="S", help="the LL's ARS noise (and so its V2-t step) times "
               "S, e.g. 0.25 to fine-tune a walking LL without breaking its gait (default 1: "
               "the paper's one noise for both levels; not with a frozen LL)")),
    ]


def _field(tree: dict, path: tuple[str, ...]):
    for key in path:
        tree = tree[key]
    return tree


def _set(tree: dict, path: tuple[str, ...], value) -> None:
    """Set the field at ``path`` of a nested config dict, making the parts it lacks."""
    *parents, leaf = path
    for key in parents:
        tree = tree.setdefault(key, {})
    tree[leaf] = value


def add_config_options(parser: argparse.ArgumentParser, leave_out=()) -> None:
    """The options that make up a ``TrainConfig`` (but those in ``leave_out``), and --config;
    each defaults to the default config's value."""
    defaults = flags_of(TrainConfig())
    for flag in flags():
        if flag.dest not in leave_out:
            kwargs = dict(flag.kwargs)
            if kwargs.get("action") != "store_true":
                kwargs["default"] = None if flag.optional else defaults[flag.dest]
            parser.add_argument(flag.name, **kwargs)
    parser.add_argument("--config", default=None, metavar="FILE_OR_PRESET",
                        help="a config.json (a run's, or a sweep's best.json) or a preset "
                             f"({', '.join(presets.names())}) giving the defaults; the flags "
                             "given override it")


def config_from_args(args: argparse.Namespace) -> TrainConfig:
    """The config that parsed flags give (flags a parser left out keep the default's)."""
    nested: dict = {}
    for flag in flags():
        value = getattr(args, flag.dest, None)
        if hasattr(args, flag.dest) and not (flag.optional and value is None):
            _set(nested, flag.path, flag.to_config(value))
    return TrainConfig.from_dict(nested)


def with_flags(config: TrainConfig, argv: list[str]) -> TrainConfig:
    """``config`` with the train flags in ``argv`` set (the others keep its values); a
    ValueError (one line) on a flag that is not a train flag or a bad value."""
    parser = argparse.ArgumentParser(add_help=False, exit_on_error=False, allow_abbrev=False)
    for flag in flags():
        parser.add_argument(flag.name, **{**flag.kwargs, "default": argparse.SUPPRESS})
    try:
        given, extra = parser.parse_known_args(argv)
    except argparse.ArgumentError as error:
        raise ValueError(str(error)) from None
    if extra:
        raise ValueError(f"{' '.join(extra)} is not a train flag")
    nested = config.to_dict()
    for flag in flags():
        if hasattr(given, flag.dest):
            _set(nested, flag.path, flag.to_config(getattr(given, flag.dest)))
    return TrainConfig.from_dict(nested)


def flags_of(config: TrainConfig) -> dict:
    """``config`` as the values of the command line's options (by dest)."""
    fields = config.to_dict()
    return {flag.dest: flag.to_flag(_field(fields, flag.path)) for flag in flags()}


ConfigFileError = presets.ConfigFileError


def parse_with_config(parser: argparse.ArgumentParser, argv=None) -> argparse.Namespace:
    """Parse ``argv``; with ``--config FILE_OR_PRESET``, that config gives the defaults the
    flags given override. ConfigFileError (one line) where it cannot be read."""
    args = parser.parse_args(argv)
    if args.config is not None:
        path = presets.config_path(args.config)
        try:
            config = TrainConfig.from_dict(json.loads(path.read_text()))
        except (OSError, ValueError, TypeError, KeyError) as error:
            raise ConfigFileError(f"--config {args.config} is not a pixels2legs train config "
                                  f"({type(error).__name__}: {error})") from None
        parser.set_defaults(**flags_of(config))
        args = parser.parse_args(argv)
    return args


def changed_options(args: argparse.Namespace, defaults: argparse.Namespace, keeps: set) -> str:
    """The options given a value other than their default, but those in ``keeps``, as flags
    ("--noise, --task"); empty if none."""
    given = vars(defaults)
    extra = sorted(k for k, v in vars(args).items() if k not in keeps and v != given.get(k))
    return ", ".join("--" + k.replace("_", "-") for k in extra)


def check_config_args(args: argparse.Namespace) -> None:
    """Refuse config options that do not go together, and a ``--minutes`` budget that is no
    positive number where the parser has one (ValueError, one line)."""
    minutes = getattr(args, "minutes", None)
    if minutes is not None and not minutes > 0:
        raise ValueError(f"--minutes {minutes} must be a positive number of minutes")
    if args.hl_grid != TrainConfig().schedule.grid and args.hl_period != "variable":
        raise ValueError(f"--hl-grid sets the variable period's grid; HL period "
                         f"{args.hl_period} is fixed")
    if args.ll_from is not None and args.policy == "cnn":
        raise ValueError("--ll-from gives an LL to a hierarchical policy; the cnn policy has none")
