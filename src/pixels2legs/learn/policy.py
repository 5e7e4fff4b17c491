"""The policies, as pure ``init`` / ``high`` / ``low`` functions over parameter pytrees (flax).

Three kinds (``PolicyConfig.kind``):

- ``hrl``: the paper's hierarchy. The high level (HL) is a CNN on the 16x16 depth image: three
  3x3 VALID convolutions with 4, 8 and 8 channels (ReLU), a 2x2 max-pool of stride 2, flatten,
  a dense layer to a 10-D tanh feature, the task input concatenated, and a dense layer to
  ``1 + latent_dim`` outputs clipped to [-1, 1]: the first is the duration of the command, the
  rest the latent command. The low level (LL) is one linear layer without bias from [latent,
  roll, pitch, roll rate, pitch rate, 12 motor angles, cos and sin of the TG phase] to
  ``LL_OUTPUTS``: 12 motor residuals and the 3 PMTG parameters. With ``tg_turn`` (an option,
  not the paper's) it has a 16th output, the TG's turning swing (``pmtg``): 320 weights, not 300.
- ``cnn``: the flat baseline, evaluated every step. The same convolutions, pool and 10-D tanh
  feature; the feature, the task input and the LL's observation go through two dense layers of
  10 (tanh) to the LL's outputs.
- ``hrl-big``: the HL on a 32x32 image with SAME convolutions (the image keeps its size up to
  the pool), a 64-D feature and two extra dense layers of 32 before the task input: about 135 k
  parameters. The paper gives the image size, the two layers of 32 and a total of about 130 k;
  the padding and the feature width are our choice to reach that size.

Both levels see observations already normalized (``ars.Normalizer``). The LL starts at zero, as
in ARS, so that a fresh policy runs the trajectory generator at the middle of its ranges; the HL
starts from flax's default initialization (a zero CNN would pass ARS no signal). With a zero LL
the HL's command changes nothing at first, so a perturbation of the HL moves the return only
together with one of the LL; ``ll_command_init`` (an option, not the paper's) starts the LL's
weights on the command at small random values instead.

``latent_active`` (an option) trains only the first N of ``latent_dim`` command dimensions: the
HL's outputs for the rest and the LL's weights on them start at zero and are held there
(``held``), so the policy is an N-D one. Policies of every N then share one program's
shapes, and ``sweep --latent-active 1 2 4 8`` trains them as members of one program.
``hl_hold`` (an option) holds the HL's duration output the same way, at the value the variable
schedule turns into that many LL steps: a fixed HL period in the variable schedule's program.

``hl_memory`` (an option, not the paper's; hierarchical kinds only) gives the HL a memory: an
Elman recurrence on its tanh feature, h_t = tanh(W x_t + b + U h_{t-1}), where h is the 10-D
feature (64-D for ``hrl-big``, before its dense layers of 32) and U a feature x feature matrix
without bias (the layer ``memory``: 100 more weights for ``hrl``). U starts at zero, so a fresh
or ``--init-from`` policy gives exactly the outputs it gives without the option. The rollout
carries h from one HL decision to the next (``HighOutput.memory``), zero at an episode's start.
"""

from __future__ import annotations

import dataclasses

import flax.linen as nn
import jax
import jax.numpy as jnp
from flax import struct

from pixels2legs.envs import pmtg, robot

KINDS = ("hrl", "cnn", "hrl-big")
LATENT_DIMS = (1, 2, 4, 8)
CONV_CHANNELS = (4, 8, 8)
LL_ROBOT_INPUTS = 16  # roll, pitch, their rates, 12 motor angles (robot.ll_observation)
TG_INPUTS = 2  # cos, sin of the TG phase (pmtg.observation)
LL_OUTPUTS = robot.NUM_MOTORS + pmtg.PAPER_PARAMS  # the paper's LL (and the flat CNN)
RESIDUAL_SCALE = 0.25  # rad of motor residual at an LL output of 1


