from fakebrick import EV3Brick  # noqa: F401
