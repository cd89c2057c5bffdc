"""The simulator as a ``core.brick.Brick``: the same task code drives it and a real EV3."""

from brickrl.core.brick import Brick


class SimBrick(Brick):
    """A Brick over a ``world.World``. ``wait`` advances simulated time; no real time passes.

    Args:
        world: the simulated robot.
        buttons: a callable returning the pressed buttons (for scripted tests).
    """

    def __init__(self, world, buttons=None):
        self.world = world
        self._buttons = buttons

    def drive(self, left, right):
        self.world.drive(left, right)

    def stop(self):
        self.world.drive(0, 0)

    def light(self, sensor):
        return self.world.light(sensor)

    def beacon(self):
        return self.world.beacon()

    def touch(self, sensor):
        raise ValueError("robot {} has no touch sensor {!r}".format(self.world.robot.name, sensor))

    def angle(self, motor):
        return self.world.angle(motor)

    def wait(self, ms):
        self.world.advance(ms)

    def millis(self):
        return int(self.world.time_ms)

    def buttons(self):
        return list(self._buttons()) if self._buttons else []
