from fakeev3dev2 import Leds  # noqa: F401
