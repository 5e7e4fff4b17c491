"""Policies Modulating Trajectory Generators (PMTG, Iscen et al. 2018) for the Laikago trot.

A pure trajectory generator: the state is one phase, the parameters are set by the policy every
step, and ``step`` returns the 12 motor targets of the documented joint order.

Parameters and their ranges (``RANGES``; ``step`` clips into them, ``make_params`` refuses values
outside them):

- ``frequency`` in [0, 4] Hz: cycles of the gait per second (0 stops the legs).
- ``intensity`` in [0, 1]: scales the fore-aft swing (``SWING_AMPLITUDE`` rad of hip at 1) and the
  foot lift (``LIFT`` rad of leg extension at 1).
- ``height`` in [-0.5, 0.5] rad: leg extension offset; 0 is the default standing pose, positive
  straightens the legs (taller), negative bends them.
- ``turn`` in [-1, 1]: a sideways swing of the feet, front and rear legs in opposite senses
  (``TURN_AMPLITUDE`` rad of abduction at 1), which yaws the trunk: positive turns left. Not the
  paper's: its LL sets the first three (``PAPER_PARAMS``); an LL with a fourth output sets this
  one too (``PolicyConfig.tg_turn``), otherwise it stays 0.

Per leg k with phase phi_k = phase + 2 pi offset_k, in stance (sin phi_k >= 0) and swing:

    swing_k     = intensity * SWING_AMPLITUDE * cos(phi_k)           (+ = foot forward)
    extension_k = height + intensity * a * sin(phi_k),  a = STANCE_DEPTH or LIFT
    hip_k  = hip_0 - swing_k - extension_k / 2
    knee_k = knee_0 + extension_k
    abduction_k = abduction_0 + turn * TURN_AMPLITUDE * front_k * cos(phi_k),  front_k = +1 or -1

(hip_0, knee_0) is the default pose; the -extension/2 on the hip keeps the foot under the hip.
In stance the foot moves backwards: that is what drives the robot forward. For every parameter
inside its range the targets lie inside the joint limits.
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
from flax import struct

from pixels2legs.envs import robot

RANGES = {"frequency": (0.0, 4.0), "intensity": (0.0, 1.0), "height": (-0.5, 0.5),
          "turn": (-1.0, 1.0)}
PARAM_NAMES = tuple(RANGES)
NUM_PARAMS = len(PARAM_NAMES)
PAPER_PARAMS = 3  # frequency, intensity, height: what the paper's LL sets
SWING_AMPLITUDE = 0.5
TURN_AMPLITUDE = 0.1
LIFT = 0.9
STANCE_DEPTH = 0.1

# The documented open-loop trot: what a policy output of zero runs (``params_from_action``).
NOMINAL = {"frequency": 2.5, "intensity": 0.3, "height": -0.1, "turn": 0.0}

# Phase offsets in cycles, legs FR, FL, RR, RL: diagonal pairs (FR, RL) and (FL, RR) move together.
TROT_OFFSETS = (0.5, 0.0, 0.0, 0.5)
FRONT = (1.0, 1.0, -1.0, -1.0)  # the sense of each leg's turning swing: front +1, rear -1


@struct.dataclass
class PMTGState:
    phase: jax.Array  # gait phase in [0, 2 pi)


@struct.dataclass
class PMTGParams:
    frequency: jax.Array
    intensity: jax.Array
    height: jax.Array
    turn: jax.Array


def wrap(angle) -> jax.Array:
    """The angle in [0, 2 pi) as float32 (a plain mod of a tiny negative angle rounds to 2 pi)."""
    angle = jnp.mod(jnp.asarray(angle, dtype=jnp.float32), 2 * math.pi)
    return jnp.where(angle >= 2 * math.pi, 0.0, angle)


def init(phase: float = 0.0) -> PMTGState:
    return PMTGState(phase=wrap(phase))


def make_params(frequency: float, intensity: float, height: float = 0.0,
                turn: float = 0.0) -> PMTGParams:
    """Parameters from plain numbers, with a one-line error for a value outside its range."""
    values = {"frequency": frequency, "intensity": intensity, "height": height, "turn": turn}
    for name, value in values.items():
        low, high = RANGES[name]
        if not low <= float(value) <= high:
            raise ValueError(f"PMTG {name} {value} is outside its range [{low}, {high}]")
    return PMTGParams(**{k: jnp.asarray(v, dtype=jnp.float32) for k, v in values.items()})


def params_from_action(action: jax.Array) -> PMTGParams:
    """Map a policy output in [-1, 1]^k onto the first k of ``PARAM_NAMES`` (k is 3, the
    paper's, or 4), piecewise linearly: -1 is the low end, 0 the ``NOMINAL`` trot, 1 the high
    end. The parameters the output leaves out keep their nominal values."""
    action = jnp.clip(action, -1.0, 1.0)
    names = PARAM_NAMES[:action.shape[-1]]
    low = jnp.array([RANGES[n][0] for n in names])
    high = jnp.array([RANGES[n][1] for n in names])
    nominal = jnp.array([NOMINAL[n] for n in names])
    values = nominal + action * jnp.where(action >= 0.0, high - nominal, nominal - low)
    given = {n: values[..., i] for i, n in enumerate(names)}
    return PMTGParams(**{n: given.get(n, jnp.full(action.shape[:-1], NOMINAL[n]))
                         for n in PARAM_NAMES})


def clip_params(params: PMTGParams) -> PMTGParams:
    return PMTGParams(*(jnp.clip(getattr(params, n), *RANGES[n]) for n in PARAM_NAMES))


def leg_phases(state: PMTGState, offsets=TROT_OFFSETS) -> jax.Array:
    """The four legs' phases (rad, in [0, 2 pi)) for the gait's offsets."""
    return wrap(state.phase + 2 * math.pi * jnp.asarray(offsets))


def observation(state: PMTGState) -> jax.Array:
    """What the policy sees of the TG: (cos phase, sin phase)."""
    return jnp.stack([jnp.cos(state.phase), jnp.sin(state.phase)])


def motor_targets(state: PMTGState, params: PMTGParams) -> jax.Array:
    """The 12 motor targets at the current phase (documented joint order)."""
    params = clip_params(params)
    phi = leg_phases(state)
    swing = params.intensity * SWING_AMPLITUDE * jnp.cos(phi)
    depth = jnp.where(jnp.sin(phi) >= 0.0, STANCE_DEPTH, LIFT)
    extension = params.height + params.intensity * depth * jnp.sin(phi)
    default = jnp.asarray(robot.DEFAULT_POSE).reshape(4, 3)
    abduction = default[:, 0] + params.turn * TURN_AMPLITUDE * jnp.asarray(FRONT) * jnp.cos(phi)
    hip = default[:, 1] - swing - 0.5 * extension
    knee = default[:, 2] + extension
    return jnp.stack([abduction, hip, knee], axis=-1).reshape(robot.NUM_MOTORS)


def step(state: PMTGState, params: PMTGParams, dt: float) -> tuple[jax.Array, PMTGState]:
    """Advance the phase by 2 pi f dt, then return (motor targets, new state)."""
    frequency = jnp.clip(params.frequency, *RANGES["frequency"])
    new_state = PMTGState(phase=wrap(state.phase + 2 * math.pi * frequency * dt))
    return motor_targets(new_state, params), new_state
