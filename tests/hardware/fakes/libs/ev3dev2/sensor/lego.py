from fakeev3dev2 import ColorSensor, InfraredSensor, TouchSensor  # noqa: F401
