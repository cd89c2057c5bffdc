"""A fake EV3 for running the exported brick program without a brick.

Pure Python in Python 3.5 syntax, so it runs under the ``micropython`` executable and
under CPython alike. ``LineWorld`` is a tiny simulated robot: a Roverbot-like robot
(two light sensors 100 mm ahead of the axle, 10 mm either side) over a straight black
line 40 mm wide along the x axis. The classes below it mimic the Pybricks v2.0 names
the adapter uses, with the stubs' signatures (checked by tests/hardware/test_fakes.py);
``fakeev3dev2`` mimics python-ev3dev2's over the same world.

Driven by two environment variables:
    FAKE_BRICK_SCRIPT: a JSON file ``{"buttons": [[n, ["center"]], ...]}``: after
        ``n`` polls that see nothing pressed, one poll sees those buttons. An entry
        ``[n, "raise"]`` raises RuntimeError instead (a fault mid-run). A press of
        "center" also puts the robot back at the start, as a user carries it back,
        or, with a third item ``[n, ["center"], y_mm]``, ``y_mm`` off the line.
    FAKE_BRICK_LOG: a file that gets one JSON line per event (motor powers, show).

No kinder than the brick: each reading or motor command through the Pybricks names
takes ``IO_MS`` of the world's time (about 1 ms per sysfs access on the brick,
docs/ev3-facts.md), so a program that sleeps a whole period after its I/O falls behind; the
screen keeps only the first ``SCREEN_COLUMNS`` characters
of a printed line, as Pybricks v2.0's does, and the log says what colour a person sees
(YELLOW, (30, 255, 0) on red and green LEDs, looks GREEN). Runs under the v1.11 core too,
so it imports the ``u`` modules where the plain ones are missing.
"""

import math

try:
    import ujson as json
    import uos as os
except ImportError:
    import json
    import os

SCREEN_COLUMNS = 26
IO_MS = 1
SEEN = {"GREEN": "green", "YELLOW": "green", "ORANGE": "orange", "RED": "red", None: "off"}

WHEEL_MM = 56.0
AXLE_MM = 120.0
MAX_DPS = 1050.0
SENSORS = {"S1": (100.0, 10.0), "S4": (100.0, -10.0), "in1": (100.0, 10.0), "in4": (100.0, -10.0)}


class LineWorld:
    def __init__(self):
        self.time_ms = 0
        self.speeds = {"left": 0.0, "right": 0.0}
        self.angles = {"left": 0.0, "right": 0.0}
        self.place()
        path = os.getenv("FAKE_BRICK_SCRIPT")
        self.script = []
        if path:
            with open(path) as f:
                self.script = json.load(f)["buttons"]
        self.polls = 0
        self.log_path = os.getenv("FAKE_BRICK_LOG")

    def place(self):
        self.x, self.y, self.theta = 0.0, 0.0, 0.05

    def log(self, event):
        if self.log_path:
            event["t"] = self.time_ms
            with open(self.log_path, "a") as f:
                f.write(json.dumps(event) + "\n")

    def set_speed(self, side, dps):
        if self.speeds[side] != dps:
            self.speeds[side] = dps
            self.log({"event": "motors", "dps": [self.speeds["left"], self.speeds["right"]]})

    def advance(self, ms):
        dt = ms / 1000.0
        mm = math.pi * WHEEL_MM / 360.0
        dl, dr = self.speeds["left"] * dt, self.speeds["right"] * dt
        self.angles["left"] += dl
        self.angles["right"] += dr
        ds = (dl + dr) * mm / 2.0
        self.theta += (dr - dl) * mm / AXLE_MM
        self.x += ds * math.cos(self.theta)
        self.y += ds * math.sin(self.theta)
        self.time_ms += ms

    def light(self, port):
        forward, left = SENSORS[port]
        y = self.y + math.sin(self.theta) * forward + math.cos(self.theta) * left
        if abs(y) > 400:
            return 0
        return 8 if abs(y) < 20 else 75

    def buttons(self):
        """What the next poll sees, from the script."""
        if not self.script:
            # Let the last press be released, then refuse to wait forever.
            self.polls += 1
            if self.polls > 100:
                raise RuntimeError("the button script is exhausted")
            return []
        n, pressed = self.script[0][:2]
        if self.polls < n:
            self.polls += 1
            return []
        entry = self.script.pop(0)
        self.polls = 0
        if pressed == "raise":
            raise RuntimeError("scripted fault")
        if "center" in pressed:
            self.place()
            if len(entry) > 2:
                self.y = float(entry[2])
        self.log({"event": "buttons", "pressed": pressed})
        return pressed


WORLD = LineWorld()


# -- Pybricks v2.0 names ------------------------------------------------------------

class Port:
    A, B, C, D = "A", "B", "C", "D"
    S1, S2, S3, S4 = "S1", "S2", "S3", "S4"


class Direction:
    CLOCKWISE, COUNTERCLOCKWISE = "CLOCKWISE", "COUNTERCLOCKWISE"


class Button:
    LEFT, RIGHT, UP, DOWN, CENTER, BEACON = "left", "right", "up", "down", "center", "beacon"


class Color:
    BLACK, RED, GREEN, YELLOW, ORANGE, WHITE = "BLACK", "RED", "GREEN", "YELLOW", "ORANGE", "WHITE"


_SIDES = {"B": "left", "C": "right"}


class Motor:
    def __init__(self, port, positive_direction=Direction.CLOCKWISE, gears=None):
        self.side = _SIDES[port]

    def run(self, speed):
        WORLD.set_speed(self.side, float(speed))
        WORLD.advance(IO_MS)

    def stop(self):
        WORLD.set_speed(self.side, 0.0)
        WORLD.advance(IO_MS)

    def angle(self):
        value = int(WORLD.angles[self.side])
        WORLD.advance(IO_MS)
        return value


class ColorSensor:
    def __init__(self, port):
        self.port = port

    def reflection(self):
        value = WORLD.light(self.port)
        WORLD.advance(IO_MS)
        return value


class InfraredSensor:
    def __init__(self, port):
        self.port = port

    def beacon(self, channel):
        return None, None


class TouchSensor:
    def __init__(self, port):
        self.port = port

    def pressed(self):
        return False


class Image:
    def __init__(self, source, sub=False):
        self.lines = []

    def clear(self):
        self.lines = []

    def print(self, *args, sep=" ", end="\n"):
        self.lines.append(sep.join(str(a) for a in args))


class ColorLight:
    def __init__(self):
        self.color = None

    def on(self, color):
        self.color = color
        WORLD.log({"event": "light", "seen": SEEN[color]})

    def off(self):
        self.color = None
        WORLD.log({"event": "light", "seen": "off"})


class KeyPad:
    def pressed(self):
        value = WORLD.buttons()
        WORLD.advance(IO_MS)
        return value


class _Screen(Image):
    def print(self, *args, sep=" ", end="\n"):
        Image.print(self, *args, sep=sep, end=end)
        self.lines[-1] = self.lines[-1][:SCREEN_COLUMNS]
        WORLD.log({"event": "show", "text": self.lines[-1], "light": EV3Brick.light.color})


class EV3Brick:
    screen = _Screen("_screen_")
    light = ColorLight()
    buttons = KeyPad()


def wait(time):
    WORLD.advance(time)


class StopWatch:
    def time(self):
        return int(WORLD.time_ms)
