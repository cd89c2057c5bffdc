"""``brickrl serve``: the Brick operations over TCP, with a token and a deadman.

Runs on the brick (standard library only, Python 3.5 syntax: ``python3 serve.py`` in
an exported ev3dev folder, or ``brickrl serve`` on a PC), and ``--sim`` serves a
simulated robot. Safety first:

- every request must carry the shared token (``BRICKRL_TOKEN`` or a token file);
- a malformed, oversized or refused request gets an error reply, never a crash;
- deadman: when no command arrives for ``deadman_ms`` (default 250) while the motors
  run, or the link drops, the motors stop;
- one brain at a time: a new connection takes over (and the old one is closed) with
  its first authenticated request, so a PC whose link dropped can reconnect.
"""

import hmac
import os
import socket
import threading
import time

from . import protocol

DEADMAN_MS = 250
PORT = 8765
MIN_TOKEN = 8


def read_token(token_file=None):
    """The shared token from ``token_file`` or env BRICKRL_TOKEN; ValueError if none."""
    if token_file:
        try:
            with open(token_file) as f:
                token = f.read().strip()
        except OSError as e:
            raise ValueError("cannot read the token file {}: {}".format(token_file, e))
    else:
        token = os.environ.get("BRICKRL_TOKEN", "").strip()
    if len(token) < MIN_TOKEN:
        raise ValueError("a shared token of at least {} characters is needed: set BRICKRL_TOKEN or give "
                         "--token-file".format(MIN_TOKEN))
    return token


class BrickServer:
    """Serve ``brick`` on (host, port).

    Attributes:
        deadman_stops: how many times the deadman (or a dropped link) stopped the motors.
        address: the bound (host, port); port 0 picks a free one.
    """

    def __init__(self, brick, token, host="127.0.0.1", port=PORT, deadman_ms=DEADMAN_MS):
        if not deadman_ms > 0:
            raise ValueError("deadman_ms must be > 0, got {!r}".format(deadman_ms))
        self.brick = brick
        self._token = token.encode("utf-8")
        self.deadman_s = deadman_ms / 1000.0
        self.deadman_stops = 0
        self._lock = threading.Lock()
        self._last = time.monotonic()
        self._moving = False
        self._current = None
        self._closed = False
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self._sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self._sock.bind((host, port))
        self._sock.listen(4)
        self.address = self._sock.getsockname()

    def check_token(self, token):
        return hmac.compare_digest(token.encode("utf-8"), self._token)

    # -- running ----------------------------------------------------------------------

    def start(self):
        """Serve in background threads; returns self."""
        for target in (self.serve_forever, self._watch):
            t = threading.Thread(target=target)
            t.daemon = True
            t.start()
        return self

    def serve_forever(self):
        while not self._closed:
            try:
                conn, _ = self._sock.accept()
            except OSError:
                return
            t = threading.Thread(target=self._serve, args=(conn,))
            t.daemon = True
            t.start()

    def close(self):
        self._closed = True
        try:
            self._sock.close()
        finally:
            self._halt(False)

    def _watch(self):
        while not self._closed:
            time.sleep(self.deadman_s / 5)
            with self._lock:
                if self._moving and time.monotonic() - self._last > self.deadman_s:
                    self._stop_motors()

    def _stop_motors(self):
        # Called with the lock held.
        self.brick.stop()
        self._moving = False
        self.deadman_stops += 1

    def _halt(self, count=True):
        with self._lock:
            if self._moving:
                self._stop_motors()
                if not count:
                    self.deadman_stops -= 1

    # -- one connection ---------------------------------------------------------------

    def _serve(self, conn):
        buffer = b""
        skipping = False
        try:
            while not self._closed:
                data = conn.recv(1024)
                if not data:
                    break
                buffer += data
                while True:
                    cut = buffer.find(b"\n")
                    if cut < 0 and len(buffer) <= protocol.MAX_LINE:
                        break
                    if cut < 0 or cut > protocol.MAX_LINE:
                        # Too long: one error, then the rest up to its newline is dropped.
                        if not skipping:
                            conn.sendall(protocol.encode({"id": None, "ok": False, "error":
                                                          "message longer than {} bytes".format(
                                                              protocol.MAX_LINE)}))
                        skipping = cut < 0
                        buffer = b"" if cut < 0 else buffer[cut + 1:]
                        continue
                    line, buffer = buffer[:cut], buffer[cut + 1:]
                    if skipping:  # the tail of an oversized message
                        skipping = False
                        continue
                    conn.sendall(protocol.encode(self._reply(conn, line)))
        except OSError:
            pass
        finally:
            conn.close()
            if self._current is conn or self._current is None:
                self._halt()  # the link dropped: stop the motors

    def _reply(self, conn, line):
        try:
            id, op, args = protocol.parse(line, self.check_token)
        except protocol.ProtocolError as e:
            return {"id": e.id, "ok": False, "error": str(e)}
        if self._current is not conn:
            old, self._current = self._current, conn
            if old is not None:
                try:
                    old.shutdown(socket.SHUT_RDWR)
                except OSError:
                    pass
        with self._lock:
            try:
                result = getattr(self.brick, op)(*args)
            except ValueError as e:
                return {"id": id, "ok": False, "error": str(e)}
            except Exception as e:  # the brick failed; the server goes on
                self.brick.stop()
                self._moving = False
                return {"id": id, "ok": False, "error": "{}: {}".format(type(e).__name__, e)}
            finally:
                self._last = time.monotonic()
            if op == "drive":
                self._moving = args[0] != 0 or args[1] != 0
            elif op == "stop":
                self._moving = False
        if isinstance(result, tuple):
            result = list(result)
        return {"id": id, "ok": True, "result": result}


def main(argv=None, backend=None):
    """``python3 serve.py [--host H] [--port P] [--token-file F]`` on the brick."""
    import argparse

    from . import DEFAULT_PORTS, open_brick

    parser = argparse.ArgumentParser(description="Serve this EV3's Brick operations over TCP.")
    parser.add_argument("--host", default="0.0.0.0")
    parser.add_argument("--port", type=int, default=PORT)
    parser.add_argument("--token-file", default=None)
    parser.add_argument("--deadman-ms", type=int, default=DEADMAN_MS)
    parser.add_argument("--task", default="line-follow", choices=sorted(DEFAULT_PORTS),
                        help="which sensors to open, at their default ports")
    args = parser.parse_args(argv)
    try:
        token = read_token(args.token_file)
    except ValueError as e:
        parser.exit(2, "Error: {}\n".format(e))
    server = BrickServer(open_brick(backend, **DEFAULT_PORTS[args.task]), token, args.host, args.port,
                         args.deadman_ms)
    print("brickrl serving on {}:{}".format(*server.address))
    try:
        server.serve_forever()
    finally:
        server.close()
