"""Doubles for testing the remote link as a user runs it: the real entry points started
as processes, a raw client that speaks the protocol by hand, and a proxy that records
the bytes on the wire (or goes silent, as a Wi-Fi link that drops)."""

import binascii
import json
import os
import re
import socket
import subprocess
import sys
import threading
import time

import interpreters
from hwkit import FAKE_LIBS, FAKES

from brickrl.hardware import protocol

TOKEN = "s3cret-token"
PYTHON35 = os.environ.get("BRICKRL_PYTHON35")


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


class ServerProcess:
    """An entry point serving on 127.0.0.1:port; its stderr lines kept with the time
    (``time.monotonic``) each was seen."""

    def __init__(self, argv, cwd=None, env=None, preexec_fn=None, fake_log=None):
        self.port = free_port()
        self.fake_log = fake_log
        env = dict(os.environ if env is None else env, BRICKRL_TOKEN=TOKEN)
        self.child = subprocess.Popen(argv + ["--host", "127.0.0.1", "--port", str(self.port)], cwd=cwd, env=env,
                                      stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                      preexec_fn=preexec_fn)
        self.banner = self.child.stdout.readline()
        assert "brickrl serving" in self.banner, self.banner + self.child.stderr.read()
        self.lines = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self):
        for line in self.child.stderr:
            self.lines.append((time.monotonic(), line.rstrip("\n")))

    def wait_for(self, pattern, after=0.0, timeout=10.0):
        """The time the first stderr line matching ``pattern`` (seen after ``after``)
        appeared, and the line; (None, None) if none in ``timeout`` seconds."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            for t, line in list(self.lines):
                if t >= after and re.search(pattern, line):
                    return t, line
            time.sleep(0.002)
        return None, None

    def log(self):
        return "\n".join(line for _, line in self.lines)

    def motors(self):
        """The fake brick's motor events (serve.py over the fake ev3dev2), in order."""
        if not self.fake_log or not os.path.exists(self.fake_log):
            return []
        with open(self.fake_log) as f:
            return [e["dps"] for e in map(json.loads, f.read().splitlines()) if e["event"] == "motors"]

    def stop(self):
        self.child.terminate()
        try:
            self.child.wait(10)
        except subprocess.TimeoutExpired:
            self.child.kill()
            self.child.wait(10)


def start_entry(entry, folder=None, tmp_path=None, preexec_fn=None, extra=()):
    """``brickrl serve --sim line-follow``, or an exported ``serve.py`` (over the fake
    ev3dev2 and its robot) under this CPython or under CPython 3.5 (BRICKRL_PYTHON35)."""
    if entry == "brickrl serve":
        return ServerProcess([sys.executable, "-m", "brickrl", "serve", "--sim", "line-follow"] + list(extra),
                             preexec_fn=preexec_fn)
    python = sys.executable if entry == "serve.py" else interpreters.python35()
    log = str(tmp_path / "fake-brick-{}.log".format(time.monotonic()))
    env = dict(os.environ, PYTHONPATH=":".join([FAKES, FAKE_LIBS]), FAKE_BRICK_LOG=log)
    return ServerProcess([python, "serve.py"] + list(extra), cwd=str(folder), env=env, preexec_fn=preexec_fn, fake_log=log)


class Session:
    """A client written from the protocol's text, not from ``RemoteBrick``."""

    def __init__(self, port, token=TOKEN, auth=True):
        self.sock = socket.create_connection(("127.0.0.1", port), timeout=5)
        self.file = self.sock.makefile("rb")
        self.hello = json.loads(self.file.readline())
        self.key = None
        self.id = 1
        if auth:
            mine = binascii.hexlify(os.urandom(16)).decode()
            reply = self.ask({"id": 1, "op": "auth",
                              "args": [mine, protocol.auth_mac(token.encode(), self.hello["nonce"], mine, "auth")]})
            assert reply["ok"], reply
            self.key = protocol.session_key(token.encode(), self.hello["nonce"], mine)

    def raw(self, line):
        """Send ``line`` (bytes, a newline added) and read one reply."""
        self.sock.sendall(line + b"\n")
        return json.loads(self.file.readline())

    def ask(self, message):
        return self.raw(json.dumps(message).encode())

    def send(self, op, *args):
        """Send a signed request without reading the reply."""
        self.id += 1
        self.sock.sendall(protocol.encode({"id": self.id, "op": op, "args": list(args), "mac": protocol.mac(
            self.key, protocol.request_text(self.id, op, list(args)))}))

    def call(self, op, *args):
        self.send(op, *args)
        return json.loads(self.file.readline())

    def close(self):
        self.file.close()
        self.sock.close()


class Proxy:
    """Forwards 127.0.0.1:port to the server, recording both directions; ``freeze()``
    stops forwarding while keeping both sockets open (a link that goes silent)."""

    def __init__(self, server_port, delay_s=0.0):
        self.server_port = server_port
        self.delay_s = delay_s  # added to every chunk each way: half a round trip
        self.sent = bytearray()  # client -> server
        self.received = bytearray()  # server -> client
        self.frozen = threading.Event()
        self._listen = socket.socket()
        self._listen.bind(("127.0.0.1", 0))
        self._listen.listen(8)
        self.port = self._listen.getsockname()[1]
        self._held = []
        threading.Thread(target=self._accept, daemon=True).start()

    def _accept(self):
        while True:
            try:
                client, _ = self._listen.accept()
            except OSError:
                return
            server = socket.create_connection(("127.0.0.1", self.server_port))
            self._held += [client, server]
            threading.Thread(target=self._pump, args=(client, server, self.sent), daemon=True).start()
            threading.Thread(target=self._pump, args=(server, client, self.received), daemon=True).start()

    def _pump(self, src, dst, record):
        while True:
            try:
                data = src.recv(4096)
            except OSError:
                return
            if not data:
                try:
                    dst.shutdown(socket.SHUT_WR)
                except OSError:
                    pass
                return
            if self.frozen.is_set():
                continue  # swallowed: neither end hears of it
            record.extend(data)
            if self.delay_s:
                time.sleep(self.delay_s)
            dst.sendall(data)

    def freeze(self):
        self.frozen.set()

    def close(self):
        self._listen.close()
        for s in self._held:
            s.close()
