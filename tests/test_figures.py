"""Learning curves read from a run directory: every x axis the figures offer, no compilation."""

import numpy as np
import pytest

from pixels2legs.learn import ars, checkpoints, figures, progress
from pixels2legs.learn.trainer import TrainConfig


@pytest.fixture
def run_dir(tmp_path):
    config = TrainConfig(ars=ars.ARSConfig(directions=4, top=2, episodes=3))
    checkpoints.save_config_dict(tmp_path, config.to_dict())
    rows = [{"iteration": i, "env_steps": 1e6 * i, "mean_return": 0.5 * i, "seconds": 2.0 + i}
            for i in (1, 2, 3)]
    progress.write_rows(tmp_path / progress.CSV_FILE, rows, list(rows[0]))
    return tmp_path


@pytest.mark.parametrize("x, expected", [("iteration", [1, 2, 3]),
                                         ("episodes", [24, 48, 72]),  # 2 x 4 directions x 3
                                         ("env_steps", [1.0, 2.0, 3.0]),
                                         ("seconds", [3.0, 7.0, 12.0])])  # summed: 3, 3+4, 3+4+5
def test_curve_axes(run_dir, x, expected):
    xs, ys = figures.curve(run_dir, x)
    np.testing.assert_allclose(xs, expected)
    np.testing.assert_allclose(ys, [0.5, 1.0, 1.5])
    assert x in figures.X_AXES
