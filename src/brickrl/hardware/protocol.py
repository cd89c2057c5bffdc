"""The remote protocol: the Brick operations as newline-delimited JSON (Python 3.5 syntax).

A request is one line ``{"token": T, "id": N, "op": "drive", "args": [30, 30]}``; the
reply is ``{"id": N, "ok": true, "result": ...}`` or ``{"id": N, "ok": false,
"error": "..."}``. Only the Brick's own operations exist, so a client can move the
motors and read the sensors and nothing else. Every request carries the shared token.
"""

import json

MAX_LINE = 4096
MAX_WAIT_MS = 10000
# op -> number of arguments; exactly the Brick interface.
OPS = {"drive": 2, "stop": 0, "light": 1, "beacon": 0, "touch": 1, "angle": 1, "wait": 1, "millis": 0,
       "buttons": 0}


class ProtocolError(ValueError):
    """A request that cannot be served; ``id`` is the request's id when it had one."""

    def __init__(self, message, id=None):
        ValueError.__init__(self, message)
        self.id = id


class Refused(ProtocolError):
    """A request without the right token."""


def encode(message):
    return (json.dumps(message) + "\n").encode("utf-8")


def parse(line, check_token):
    """(id, op, args) of one request line (bytes, without its newline).

    Args:
        check_token: a callable token -> bool.

    Raises:
        Refused: no token, or a wrong one.
        ProtocolError: anything else wrong with the request.
    """
    try:
        message = json.loads(line.decode("utf-8"))
    except (UnicodeError, ValueError):
        raise ProtocolError("not a JSON line")
    if not isinstance(message, dict):
        raise ProtocolError("a request must be a JSON object")
    id = message.get("id")
    if isinstance(id, bool) or not isinstance(id, (int, type(None))):
        id = None
    token = message.get("token")
    if not isinstance(token, str) or not check_token(token):
        raise Refused("refused: {} token".format("no" if token is None else "wrong"), id)
    op = message.get("op")
    if not isinstance(op, str) or op not in OPS:
        raise ProtocolError("unknown op {!r}; ops: {}".format(op, ", ".join(sorted(OPS))), id)
    args = message.get("args", [])
    if not isinstance(args, list) or len(args) != OPS[op]:
        raise ProtocolError("{} takes {} argument(s) as a list".format(op, OPS[op]), id)
    if op == "wait" and (isinstance(args[0], bool) or not isinstance(args[0], (int, float))
                         or not 0 <= args[0] <= MAX_WAIT_MS):
        raise ProtocolError("wait takes ms in 0..{}".format(MAX_WAIT_MS), id)
    return id, op, args
