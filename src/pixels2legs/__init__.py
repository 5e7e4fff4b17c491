"""pixels2legs: hierarchical quadruped locomotion from depth pixels, trained with ARS in MJX.

Importing the package sets JAX's default matmul precision to "highest": on GPUs with TF32
matrix units the default precision makes MJX physics and ray casts visibly inexact, for a few
percent of speed (measured in the project's notes). Override it after import if you must.
"""

import jax

jax.config.update("jax_default_matmul_precision", "highest")

__version__ = "0.1.0"
