"""Fixtures for the hardware tests; the doubles themselves are in ``hwkit``."""

import os
import sys

import pytest
from hwkit import FAKES, FakeSysfs


@pytest.fixture
def fake_sysfs(tmp_path, monkeypatch):
    """A factory: ``fake_sysfs(world, motors, sensors)`` -> ``FakeSysfs`` with the real
    ev3dev2 pointed at it (and its writes truncated as sysfs does)."""
    monkeypatch.setenv("FAKE_SYS", "1")
    import ev3dev2

    monkeypatch.setattr(ev3dev2.Device, "DEVICE_ROOT_PATH", str(tmp_path / "sys" / "class"))
    made = []
    original = ev3dev2.Device._set_attribute

    def set_and_truncate(device, attribute, name, value):
        attribute = original(device, attribute, name, value)
        attribute.truncate()
        for fs in made:
            fs.writes.append((os.path.basename(device._path), name, value if isinstance(value, str)
                              else value.decode()))
        return attribute

    monkeypatch.setattr(ev3dev2.Device, "_set_attribute", set_and_truncate)

    def make(world, motors, sensors, touched=None):
        fs = FakeSysfs(tmp_path / "sys" / "class", world, motors, sensors, touched)
        made.append(fs)
        return fs

    return make


@pytest.fixture
def fakes_on_path(monkeypatch):
    """The fake brick modules (``fakebrick``, ``fakeev3dev2``) importable; the fake
    packages that shadow the real libraries are only put on subprocesses' paths."""
    monkeypatch.syspath_prepend(FAKES)
    yield FAKES
    for name in ("fakebrick", "fakeev3dev2"):
        sys.modules.pop(name, None)
