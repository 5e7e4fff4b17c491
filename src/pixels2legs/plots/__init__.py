"""Pictures: top views of a task's worlds, the robot and evaluated paths (``worlds``), and
the choice of MuJoCo's OpenGL backend for offscreen rendering (``gl``)."""
