"""Fake ev3dev2.sensor."""
