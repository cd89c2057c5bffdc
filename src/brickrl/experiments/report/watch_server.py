"""The live page's server: the standard library's ``ThreadingHTTPServer``, reading files only.

It serves the static page (``watch_page.html`` and ``watch_page.js``, shipped with the
package: no build step, nothing fetched from the internet) and one JSON endpoint,
``api/state``, which the page polls; the data is never markup. The server binds
127.0.0.1 by default; bound to another address (a classroom projector on another
machine) every path starts with a random token, compared in constant time
(``hmac.compare_digest``); a request without it gets 403.

The page asks again as soon as it has drawn an answer, sending the ``tag`` of what it
has and how long to ``wait`` at least (what is left of its gap between two answers: one
second for a run, half a second for a sweep): the server holds the request until
something changed (or ``HOLD_S``), so a page whose run learns nothing new costs neither
process a thing, one whose run trains fast is redrawn once per gap, and a change after a
quiet spell reaches it within ``HOLD_POLL_S`` of being read.

``brickrl train --watch`` runs the server in a child process (``start``), so that
reading traces and drawing the policy never takes the training process's time: the
parent binds the socket (its port is known before training starts) and hands it over.
The server runs at a lower priority (``NICE``), so that on a machine whose cores are all
busy the trainer keeps its share.
"""

import hmac
import json
import math
import os
import secrets
import socket
import subprocess
import sys
import threading
import time
import urllib.parse
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

from .watch import follower

LOCALHOST = "127.0.0.1"
ASSETS = {"": ("watch_page.html", "text/html; charset=utf-8"),
          "watch_page.js": ("watch_page.js", "text/javascript; charset=utf-8")}
CSP = ("default-src 'none'; script-src 'self'; connect-src 'self'; img-src 'self' data:; "
       "style-src 'unsafe-inline'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'")
"""The page runs only its own script and fetches only from its own server."""
HOLD_S = 20.0
"""The longest a page's request is held while nothing changes (then answered as it is)."""
HOLD_POLL_S = 0.25
"""How often a held request looks for a change."""
NICE = 10
"""The server's niceness: it yields the CPU to the trainer (weight about a tenth of it),
yet a trace is still read and sent within a second or two on a loaded machine."""


def yield_cpu():
    """Lower this process's priority to NICE (the page's server runs nothing urgent)."""
    try:
        os.nice(max(0, NICE - os.nice(0)))
    except OSError:  # a system that refuses: the page still works, at the same priority
        pass


def _asset(name):
    with open(os.path.join(os.path.dirname(__file__), name), "rb") as f:
        return f.read()


class _Handler(BaseHTTPRequestHandler):
    server_version = "brickrl-watch"

    def log_message(self, format, *args):  # the terminal shows the training, not each poll
        pass

    def _send(self, code, body, kind):
        self.send_response(code)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        self.send_header("Content-Security-Policy", CSP)
        self.send_header("Referrer-Policy", "no-referrer")
        self.end_headers()
        self.wfile.write(body)

    def do_GET(self):
        url = urllib.parse.urlsplit(self.path)
        path = url.path.lstrip("/")
        token = self.server.token
        if token is not None:
            given, slash, path = path.partition("/")
            if not hmac.compare_digest(given.encode(), token.encode()):
                self._send(403, b"forbidden\n", "text/plain; charset=utf-8")
                return
            if not slash:  # the page's relative addresses need the token's folder
                self.send_response(301)
                self.send_header("Location", "/{}/".format(token))
                self.send_header("Content-Length", "0")
                self.end_headers()
                return
        if path == "api/state":
            query = urllib.parse.parse_qs(url.query)
            have = {k: query[k][0] for k in ("gen", "rows", "trace", "mat", "flags", "version", "tag") if k in query}
            for k in ("gen", "rows", "flags", "version"):
                have[k] = int(have[k]) if have.get(k, "").isdigit() else None
            wait = query.get("wait", [""])[0]
            data = self._changed(have, min(HOLD_S, int(wait) / 1000) if wait.isdigit() else 0.0)
            try:
                body = json.dumps(data, separators=(",", ":"), allow_nan=False).encode()
            except ValueError:  # a number that JSON cannot hold (a reward of NaN): sent as null
                body = json.dumps(_finite(data), separators=(",", ":"), allow_nan=False).encode()
            self._send(200, body, "application/json")
        elif path in ASSETS:
            name, kind = ASSETS[path]
            self._send(200, _asset(name), kind)
        else:
            self._send(404, b"not found\n", "text/plain; charset=utf-8")


    def _changed(self, have, wait_s):
        """The follower's answer to ``have`` once it differs from the page's ``tag``, but not
        before ``wait_s``; as it is after HOLD_S (or at once for a page with no tag yet)."""
        now = time.monotonic()
        earliest, deadline = now + wait_s, now + (HOLD_S if have.get("tag") else 0.0)
        while True:
            data = self.server.follower.state(have)
            now = time.monotonic()
            if now >= deadline or self.server.closing.is_set() or (
                    data["tag"] != have.get("tag") and now >= earliest):
                return data
            pause = earliest - now if data["tag"] != have.get("tag") else HOLD_POLL_S
            self.server.closing.wait(max(0.0, min(HOLD_POLL_S, pause)))


