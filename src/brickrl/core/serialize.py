"""Plain-dict serialization: every learned object becomes a versioned, JSON-ready dict.

A dict carries ``"type"`` (the class name) and ``"version"`` (of its layout) beside the
object's own fields. ``from_dict`` reads any of them back; no pickle anywhere, so a
file from a stranger can only ever yield numbers, never run code.
"""


def header(obj, version):
    """The two fields every dict starts with."""
    return {"type": type(obj).__name__, "version": version}


def expect(data, type_name, version, *fields):
    """Check a dict's type, version and fields before it is read; ValueError otherwise."""
    if not isinstance(data, dict):
        raise ValueError("expected a dict for {}, got {!r}".format(type_name, type(data).__name__))
    if data.get("type") != type_name:
        raise ValueError("expected type {!r}, got {!r}".format(type_name, data.get("type")))
    if data.get("version") != version:
        raise ValueError(
            "{} layout version {!r} is not supported (this brickrl reads version {})".format(
                type_name, data.get("version"), version
            )
        )
    for name in fields:
        if name not in data:
            raise ValueError("{} dict has no {!r} field".format(type_name, name))
    return data


_CLASSES = {}


def register(*classes):
    """Make ``classes`` readable by ``from_dict``; each module registers its own, where
    they are defined (importing ``brickrl.core`` registers them all)."""
    for cls in classes:
        _CLASSES[cls.__name__] = cls


def from_dict(data, rng=None):
    """Rebuild any core object from its dict; agents need the generator to use.

    Raises:
        ValueError: the dict is not a brickrl object, or of an unknown type or version.
    """
    if not isinstance(data, dict) or "type" not in data:
        raise ValueError("not a brickrl object: no 'type' field")
    cls = _CLASSES.get(data["type"])
    if cls is None:
        raise ValueError("unknown brickrl object type {!r}".format(data["type"]))
    try:
        if hasattr(cls, "act"):
            return cls.from_dict(data, rng)
        return cls.from_dict(data)
    except (TypeError, KeyError, AttributeError) as e:
        # A field of the wrong kind (a string for a list, a stray argument): still bad data.
        raise ValueError("malformed {} dict: {}".format(data["type"], e))
