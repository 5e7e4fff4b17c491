"""MuJoCo's OpenGL backend for offscreen rendering, chosen before MuJoCo is imported.

MuJoCo binds its OpenGL backend (``MUJOCO_GL``) when it is first imported, so a process that
renders must choose one first: ``choose_gl_backend()`` keeps ``MUJOCO_GL`` if set, else sets the
first of EGL and OSMesa that renders (each tried in a fresh interpreter). ``python -m
pixels2legs.render`` does this before it imports anything else; a notebook calls it in its
first cell. This module imports nothing of MuJoCo.
"""

from __future__ import annotations

import os
import subprocess
import sys

GL_BACKENDS = ("egl", "osmesa")
GL_PROBE = ("import mujoco; renderer = mujoco.Renderer(mujoco.MjModel.from_xml_string("
            "'<mujoco/>'), 8, 8); renderer.render(); renderer.close()")
NO_GL = ("no OpenGL renderer (tried egl, osmesa): install libosmesa6 (apt-get install "
         "libosmesa6) or an EGL driver, or set MUJOCO_GL")
GL_TOO_LATE = ("mujoco was imported before an OpenGL backend was chosen; set MUJOCO_GL=egl or "
               "MUJOCO_GL=osmesa before starting Python, or run python -m pixels2legs.render")


def gl_works(backend: str) -> bool:
    """Whether MuJoCo renders with ``backend`` (tried in a fresh interpreter: a failed OpenGL
    binding cannot be undone in this one)."""
    env = {**os.environ, "MUJOCO_GL": backend, "PYOPENGL_PLATFORM": backend}
    try:
        probe = subprocess.run([sys.executable, "-c", GL_PROBE], env=env, capture_output=True,
                               timeout=120, check=False)
    except (OSError, subprocess.TimeoutExpired):
        return False
    return probe.returncode == 0


def choose_gl_backend() -> str | None:
    """``MUJOCO_GL`` if set, else the first of GL_BACKENDS that renders, set for this process."""
    if os.environ.get("MUJOCO_GL"):
        return os.environ["MUJOCO_GL"]
    for backend in GL_BACKENDS:
        if gl_works(backend):
            os.environ["MUJOCO_GL"] = os.environ["PYOPENGL_PLATFORM"] = backend
            return backend
    return None
