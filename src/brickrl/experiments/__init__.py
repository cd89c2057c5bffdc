"""Experiments on the PC: the agent registry, demos, and later the trainer and sweeps."""
