"""The Brick interface: what a task needs from a robot, and nothing more.

The simulator (``brickrl.sim``), the hardware adapters (``brickrl.hardware``) and the
remote client all implement it, so a task runs the same code on all of them. Every
call that does I/O is a method; readings have the EV3's units and ranges
(docs/ev3-facts.md), and "nothing detected" is ``None``.

Motors and sensors are named by role ("left", "right", "front", ...), not by port;
each implementation maps roles to its ports.
"""


class Brick:
    """Base class documenting the interface; each method raises until implemented."""

    def drive(self, left, right):
        """Set the two drive motors' power, -100..100 (% of full speed); they keep
        running until the next call or ``stop``."""
        raise NotImplementedError

    def stop(self):
        """Stop every motor."""
        raise NotImplementedError

    def light(self, sensor):
        """Reflected light of colour/light sensor ``sensor``, 0..100 (%)."""
        raise NotImplementedError

    def beacon(self):
        """The IR beacon as (distance 0..100, heading -25..25), or (None, None) when
        it is not detected. One heading unit is about 3 degrees."""
        raise NotImplementedError

    def touch(self, sensor):
        """Whether touch sensor ``sensor`` is pressed."""
        raise NotImplementedError

    def angle(self, motor):
        """Rotation of motor ``motor`` since start, in degrees (1 degree resolution)."""
        raise NotImplementedError

    def wait(self, ms):
        """Let ``ms`` milliseconds pass with the motors as set (the papers' delay loop)."""
        raise NotImplementedError

    def millis(self):
        """A millisecond clock."""
        raise NotImplementedError

    def buttons(self):
        """The names of the brick buttons pressed now ("left", "right", "up", "down",
        "center"), as a list."""
        raise NotImplementedError

    def prompt(self, surface):
        """Tell the robot what its user is being asked to do while calibrating ("light":
        sensors over the paper, "dark": over the line). A real brick may show it; a
        simulated user acts on it (``serve --sim``). By default it does nothing."""
