"""The simulator as a ``core.brick.Brick``: the same task code drives it and a real EV3."""

from brickrl.core.brick import Brick


class SimBrick(Brick):
    """A Brick over a ``world.World``. ``wait`` advances simulated time; no real time passes.
    Reads and drive commands take the world's ``timing`` (``timing.Timing``) in
    simulated time, during which the robot moves on.

    Args:
        world: the simulated robot.
        buttons: a callable returning the pressed buttons (for scripted tests).
    """

    def __init__(self, world, buttons=None):
        self.world = world
        self._buttons = buttons

    def drive(self, left, right):
        self.world.drive(left, right)
        self._spend(self.world.timing.drive_ms)

    def stop(self):
        self.world.drive(0, 0)

    def light(self, sensor):
        value = self.world.light(sensor)
        self._spend(self.world.timing.read_ms)
        return value

    def beacon(self):
        reading = self.world.beacon()
        self._spend(2 * self.world.timing.read_ms)  # distance and heading
        return reading

    def touch(self, sensor):
        raise ValueError("robot {} has no touch sensor {!r}".format(self.world.robot.name, sensor))

    def angle(self, motor):
        value = self.world.angle(motor)
        self._spend(self.world.timing.read_ms)
        return value

    def wait(self, ms):
        self.world.advance(ms)

    def millis(self):
        return int(self.world.time_ms)

    def buttons(self):
        return list(self._buttons()) if self._buttons else []

    def _spend(self, ms):
        if ms:
            self.world.advance(ms)
