"""The learning: policies, hierarchical rollouts, ARS and its optimizers, the training program,
checkpoints, sweeps, evaluation and the shipped policies. It builds on ``pixels2legs.envs``."""
