"""The simulation: the Laikago in MJX, the PMTG trajectory generator, the depth camera, and the
three tasks (curved cliff, maze traversal, goal finding) as ``reset`` / ``step`` functions.
Nothing here knows of policies or training."""
