"""brickrl: reinforcement learning on LEGO Mindstorms robots, in simulation, from a PC,
and on the EV3 brick itself."""

__version__ = "0.1.0"

__all__ = ["__version__"]
