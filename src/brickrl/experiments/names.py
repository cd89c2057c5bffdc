"""Errors for names a user mistyped: one line with the closest valid name."""

import difflib


def unknown_name(kind, name, options):
    """A ValueError for an unknown ``kind`` called ``name``, suggesting the closest of ``options``."""
    close = difflib.get_close_matches(str(name), [str(o) for o in options], n=1)
    hint = " (did you mean {!r}?)".format(close[0]) if close else ""
    return ValueError("unknown {} {!r}{}; choose from: {}".format(kind, name, hint, ", ".join(map(str, options))))
