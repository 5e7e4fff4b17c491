"""The PMTG trajectory generator: phase, trot symmetry, limits, ranges, jit and vmap."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from pixels2legs.envs import pmtg, robot

DT = 0.002


def test_phase_advances_by_two_pi_f_dt_and_wraps():
    params = pmtg.make_params(frequency=2.0, intensity=0.5)
    _, state = pmtg.step(pmtg.init(), params, DT)
    assert float(state.phase) == pytest.approx(2 * math.pi * 2.0 * DT, rel=1e-5)
    state = pmtg.init(phase=2 * math.pi - 0.001)
    _, state = pmtg.step(state, params, DT)
    assert 0.0 <= float(state.phase) < 0.1
    # 250 steps at 2 Hz are one full cycle: back to the start.
    for _ in range(250):
        _, state = pmtg.step(state, params, DT)
    assert float(state.phase) == pytest.approx(2 * math.pi * 2.0 * DT - 0.001, abs=1e-3)


def test_trot_moves_diagonal_legs_together_and_the_pairs_half_a_cycle_apart():
    params = pmtg.make_params(frequency=2.5, intensity=0.8, height=0.1)
    for phase in np.linspace(0, 2 * math.pi, 17):
        legs = np.asarray(pmtg.motor_targets(pmtg.init(phase), params)).reshape(4, 3)
        fr, fl, rr, rl = legs
        np.testing.assert_allclose(fr, rl, atol=1e-6)
        np.testing.assert_allclose(fl, rr, atol=1e-6)
        shifted = np.asarray(pmtg.motor_targets(pmtg.init(phase + math.pi), params)).reshape(4, 3)
        np.testing.assert_allclose(shifted[1], fr, atol=1e-5)


def test_intensity_zero_and_height_zero_is_the_default_pose():
    params = pmtg.make_params(frequency=3.0, intensity=0.0, height=0.0)
    targets = pmtg.motor_targets(pmtg.init(1.3), params)
    np.testing.assert_allclose(targets, robot.DEFAULT_POSE, atol=1e-6)


def test_stance_feet_move_backwards_and_swing_feet_are_lifted():
    params = pmtg.make_params(frequency=2.0, intensity=1.0)
    before = np.asarray(pmtg.motor_targets(pmtg.init(1.0), params)).reshape(4, 3)
    after = np.asarray(pmtg.motor_targets(pmtg.init(1.1), params)).reshape(4, 3)
    fl = 1  # FL has offset 0: phase 1.0 rad is stance (sin > 0)
    fr = 0  # FR has offset 0.5: phase 1.0 + pi is swing
    assert after[fl, 1] > before[fl, 1]  # hip grows: the stance foot moves towards -x
    assert after[fr, 1] < before[fr, 1]  # the swing foot moves forward
    assert before[fr, 2] < robot.DEFAULT_POSE[2] - 0.5  # knee bent: the swing foot is lifted


def corners_and_random(count=2000, seed=0):
    rng = np.random.default_rng(seed)
    ranges = np.array([pmtg.RANGES[n] for n in pmtg.PARAM_NAMES])
    corners = np.array(np.meshgrid(*ranges)).reshape(pmtg.NUM_PARAMS, -1).T
    random = rng.uniform(ranges[:, 0], ranges[:, 1], size=(count, pmtg.NUM_PARAMS))
    return np.concatenate([corners, random])


def test_targets_stay_inside_the_joint_limits_over_the_whole_parameter_range():
    values = jnp.asarray(corners_and_random())
    phases = jnp.linspace(0.0, 2 * math.pi, 64, endpoint=False)

    def targets(value, phase):
        return pmtg.motor_targets(pmtg.PMTGState(phase), pmtg.PMTGParams(*value))

    grid = jax.jit(jax.vmap(jax.vmap(targets, (None, 0)), (0, None)))(values, phases)
    low, high = robot.JOINT_LIMITS.T
    assert bool(jnp.all((grid >= low) & (grid <= high)))


def test_step_is_jittable_and_vmappable_over_envs():
    batch = 5
    states = pmtg.PMTGState(jnp.linspace(0.0, 3.0, batch))
    params = pmtg.params_from_action(jnp.linspace(-1.0, 1.0, batch * 3).reshape(batch, 3))
    targets, new_states = jax.jit(jax.vmap(pmtg.step, (0, 0, None)))(states, params, DT)
    assert targets.shape == (batch, 12)
    assert new_states.phase.shape == (batch,)
    one, _ = pmtg.step(pmtg.PMTGState(states.phase[2]),
                       jax.tree.map(lambda x: x[2], params), DT)
    np.testing.assert_allclose(targets[2], one, atol=1e-6)


def test_params_from_action_maps_the_unit_box_onto_the_ranges_around_the_trot():
    n = pmtg.NUM_PARAMS
    low = pmtg.params_from_action(-jnp.ones(n))
    middle = pmtg.params_from_action(jnp.zeros(n))
    high = pmtg.params_from_action(jnp.full(n, 5.0))  # clipped to 1
    half = pmtg.params_from_action(jnp.full(n, 0.5))
    for name in pmtg.PARAM_NAMES:
        (lo, hi), nominal = pmtg.RANGES[name], pmtg.NOMINAL[name]
        assert float(getattr(low, name)) == pytest.approx(lo)
        assert float(getattr(middle, name)) == pytest.approx(nominal)
        assert float(getattr(high, name)) == pytest.approx(hi)
        assert float(getattr(half, name)) == pytest.approx((nominal + hi) / 2)


def test_the_papers_three_outputs_leave_the_turn_at_zero_and_the_feet_straight():
    paper = pmtg.params_from_action(jnp.array([[0.3, -0.2, 0.5], [-1.0, 1.0, 0.0]]))
    assert paper.turn.shape == (2,) and not np.any(np.asarray(paper.turn))
    legs = np.asarray(jax.vmap(pmtg.motor_targets, (None, 0))(pmtg.init(0.7), paper))
    np.testing.assert_array_equal(legs.reshape(2, 4, 3)[:, :, 0], 0.0)  # abduction: default


def test_turn_swings_front_and_rear_feet_sideways_in_opposite_senses():
    params = pmtg.make_params(frequency=2.0, intensity=0.3, turn=1.0)
    phase = 0.4
    legs = np.asarray(pmtg.motor_targets(pmtg.init(phase), params)).reshape(4, 3)
    cos = np.cos(np.asarray(pmtg.leg_phases(pmtg.init(phase))))
    expected = pmtg.TURN_AMPLITUDE * np.asarray(pmtg.FRONT) * cos
    np.testing.assert_allclose(legs[:, 0], expected, atol=1e-6)
    assert legs[0, 0] * legs[3, 0] < 0  # FR and RL step together, sideways in opposite senses
    left = pmtg.make_params(frequency=2.0, intensity=0.3, turn=-1.0)
    mirrored = np.asarray(pmtg.motor_targets(pmtg.init(phase), left)).reshape(4, 3)
    np.testing.assert_allclose(mirrored[:, 0], -legs[:, 0], atol=1e-6)
    np.testing.assert_allclose(mirrored[:, 1:], legs[:, 1:], atol=1e-6)


@pytest.mark.parametrize("name, value", [("frequency", 4.5), ("intensity", -0.1),
                                         ("height", 0.9), ("turn", -1.5)])
def test_parameters_outside_their_range_give_a_one_line_error(name, value):
    values = {"frequency": 2.0, "intensity": 0.5, "height": 0.0, "turn": 0.0, name: value}
    with pytest.raises(ValueError, match=f"PMTG {name} {value} is outside") as info:
        pmtg.make_params(**values)
    assert "\n" not in str(info.value)
