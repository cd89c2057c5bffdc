"""A cost model that turns bytes written and write calls into simulated write time.

time = calls * latency + bytes / throughput. The latency stands for what one synced
write costs beyond its bytes (a flash page rewrite, file-system metadata); the
throughput for streaming the bytes.

Presets:
    ``lejos-paper``: 20 KB in about a minute (Xu, Wu, Zhao, SOQ paper), taken as
        20480 bytes / 60 s and no per-call cost: the paper gives one figure only.
    ``ev3dev-sd``: microSD on an EV3 (2017 benchmark, docs/ev3-facts.md): sequential write
        6-7 MB/s, 4 KiB random write 0.3-1.3 MB/s. Throughput 6.5 MB/s (the middle of
        the sequential range); a synced small write behaves like one 4 KiB random write
        at 0.8 MB/s (the middle of that range), 5.12 ms, of which 4096 B / 6.5 MB/s =
        0.63 ms is transfer, so the latency is 4.49 ms.
"""

from . import checks

__all__ = ["CostModel", "PRESETS", "preset"]


class CostModel:
    """Simulated write time of a write pattern.

    Args:
        latency: seconds per write call.
        throughput: bytes per second.
        name: a label for reports.
    """

    def __init__(self, latency, throughput, name="custom"):
        checks.number("latency", latency)
        checks.number("throughput", throughput)
        if latency < 0 or throughput <= 0:
            raise ValueError("latency must be >= 0 and throughput > 0, got {!r}, {!r}".format(
                latency, throughput))
        self.latency = float(latency)
        self.throughput = float(throughput)
        self.name = name

    def seconds(self, nbytes, calls):
        """The simulated time of ``calls`` write calls carrying ``nbytes`` bytes in all."""
        return calls * self.latency + nbytes / self.throughput


_SD_RANDOM_4K = 4096 / 0.8e6
_SD_SEQUENTIAL = 6.5e6

PRESETS = {
    "lejos-paper": CostModel(0.0, 20 * 1024 / 60.0, "lejos-paper"),
    "ev3dev-sd": CostModel(_SD_RANDOM_4K - 4096 / _SD_SEQUENTIAL, _SD_SEQUENTIAL, "ev3dev-sd"),
}


def preset(name):
    """The cost model of a preset name."""
    checks.choice("preset", name, sorted(PRESETS))
    return PRESETS[name]
