"""``mujoco.mjx`` imported without the two lines it prints when its optional Warp backend is
missing ("Failed to import warp", "Failed to import mujoco_warp"): the package runs MJX on
JAX and never uses Warp. Every other line the import prints passes through unchanged. The
package's modules take MJX from here: ``from pixels2legs.envs._quiet_mjx import mjx``."""

from __future__ import annotations

import contextlib
import io
import sys

WARP_LINES = ("Failed to import warp:", "Failed to import mujoco_warp:")


def import_mjx():
    """``mujoco.mjx``, imported once with the Warp lines dropped."""
    if "mujoco.mjx" in sys.modules:
        return sys.modules["mujoco.mjx"]
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        from mujoco import mjx
    kept = [line for line in printed.getvalue().splitlines() if not line.startswith(WARP_LINES)]
    if kept:
        print("\n".join(kept))
    return mjx


mjx = import_mjx()
