"""The PC side of remote mode: a ``core.brick.Brick`` whose every call goes to a
``brickrl serve`` over TCP (protocol in ``hardware.protocol``).

A dropped link is reconnected once per call, and the call sent again: every Brick
operation may be repeated without harm (a drive sets powers, a read reads). While the
link is down the server's deadman has stopped the motors.
"""

import json
import socket

from brickrl.core.brick import Brick

from . import protocol


class RemoteError(ValueError):
    """The server refused a request or reported an error."""


def parse_robot(spec):
    """(host, port) of a ``remote:HOST:PORT`` robot spec."""
    parts = spec.split(":") if isinstance(spec, str) else []
    if len(parts) != 3 or parts[0] != "remote" or not parts[1] or not parts[2].isdigit():
        raise ValueError("robot must be remote:HOST:PORT (e.g. remote:ev3dev.local:8765), got {!r}".format(spec))
    return parts[1], int(parts[2])


class RemoteBrick(Brick):
    """A Brick served at (host, port), authenticated with ``token``.

    Args:
        timeout_s: how long a reply may take beyond the request's own wait.
    """

    def __init__(self, host, port, token, timeout_s=2.0):
        self.host = host
        self.port = port
        self._token = token
        self.timeout_s = timeout_s
        self._sock = None
        self._file = None
        self._id = 0
        self.reconnects = 0

    def _connect(self):
        self.close()
        try:
            self._sock = socket.create_connection((self.host, self.port), timeout=self.timeout_s)
        except OSError as e:
            raise ConnectionError("cannot reach the robot at {}:{}: {}".format(self.host, self.port, e)) from None
        self._sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._file = self._sock.makefile("rb")

    def close(self):
        if self._sock is not None:
            self._file.close()
            self._sock.close()
        self._sock = self._file = None

    def call(self, op, *args):
        """Send one request and return its result."""
        self._id += 1
        request = protocol.encode({"token": self._token, "id": self._id, "op": op, "args": list(args)})
        timeout = self.timeout_s + (args[0] / 1000.0 if op == "wait" else 0)
        for attempt in (0, 1):
            if self._sock is None:
                self._connect()  # its own one-line error if the robot cannot be reached
                self.reconnects += attempt
            try:
                self._sock.settimeout(timeout)
                self._sock.sendall(request)
                line = self._file.readline(protocol.MAX_LINE + 1)
                if not line:
                    raise ConnectionError("the robot closed the link")
                break
            except OSError as e:
                self.close()
                if attempt:
                    raise ConnectionError("lost the robot at {}:{}: {}".format(self.host, self.port, e)) from None
        reply = json.loads(line)
        if not reply.get("ok"):
            raise RemoteError("robot at {}:{}: {}".format(self.host, self.port, reply.get("error")))
        return reply["result"]

    def drive(self, left, right):
        self.call("drive", left, right)

    def stop(self):
        self.call("stop")

    def light(self, sensor):
        return self.call("light", sensor)

    def beacon(self):
        distance, heading = self.call("beacon")
        return distance, heading

    def touch(self, sensor):
        return self.call("touch", sensor)

    def angle(self, motor):
        return self.call("angle", motor)

    def wait(self, ms):
        self.call("wait", ms)

    def millis(self):
        return self.call("millis")

    def buttons(self):
        return self.call("buttons")
