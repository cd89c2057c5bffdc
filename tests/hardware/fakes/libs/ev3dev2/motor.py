from fakeev3dev2 import LargeMotor, SpeedPercent  # noqa: F401
