"""The command-line tools (``python -m pixels2legs.<tool>``): train, evaluate, render, sweep,
show, latent, probe_hl and demo. Each builds on the library; none imports another."""
