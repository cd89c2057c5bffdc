from fakebrick import ColorSensor, InfraredSensor, Motor, TouchSensor  # noqa: F401
