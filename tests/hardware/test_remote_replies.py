"""The PC client against a server that lies: every malformed reply is one clear error
(a ConnectionError, exit 2 from the CLI), and the client then asks for a stop."""

import json
import os
import socket
import subprocess
import sys
import threading

import pytest
from linkkit import TOKEN

from brickrl.hardware import protocol
from brickrl.hardware.remote import BadReply, RemoteBrick


class LyingServer:
    """Speaks the handshake properly (greeting, MAC check, server proof), then answers
    the first request of each connection with ``bad(id)`` (bytes) and every later one
    well; records the ops it was sent."""

    def __init__(self, bad, greeting=None):
        self.bad = bad
        self.greeting = greeting
        self.ops = []
        self._sock = socket.socket()
        self._sock.bind(("127.0.0.1", 0))
        self._sock.listen(4)
        self.port = self._sock.getsockname()[1]
        self.lied = 0
        threading.Thread(target=self._accept, daemon=True).start()

    def _accept(self):
        while True:
            try:
                conn, _ = self._sock.accept()
            except OSError:
                return
            threading.Thread(target=self._serve, args=(conn,), daemon=True).start()

    def _serve(self, conn):
        f = conn.makefile("rb")
        nonce = "ab" * 16
        if self.greeting is not None:
            conn.sendall(self.greeting + b"\n")
            return
        conn.sendall(protocol.encode({"brickrl": 2, "nonce": nonce, "deadman_ms": 250}))
        auth = json.loads(f.readline())
        mine, tag = auth["args"]
        assert tag == protocol.auth_mac(TOKEN.encode(), nonce, mine, "auth")
        conn.sendall(protocol.encode({"id": 1, "ok": True,
                                      "result": protocol.auth_mac(TOKEN.encode(), nonce, mine, "server")}))
        for line in iter(f.readline, b""):
            request = json.loads(line)
            self.ops.append(request["op"])
            if not self.lied:
                self.lied += 1
                conn.sendall(self.bad(request["id"]) + b"\n")
            else:
                conn.sendall(protocol.encode({"id": request["id"], "ok": True, "result": None}))
        conn.close()

    def close(self):
        self._sock.close()


def _ok(result):
    return lambda id: json.dumps({"id": id, "ok": True, "result": result}).encode()


CASES = [
    ("light", lambda id: b"[]"),
    ("light", lambda id: json.dumps({"id": id, "ok": True}).encode()),
    ("light", _ok(None)),
    ("light", lambda id: '{{"id": {}, "ok": true, "result": NaN}}'.format(id).encode()),
    ("light", _ok("42")),
    ("light", _ok(True)),
    ("light", _ok(500)),
    ("light", lambda id: json.dumps({"id": id + 7, "ok": True, "result": 40}).encode()),
    ("light", lambda id: b"\xff not json"),
    ("light", lambda id: json.dumps({"id": id, "ok": False}).encode()),
    ("light", lambda id: json.dumps({"id": id, "ok": "yes", "result": 40}).encode()),
    ("light", lambda id: b"[" * 3000),
    ("beacon", _ok([1])),
    ("beacon", _ok([50, None])),
    ("touch", _ok(1)),
    ("buttons", _ok(["fire"])),
    ("buttons", _ok("center")),
    ("millis", lambda id: '{{"id": {}, "ok": true, "result": Infinity}}'.format(id).encode()),
    ("drive", _ok(3)),
    ("sense", _ok([40])),
    ("sense", _ok([40, "x"])),
]
ARGS = {"light": ("left",), "touch": ("front",), "drive": (10, 10), "sense": (30, [["light", "left"], ["buttons"]])}


@pytest.mark.parametrize("op, bad", CASES)
def test_a_malformed_reply_is_one_clear_error_and_the_client_asks_for_a_stop(op, bad):
    server = LyingServer(bad)
    remote = RemoteBrick("127.0.0.1", server.port, TOKEN)
    with pytest.raises(BadReply) as caught:
        remote.call(op, *ARGS.get(op, ()))
    message = str(caught.value)
    assert message.startswith("the robot at 127.0.0.1:{}".format(server.port)) and "\n" not in message
    assert len(message) < 300
    assert server.ops == [op, "stop"]  # the stop went on a fresh connection
    assert isinstance(caught.value, ConnectionError)
    server.close()


@pytest.mark.parametrize("greeting", [b"[]", b'{"brickrl": 1, "nonce": "x"}', b"SSH-2.0-OpenSSH_9.2",
                                      b'{"brickrl": 2, "nonce": "' + b"ab" * 16 + b'", "deadman_ms": NaN}'])
def test_a_server_that_does_not_greet_properly_is_named(greeting):
    server = LyingServer(None, greeting=greeting)
    with pytest.raises(BadReply, match="did not greet as a brickrl serve of protocol 2"):
        RemoteBrick("127.0.0.1", server.port, TOKEN).millis()
    server.close()


def test_a_server_that_cannot_prove_the_token_is_refused():
    server = LyingServer(None)
    server._serve = lambda conn: _fake_proof(conn)
    with pytest.raises(BadReply, match="did not prove it holds the token"):
        RemoteBrick("127.0.0.1", server.port, TOKEN).millis()
    server.close()


def _fake_proof(conn):
    f = conn.makefile("rb")
    conn.sendall(protocol.encode({"brickrl": 2, "nonce": "cd" * 16, "deadman_ms": 250}))
    f.readline()
    conn.sendall(protocol.encode({"id": 1, "ok": True, "result": "0" * 64}))  # accepts any client


def test_the_cli_maps_a_bad_reply_to_exit_2(tmp_path):
    server = LyingServer(_ok("bright"))
    result = subprocess.run([sys.executable, "-m", "brickrl", "calibrate", "--robot",
                             "remote:127.0.0.1:{}".format(server.port), "--out", str(tmp_path / "c.json")],
                            input="\n\n", capture_output=True, text=True, timeout=60,
                            env=dict(os.environ, BRICKRL_TOKEN=TOKEN))
    assert result.returncode == 2, result.stdout + result.stderr
    assert "Traceback" not in result.stderr
    errors = [line for line in (result.stdout + result.stderr).splitlines() if line.startswith("Error:")]
    assert len(errors) == 1 and "malformed result for prompt" in errors[0]
    assert server.ops[:2] == ["prompt", "stop"]
    server.close()
