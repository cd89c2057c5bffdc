"""Fake Pybricks v2.0 modules over ``fakebrick`` (see there)."""
