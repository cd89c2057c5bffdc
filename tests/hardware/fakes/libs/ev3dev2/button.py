from fakeev3dev2 import Button  # noqa: F401
