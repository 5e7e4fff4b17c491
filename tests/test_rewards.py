"""The paper's reward formulas on hand-computed cases (no physics needed)."""

from types import SimpleNamespace

import jax.numpy as jnp
import pytest

from pixels2legs.envs import cliff, maze, world


def at(x, y):
    qpos = jnp.zeros(19).at[0].set(x).at[1].set(y).at[2].set(0.43).at[3].set(1.0)
    return SimpleNamespace(qpos=qpos)


def goal_task(reward="paper"):
    """Goal finding's reward methods without its model (the reward reads only the config)."""
    task = maze.Goal.__new__(maze.Goal)
    task.config = maze.MazeConfig(goal_reward=reward)
    return task


GOAL_WORLD = world.World(geom_pos=jnp.zeros((1, 3)), geom_quat=jnp.zeros((1, 4)),
                         goal=jnp.array([5.5, 5.5]))


@pytest.mark.parametrize("dx, expected", [(0.001, 0.001), (0.01, 0.002), (-0.01, -0.002),
                                          (0.0, 0.0)])
def test_cliff_reward_is_capped_forward_progress(dx, expected):
    reward = cliff.Cliff.reward(None, at(1.0, 0.3), at(1.0 + dx, 0.2), None)
    assert float(reward) == pytest.approx(expected, abs=1e-7)


@pytest.mark.parametrize("before, after, expected", [
    ((3.0, 4.0), (3.0006, 4.0008), 0.001),  # 1 mm further from the origin
    ((3.0, 4.0), (3.03, 4.04), 0.002),  # 5 cm in one step: capped
    ((3.0, 4.0), (2.97, 3.96), -0.002),
    ((3.0, 4.0), (4.0, 3.0), 0.0),  # sideways on the circle: no progress
])
def test_maze_reward_is_capped_distance_from_the_origin(before, after, expected):
    reward = maze.Maze.traversal_reward(None, at(*before), at(*after))
    assert float(reward) == pytest.approx(expected, abs=1e-6)


def test_goal_reward_weights_goal_progress_by_distance_from_the_origin():
    # From (0, -2) to (0, -2.001): 1 mm away from the origin, 0.806 mm away from the goal.
    # w = 2.001 / |(5.5, 5.5)| = 0.257256; r = w * (-0.000806) + (1 - w) * 0.001.
    reward = goal_task().reward(at(0.0, -2.0), at(0.0, -2.001), GOAL_WORLD)
    assert float(reward) == pytest.approx(0.257256 * -0.00080646 + 0.742744 * 0.001, abs=2e-7)


def test_goal_reward_at_the_start_is_the_traversal_reward_and_near_the_goal_the_goal_term():
    task = goal_task()
    # Moving 1 mm towards the goal from the origin: w = 0.001 / 7.78 ~ 0, traversal term 1 mm.
    r = task.reward(at(0.0, 0.0), at(0.000707107, 0.000707107), GOAL_WORLD)
    assert float(r) == pytest.approx(0.001, abs=1e-6)
    # At the goal's distance from the origin (w = 1, clipped beyond) only the goal term counts.
    r = task.reward(at(5.5, -5.5), at(5.5, -5.499), GOAL_WORLD)
    assert float(r) == pytest.approx(0.001, abs=1e-6)
    r = task.reward(at(8.0, 8.0), at(7.99, 7.99), GOAL_WORLD)  # w clipped to 1; both capped
    assert float(r) == pytest.approx(0.002, abs=1e-7)


def test_the_progress_reward_pays_for_turning_to_a_goal_behind_where_the_papers_does_not():
    """1 mm straight away from a goal behind, near the start: the paper's w is about 0 there,
    so the step pays as walking away from the start; with w = 1 (``progress``) it costs."""
    before, after = at(-0.0707107, -0.0707107), at(-0.0714178, -0.0714178)  # 0.1 m -> 0.101 m
    paper, progress = goal_task("paper"), goal_task("progress")
    assert float(paper.goal_weight(after, GOAL_WORLD)) == pytest.approx(0.101 / 7.7782, abs=1e-5)
    assert float(paper.reward(before, after, GOAL_WORLD)) == pytest.approx(
        0.001 * (1 - 2 * 0.101 / 7.7782), abs=1e-6)
    assert float(progress.goal_weight(after, GOAL_WORLD)) == 1.0
    assert float(progress.reward(before, after, GOAL_WORLD)) == pytest.approx(-0.001, abs=1e-6)
    with pytest.raises(ValueError, match="goal reward 'both' is not one of paper, progress"):
        maze.MazeConfig(goal_reward="both")
