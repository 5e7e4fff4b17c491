"""Pictures of the worlds: top views of a task's worlds, the robot, and evaluated paths."""