def _finite(data):
    if isinstance(data, float):
        return data if math.isfinite(data) else None
    if isinstance(data, dict):
        return {k: _finite(v) for k, v in data.items()}
    if isinstance(data, (list, tuple)):
        return [_finite(v) for v in data]
    return data


def bind(host=LOCALHOST, port=0):
    """A listening socket on ``host`` (a free port unless ``port``)."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
    except OSError as e:
        sock.close()
        raise ValueError("cannot serve the page on {}:{}: {}".format(host, port, e.strerror or e)) from None
    sock.listen(16)
    return sock


def new_token(host):
    """A token for a page served beyond this machine; None on 127.0.0.1 alone."""
    return None if host == LOCALHOST else secrets.token_urlsafe(18)


def address(sock, host, token):
    """The page's address as a person opens it."""
    port = sock.getsockname()[1]
    shown = socket.gethostname() if host in ("0.0.0.0", "::") else host
    shown = "[{}]".format(shown) if ":" in shown else shown
    return "http://{}:{}/{}".format(shown, port, token + "/" if token else "")


class _Server(ThreadingHTTPServer):
    daemon_threads = True

    def __init__(self, sock, watched, token):
        self.address_family = sock.family
        super().__init__(sock.getsockname()[:2], _Handler, bind_and_activate=False)
        self.socket.close()
        self.socket = sock
        self.follower = watched
        self.token = token
        self.closing = threading.Event()


def serve(sock, watched, token, parent=None):
    """Serve the page of ``watched`` (a ``watch.follower``) on ``sock`` until interrupted
    (or, with ``parent``, until that process is gone)."""
    server = _Server(sock, watched, token)
    if parent is not None:
        def orphaned():
            while os.getppid() == parent:
                time.sleep(0.5)
            server.shutdown()
        threading.Thread(target=orphaned, daemon=True).start()
    try:
        server.serve_forever(poll_interval=0.2)
    finally:
        server.closing.set()
        server.follower.close()
        server.server_close()


def start(source, kind, host=LOCALHOST, port=0):
    """Serve the page of ``source`` (``kind`` "run" or "sweep") from a child process;
    returns (process, address)."""
    sock = bind(host, port)
    token = new_token(host)
    url = address(sock, host, token)
    # The child reads its token from stdin, so that it never shows in the process list.
    command = [sys.executable, "-m", "brickrl.experiments.report.watch_server", str(sock.fileno()),
               str(os.getpid()), kind, source]
    child = subprocess.Popen(command, stdin=subprocess.PIPE, pass_fds=(sock.fileno(),), start_new_session=True)
    child.stdin.write((token or "").encode() + b"\n")
    child.stdin.close()
    sock.close()
    return child, url


def stop(child):
    if child.poll() is None:
        child.terminate()
        try:
            child.wait(5)
        except subprocess.TimeoutExpired:
            child.kill()
            child.wait()


if __name__ == "__main__":
    fd, parent, kind, source = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3], sys.argv[4]
    token = sys.stdin.readline().strip() or None
    yield_cpu()
    try:
        serve(socket.socket(fileno=fd), follower(source, kind), token, parent)
    except KeyboardInterrupt:
        pass
