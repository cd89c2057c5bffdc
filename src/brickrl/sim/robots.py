"""The papers' robots, as geometry and drive parameters.

Positions are in the robot's frame, in mm: ``forward`` from the drive axle's centre,
``left`` of the centre line. Motor speeds follow each robot's ``motors.MotorModel``; a
robot may bring its own light sensors' ``sensors.LightModel`` (else the world's).
``docs/papers-robots.md`` says what each profile is for and where its numbers come from.
"""

from dataclasses import dataclass, field

from .light_drift import LightDrift
from .motors import EV3_LINEAR, RCX_HYPOTHESIS, MotorModel
from .sensors import LightModel


@dataclass(frozen=True)
class RobotSpec:
    """A differential-drive robot.

    Attributes:
        name: for messages.
        wheel_diameter_mm: wheel (or track sprocket) diameter.
        axle_mm: distance between the two wheels or tracks.
        body_radius_mm: the body's reach from the axle centre, for collisions.
        light_sensors: role -> (forward, left) position of each light sensor.
        ir_sensor: (forward, left) position of the infrared sensor, or None.
        motors: the ``MotorModel`` from power to wheel speed.
        turn_efficiency: fraction of the ideal turn rate achieved; tracks skid when
            they turn, wheels hardly do.
        slip: each sub-step, each side loses a random fraction up to this of its motion.
        light: its light sensors' ``LightModel``, or None: the one the world is given.
        doc: what the profile is for, one line (``brickrl tasks``).
    """

    name: str
    wheel_diameter_mm: float
    axle_mm: float
    body_radius_mm: float
    light_sensors: dict = field(default_factory=dict)
    ir_sensor: tuple = None
    motors: MotorModel = EV3_LINEAR
    turn_efficiency: float = 1.0
    slip: float = 0.0
    light: LightModel = None
    doc: str = ""

    def check_sensors(self):
        """Refuse sensors placed outside the body: they could not be mounted."""
        places = dict(self.light_sensors)
        if self.ir_sensor is not None:
            places["ir"] = self.ir_sensor
        for role, (forward, left) in places.items():
            if (forward ** 2 + left ** 2) ** 0.5 > self.body_radius_mm:
                raise ValueError("sensor {!r} at ({}, {}) mm lies outside the robot (reach {} mm)".format(
                    role, forward, left, self.body_radius_mm))
        return self


# Vamplew's Roverbot with two light sensors side by side at the front, 20 mm apart,
# so that both fit over the 40 mm line; EV3 tyres of 56 mm.
ROVERBOT = RobotSpec("roverbot", wheel_diameter_mm=56.0, axle_mm=120.0, body_radius_mm=130.0,
                     light_sensors={"left": (100.0, 10.0), "right": (100.0, -10.0)},
                     doc="for classes (the default): the EV3 Roverbot a class builds, regulated motors and the "
                         "EV3 sensor; learns to lap in a few episodes")

# The SOQ paper's tracked EV3 robot with an infrared sensor at the front.
TRACKED = RobotSpec("tracked", wheel_diameter_mm=40.0, axle_mm=140.0, body_radius_mm=120.0,
                    ir_sensor=(90.0, 0.0), turn_efficiency=0.75, slip=0.05,
                    doc="for the beacon task: the SOQ paper's tracked EV3 robot with its infrared sensor")

# The same Roverbot driven as by Vamplew's RCX, under the hypothesis of
# ``motors.RCX_HYPOTHESIS``: the one profile under which alternating turns reverse.
RCX = RobotSpec("rcx", wheel_diameter_mm=56.0, axle_mm=120.0, body_radius_mm=130.0,
                light_sensors=dict(ROVERBOT.light_sensors), motors=RCX_HYPOTHESIS,
                doc="for comparing one change: the EV3 Roverbot with the RCX motor hypothesis alone (EV3 "
                    "light sensor), under which alternating turns reverse")

# Vamplew's own robot as brickrl can know it (docs/papers-robots.md gives each number's
# source): the RCX Roverbot of ``RCX`` with the RCX light sensors as Vamplew saw them.
# Noise: readings at rest varied by up to 10% of the sensor's range; a uniform noise 7.5
# wide on this mat (0.11 of its black-to-white contrast, about 2 of the RCX's 100
# points) is inside that bound and fitted to the heuristic's lap of about 2,300
# decisions. Drift: the readings also moved with the sensors' height and tilt as the
# robot moved (Section 5.1): one gain shared by both sensors (``light_drift``), with a
# correlation time of one wheel turn (estimated) and a spread of 0.3 (fitted to Table
# 1's pace: the first training and greedy laps and the experience up to the greedy lap;
# about 1.2 mm of height at 8 mm). Its reproduction runs it on a 50 mm sheet
# (``experiments.reproduce.PAPER_SURFACE_MARGIN``). The fast engines do not model the
# drift: its runs take the layered loop.
VAMPLEW = RobotSpec("vamplew", wheel_diameter_mm=56.0, axle_mm=120.0, body_radius_mm=130.0,
                    light_sensors=dict(ROVERBOT.light_sensors), motors=RCX_HYPOTHESIS,
                    light=LightModel(noise=7.5, drift=LightDrift(sigma=0.3, tau_ms=2300.0)),
                    doc="for reproducing Vamplew (reproduce vamplew-line): his RCX Roverbot as well as brickrl "
                        "can know it, RCX motors, the RCX sensors' noise and drift; learns at Table 1's pace, "
                        "on the layered loop (slower)")

ROBOTS = {"roverbot": ROVERBOT, "vamplew": VAMPLEW, "rcx": RCX, "tracked": TRACKED}


def robot_spec(name):
    """A built-in robot by name."""
    if name not in ROBOTS:
        raise ValueError("unknown robot {!r}; choose from: {}".format(name, ", ".join(ROBOTS)))
    return ROBOTS[name]