@dataclasses.dataclass(frozen=True)
class PolicyConfig:
    kind: str = "hrl"
    latent_dim: int = 2
    ll_command_init: float = 0.0  # std of the LL's first weights on the command (0: all zero)
    tg_turn: bool = False  # an LL output for the TG's turning swing (not the paper's)
    latent_active: int | None = None  # command dimensions trained (None: all latent_dim)
    hl_memory: bool = False  # the HL's feature fed back to its next decision (not the paper's)
    hl_hold: int | None = None  # LL steps the HL's duration is held at (None: the HL's choice)

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"unknown policy {self.kind!r}; choose one of {', '.join(KINDS)}")
        if self.latent_dim not in LATENT_DIMS:
            raise ValueError(f"latent dimension {self.latent_dim} is not one of "
                             f"{', '.join(map(str, LATENT_DIMS))}")
        if not 0.0 <= self.ll_command_init < float("inf"):
            raise ValueError(f"LL command init {self.ll_command_init} must be zero or a "
                             "positive standard deviation")
        if self.ll_command_init and not self.hierarchical:
            raise ValueError("--ll-command-init sets a hierarchical LL's weights; the cnn "
                             "policy has no command pathway")
        if self.latent_active is not None and not 1 <= self.latent_active <= self.latent_dim:
            raise ValueError(f"--latent-active {self.latent_active} must be from 1 to the "
                             f"latent dimension {self.latent_dim} (raise --latent-dim)")
        if self.latent_active is not None and not self.hierarchical:
            raise ValueError("--latent-active sets a hierarchical policy's command; the cnn "
                             "policy has none")
        if self.hl_hold is not None and not self.hierarchical:
            raise ValueError("--hl-hold holds a hierarchical HL's duration; the cnn policy "
                             "acts every step")
        if self.hl_memory and not self.hierarchical:
            raise ValueError("--hl-memory gives a hierarchical HL a memory; the cnn policy has "
                             "no HL (use --policy hrl or hrl-big, or leave --hl-memory out)")

    @property
    def ll_outputs(self) -> int:
        """Residuals and TG parameters the LL (or the flat CNN) outputs."""
        return LL_OUTPUTS + int(self.tg_turn)

    @property
    def resolution(self) -> int:
        return 32 if self.kind == "hrl-big" else 16

    @property
    def hierarchical(self) -> bool:
        return self.kind != "cnn"

    @property
    def feature_dim(self) -> int:
        """Width of the tanh feature after the convolutions."""
        return 64 if self.kind == "hrl-big" else 10

    @property
    def memory_dim(self) -> int:
        """Width of the memory the HL carries between decisions (0 without ``hl_memory``)."""
        return self.feature_dim if self.hl_memory else 0


class ConvFeatures(nn.Module):
    """Convolutions and pool, flattened, then a dense tanh feature (with ``memory``, fed the
    previous feature too, through the layer "memory") and optional dense layers."""

    padding: str = "VALID"
    feature_dim: int = 10
    hidden: tuple[int, ...] = ()
    memory: bool = False

    @nn.compact
    def __call__(self, image, previous=None):
        """(output, feature); ``previous`` is the last feature (None: zeros; unread without
        ``memory``)."""
        x = image[..., None]
        for channels in CONV_CHANNELS:
            x = nn.relu(nn.Conv(channels, (3, 3), padding=self.padding)(x))
        x = nn.max_pool(x, (2, 2), strides=(2, 2))
        x = nn.Dense(self.feature_dim)(x.reshape(x.shape[:-3] + (-1,)))
        if self.memory:  # named, so that the other layers keep their automatic names
            previous = jnp.zeros_like(x) if previous is None else previous
            x = x + nn.Dense(self.feature_dim, use_bias=False, name="memory",
                             kernel_init=nn.initializers.zeros)(previous)
        feature = x = nn.tanh(x)
        for width in self.hidden:
            x = nn.tanh(nn.Dense(width)(x))
        return x, feature


class HighLevel(nn.Module):
    """Image, task input (and the last feature, with ``memory``) -> ((duration, latent command)
    in [-1, 1], the feature)."""

    outputs: int
    padding: str = "VALID"
    feature_dim: int = 10
    hidden: tuple[int, ...] = ()
    memory: bool = False

    @nn.compact
    def __call__(self, image, task_obs, previous=None):
        x, feature = ConvFeatures(self.padding, self.feature_dim, self.hidden,
                                  self.memory)(image, previous)
        x = jnp.concatenate([x, task_obs], axis=-1)
        return jnp.clip(nn.Dense(self.outputs)(x), -1.0, 1.0), feature


class FlatHead(nn.Module):
    """The flat CNN's layers after the feature: two dense tanh layers of 10, then the actions."""

    outputs: int = LL_OUTPUTS

    @nn.compact
    def __call__(self, x):
        for _ in range(2):
            x = nn.tanh(nn.Dense(10)(x))
        return nn.Dense(self.outputs)(x)


@struct.dataclass
class HighOutput:
    command: jax.Array  # what the low level receives until the next HL decision
    duration: jax.Array  # in [-1, 1]; scaled to LL steps by the rollout (ignored for ``cnn``)
    memory: jax.Array  # the feature carried to the next decision (hl_memory; else as passed in)


