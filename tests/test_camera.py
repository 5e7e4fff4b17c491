"""The depth camera's pinhole geometry (``envs/camera.py``), without a model or a compile."""

import math

import numpy as np
import pytest

from pixels2legs.envs import camera


@pytest.mark.parametrize("fov_deg", [90.0, 60.0])
def test_column_tangents_are_zero_in_the_middle_and_follow_the_fov_to_the_edges(fov_deg):
    # 9 columns span tan(fov / 2) either side; their centres lie half a column in from the edges
    tangents = camera.column_tangents(camera.CameraConfig(resolution=9, fov_deg=fov_deg))
    edge = math.tan(math.radians(fov_deg / 2)) * 8 / 9
    assert tangents.shape == (9,) and tangents[4] == 0.0
    assert tangents[0] == pytest.approx(edge) and tangents[-1] == pytest.approx(-edge)  # 0: left
    np.testing.assert_allclose(tangents, np.linspace(edge, -edge, 9), atol=1e-12)
