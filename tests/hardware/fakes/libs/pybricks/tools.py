from fakebrick import StopWatch, wait  # noqa: F401