class Policy:
    """One policy kind for a task with ``task_obs_dim`` task inputs."""

    def __init__(self, config: PolicyConfig, task_obs_dim: int):
        self.config = config
        self.task_obs_dim = task_obs_dim
        if config.kind == "cnn":
            self.high_net = ConvFeatures()
            self.command_dim = 10 + task_obs_dim
            self.low_net = FlatHead(config.ll_outputs)
        else:
            big = config.kind == "hrl-big"
            self.high_net = HighLevel(1 + config.latent_dim, padding="SAME" if big else "VALID",
                                      feature_dim=config.feature_dim,
                                      hidden=(32, 32) if big else (), memory=config.hl_memory)
            self.command_dim = config.latent_dim
            self.low_net = nn.Dense(config.ll_outputs, use_bias=False,
                                    kernel_init=nn.initializers.zeros)

    @property
    def ll_input_dim(self) -> int:
        return self.command_dim + LL_ROBOT_INPUTS + TG_INPUTS

    def init(self, rng) -> dict:
        k_high, k_low = jax.random.split(rng)
        image = jnp.zeros((self.config.resolution,) * 2)
        task_obs = jnp.zeros((self.task_obs_dim,))
        high_args = (image,) if self.config.kind == "cnn" else (image, task_obs)
        low = self.low_net.init(k_low, jnp.zeros((self.ll_input_dim,)))["params"]
        if self.config.ll_command_init:
            k_command = jax.random.fold_in(k_low, 1)
            low = {**low, "kernel": self.command_weights(k_command, low["kernel"])}
        return {"high": self.high_net.init(k_high, *high_args)["params"], "low": low}

    def command_weights(self, rng, kernel: jax.Array) -> jax.Array:
        """``kernel`` with small random weights on the command's rows (the LL's first
        inputs), so that the HL moves the return from the first iteration on."""
        rows = (self.command_dim, kernel.shape[1])
        return kernel.at[:self.command_dim].set(
            self.config.ll_command_init * jax.random.normal(rng, rows))

    def initial_memory(self) -> jax.Array:
        """The HL's memory at an episode's start: zeros, of shape (0,) without ``hl_memory``."""
        return jnp.zeros((self.config.memory_dim,))

    def high(self, params, image, task_obs, memory) -> HighOutput:
        """The HL's decision; ``memory`` is the last decision's ``HighOutput.memory`` (at an
        episode's start ``initial_memory()``), passed through unread without ``hl_memory``."""
        if self.config.kind == "cnn":
            feature, _ = self.high_net.apply({"params": params["high"]}, image)
            return HighOutput(jnp.concatenate([feature, task_obs]), jnp.float32(-1.0), memory)
        out, feature = self.high_net.apply({"params": params["high"]}, image, task_obs, memory)
        return HighOutput(out[1:], out[0], feature if self.config.hl_memory else memory)

    def low(self, params, command, ll_obs) -> jax.Array:
        """LL outputs in [-1, 1]: 12 residuals (x RESIDUAL_SCALE rad), then PMTG's 3 params
        (4 with ``tg_turn``)."""
        x = jnp.concatenate([command, ll_obs])
        return jnp.clip(self.low_net.apply({"params": params["low"]}, x), -1.0, 1.0)


def held(params, config: PolicyConfig) -> dict:
    """A pytree of bools shaped like ``params``: True on the weights held where they start
    (``held_values``): those of the command dimensions past ``config.latent_active``, and with
    ``config.hl_hold`` the HL's duration output (all False without either)."""
    mask = jax.tree.map(lambda x: jnp.zeros(x.shape, bool), params)
    head = mask["high"]["Dense_0"]  # HL outputs: the duration, then the command
    if config.hl_hold is not None:
        head = {"kernel": head["kernel"].at[:, 0].set(True), "bias": head["bias"].at[0].set(True)}
    active = config.latent_active
    if active is not None and active != config.latent_dim:
        head = {"kernel": head["kernel"].at[:, 1 + active:].set(True),
                "bias": head["bias"].at[1 + active:].set(True)}
        mask["low"]["kernel"] = mask["low"]["kernel"].at[active:config.latent_dim].set(True)
    mask["high"]["Dense_0"] = head
    return mask  # (the LL's inputs: the command first)


def held_values(params, duration: float | None = None) -> dict:
    """What ``held`` weights are held at: zero, but the HL's duration bias at ``duration`` (its
    output in [-1, 1]) where the duration is held."""
    values = jax.tree.map(jnp.zeros_like, params)
    if duration is not None:
        head = values["high"]["Dense_0"]
        values["high"]["Dense_0"] = {**head, "bias": head["bias"].at[0].set(duration)}
    return values


def with_memory_of(params: dict, other: dict) -> dict:
    """``params`` of a policy without ``hl_memory``, with the HL memory layer of ``other``'s."""
    high = params["high"]
    features = {**high.get("ConvFeatures_0", {}),
                "memory": other["high"]["ConvFeatures_0"]["memory"]}
    return {**params, "high": {**high, "ConvFeatures_0": features}}


def count(tree) -> int:
    return int(sum(x.size for x in jax.tree.leaves(tree)))


def parameter_counts(config: PolicyConfig, task_obs_dim: int) -> dict[str, int]:
    """Numbers of HL, LL and all parameters (shapes only; nothing is computed)."""
    policy = Policy(config, task_obs_dim)
    params = jax.eval_shape(policy.init, jax.random.key(0))
    high, low = count(params["high"]), count(params["low"])
    return {"high": high, "low": low, "total": high + low}


def effective_size(counts: dict[str, int], hl_period: float) -> float:
    """The paper's effective policy size: HL parameters per LL step plus the LL's."""
    return counts["high"] / hl_period + counts["low"]
