"""Run an exported ev3dev folder's program over the real python-ev3dev2 on a fake sysfs.

Usage: ``python ev3dev_harness.py FOLDER SYSFS_ROOT`` with python-ev3dev2's source,
this folder and tests/hardware on PYTHONPATH (Python 3.5 syntax: it runs under ev3dev's
CPython 3.5.3). The motors and colour sensors go through the library's own code, its
files under ``SYSFS_ROOT`` (a new folder) moved by ``fakebrick.WORLD`` through
``hwkit.FakeSysfs``; time is the fake's (the brick's ``sleep`` and ``clock``), so a run
is the same on every machine. The buttons and LEDs cannot be faked in sysfs (the library
reads buttons from /dev/input, and its ``fake`` platform has no LEDs): they come from
the button script and go to the event log, as with ``fakebrick``.
"""

import sys

FOLDER, ROOT = sys.argv[1], sys.argv[2]
sys.path.insert(0, FOLDER)

import ev3dev2  # noqa: E402
from fakebrick import WORLD  # noqa: E402
from hwkit import FakeSysfs  # noqa: E402

ev3dev2.Device.DEVICE_ROOT_PATH = ROOT
_set = ev3dev2.Device._set_attribute


def _set_and_truncate(device, attribute, name, value):
    # sysfs replaces a value on each write; the library writes through r+ at offset 0.
    attribute = _set(device, attribute, name, value)
    attribute.truncate()
    return attribute


ev3dev2.Device._set_attribute = _set_and_truncate

PORTS = {"left": "in1", "right": "in4"}
DPS_PER_PERCENT = 10.5  # 1050 deg/s at 100% (docs/ev3-facts.md)


class World:
    """``fakebrick.WORLD`` as ``FakeSysfs`` moves a world."""

    def light(self, role):
        return WORLD.light(PORTS[role])

    def beacon(self):
        return None, None

    def angle(self, side):
        return int(WORLD.angles[side])

    def drive(self, left, right):
        WORLD.set_speed("left", left * DPS_PER_PERCENT)
        WORLD.set_speed("right", right * DPS_PER_PERCENT)

    def advance(self, ms):
        WORLD.advance(ms)


class Buttons:
    @property
    def buttons_pressed(self):
        return ["enter" if b == "center" else b for b in WORLD.buttons()]


class Leds:
    def set_color(self, group, color, pct=1):
        if group == "LEFT":
            WORLD.log({"event": "leds", "color": color})


def main():
    from brickrl.hardware.ev3dev2 import Ev3dev2Brick
    from brickrl.hardware.program import Program, read_json

    ports = read_json(FOLDER + "/program.json")["ports"]
    sysfs = FakeSysfs(ROOT, World(), {ports["left"]: "left", ports["right"]: "right"},
                      dict((port, ("color", role)) for role, port in ports["lights"].items()))
    brick = Ev3dev2Brick(buttons=Buttons(), leds=Leds(), sleep=sysfs.step, clock=sysfs.clock, **ports)
    Program(brick, FOLDER).run()


main()
