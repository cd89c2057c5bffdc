from fakebrick import Button, Color, Direction, Port  # noqa: F401
