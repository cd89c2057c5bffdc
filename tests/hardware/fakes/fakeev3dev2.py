"""python-ev3dev2's names, as the adapter uses them, over ``fakebrick.WORLD``.

Real time passes here (the adapter sleeps with ``time.sleep``), so the world is moved
by the time elapsed since it was last looked at. Python 3.5 syntax.
"""

import time

from fakebrick import WORLD

_START = [None]
_SIDES = {"outB": "left", "outC": "right"}


def _sync():
    now = time.monotonic()
    if _START[0] is not None:
        WORLD.advance((now - _START[0]) * 1000.0)
    _START[0] = now


class SpeedPercent:
    def __init__(self, percent, desc=None):
        self.percent = percent


class LargeMotor:
    count_per_rot = 360

    def __init__(self, address=None, name_pattern="*", name_exact=False, **kwargs):
        self.side = _SIDES[address]
        _sync()

    def on(self, speed, brake=True, block=False):
        _sync()
        WORLD.set_speed(self.side, speed.percent * 10.5)

    def off(self, brake=True):
        _sync()
        WORLD.set_speed(self.side, 0.0)

    @property
    def position(self):
        _sync()
        return int(WORLD.angles[self.side])


class _Sensor:
    def __init__(self, address=None, name_pattern="sensor*", name_exact=False, **kwargs):
        self.address = address
        self.mode = None


class ColorSensor(_Sensor):
    MODE_COL_REFLECT = "COL-REFLECT"

    def value(self, n=0):
        _sync()
        return WORLD.light(self.address)


class InfraredSensor(_Sensor):
    MODE_IR_SEEK = "IR-SEEK"

    def value(self, n=0):
        return -128 if n % 2 else 0


class TouchSensor(_Sensor):
    MODE_TOUCH = "TOUCH"

    def value(self, n=0):
        return 0


_NAMES = {"center": "enter"}


class Button:
    @property
    def buttons_pressed(self):
        _sync()
        return [_NAMES.get(b, b) for b in WORLD.buttons()]


class Leds:
    def set_color(self, group, color, pct=1):
        if group == "LEFT":
            WORLD.log({"event": "leds", "color": color})
