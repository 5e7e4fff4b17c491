"""pixels2legs: hierarchical quadruped locomotion from depth pixels, trained with ARS in MJX.

Layers, each importing only those below it: ``envs`` (the simulation and the tasks), ``learn``
(policies, rollouts, ARS, training, evaluation), ``plots`` (pictures of worlds and paths, the
renderer's OpenGL backend), ``apps`` (the command-line tools, ``python -m pixels2legs.<tool>``)
and ``bench``. Importing the package changes no global setting: its programs ask for full
float32 precision themselves (``pixels2legs.precision``).
"""

__version__ = "0.1.0"
