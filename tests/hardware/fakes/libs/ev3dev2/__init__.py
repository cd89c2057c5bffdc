"""Fake python-ev3dev2 modules over ``fakeev3dev2`` (see there)."""
