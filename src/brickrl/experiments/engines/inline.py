"""Kernel calls written into a fused loop's source: the layers' one copy of the arithmetic,
at nearly the speed of the formulas written out.

A fused loop is written as a plain module-level Python function calling the layers'
kernels (``kinematics.along``, ``sensors.light_reader``'s ``read``,
``core.agent.td_target``, ...). A step of a dozen Python calls spends a fifth of its time
on the calls alone, so ``inlined(loop, **kernels)`` compiles the same loop with every
call that is a whole statement (``targets = kernel(args)`` or ``kernel(args)``, no
keywords or ``*args``) replaced by the kernel's own body, read from its source: its names
renamed apart (``_in_<digest>_<length><kernel>_<name>``), the arguments assigned to its
parameters (a parameter the body never assigns, given a name, reads that name), its
final ``return`` assigned to the targets, or its result computed straight into a target
name that nothing else in the body reads. A kernel's globals and codes become the loop's
locals. Any other call (inside an expression, an augmented or chained assignment) stays
a call.

``kernels`` are keyed by the name the loop calls: a module function under its own name
(``td_target=td_target``), a factory's instance under the loop's name for it
(``look=looker`` where the loop says ``look = looker(track)``). A kernel is a function,
or a factory whose last statement returns the function it defines; a kernel the loop
binds by an assignment (a factory's instance, or ``values_of = ...``) is checked right
after it to be the code compiled in, and a factory's closure constants are taken from
it. A kernel called by a kernel, both named, is inlined too, but never into itself. A
kernel may not ``return`` before its last statement, take ``*args``, keyword-only
parameters or defaults other than constants, define functions, lambdas or classes, nor
use ``try``, ``del``, ``import``, ``global``, ``nonlocal``, ``yield``, ``await`` or
``match``; a loop may not use ``nonlocal`` or ``:=``, which could rebind a name a
kernel's body reads. A kernel that raises leaves the targets it computes into as far as
it got (a fused loop's exception ends its episode anyway). Anything else is refused
(``KernelError``) when the loop is compiled.

So the layered code and the fused loops run the same source: a change (or a planted
mutant) in a kernel reaches both. Where no source can be read, or the source on disk is
no longer the running code (the file changed since it was imported), the loop runs as
written, calling its kernels: the same floats, slower.

Compiling (``inline_ast``) takes longer than a short run's learning, so each compiled
loop is kept as Python keeps compiled modules (``marshal``) in the user's cache
directory (``sim.truth_cache.cache_dir``), under a digest of everything it depends on:
the Python, the inliner's source, the loop's and kernels' running code (``fingerprint``)
and defaults, and which kernels each calls by name. An entry that is not a regular file,
or whose CRC-32 or digest does not match, is compiled again and rewritten; one that
cannot be written is skipped.
"""

import builtins
import hashlib
import json
import linecache
import marshal
import os
import sys
import types
import zlib

from brickrl.sim import truth_cache

PREFIX = "_in_"
VERSION = 1
"""Bump when the generated code's meaning changes: cached loops of other versions miss."""
MAGIC = b"brickrl-inline 1 "
_MAX_ENTRY = 1 << 22  # a compiled loop is tens of kB
_COMPILER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "inline_ast.py")


class KernelError(ValueError):
    """A kernel or a loop the inliner cannot compile as the same code."""


def inlined(loop, **kernels):
    """``loop`` compiled with its whole-statement calls of ``kernels`` (name in the loop:
    function or factory) replaced by their bodies; ``loop`` itself without source."""
    if loop.__code__.co_freevars:
        raise KernelError("{} is not a module-level function (it reads {})".format(
            loop.__qualname__, ", ".join(loop.__code__.co_freevars)))
    key = _key(loop, kernels)
    if key is None:
        return loop
    prefix = "{}{}_".format(PREFIX, key[:12])
    path = os.path.join(truth_cache.cache_dir(), "inlined-{}.bin".format(key))
    found = _read(path, key)
    if found is None:
        from .inline_ast import compiled  # only on a miss: ast and inspect take 25 ms to import

        try:
            found = compiled(loop, kernels, prefix)
        except OSError:  # a source that cannot be read after all
            return loop
        _write(path, key, *found)
    code, hoisted = found
    space = loop.__globals__
    space[PREFIX + "cells"] = _cells
    for name, (kernel, what, inner) in hoisted.items():
        space[PREFIX + "g" + name] = value_of(kernels[kernel], what, inner)
    exec(code, space)
    made = space.pop(prefix + loop.__name__)
    made.__name__, made.__qualname__, made.__doc__ = loop.__name__, loop.__qualname__, loop.__doc__
    made.__defaults__, made.__kwdefaults__ = loop.__defaults__, loop.__kwdefaults__
    made.__wrapped__ = loop
    return made


def _key(loop, kernels):
    """A digest of everything the compiled loop depends on: the Python, the inliner's
    source, the loop's and kernels' running code (``fingerprint``) and which kernels
    each calls by name; None when a source cannot be read (then nothing is compiled)."""
    h = hashlib.sha256("inline {} {} {}\n".format(VERSION, sys.version, sys.flags.optimize).encode())
    for file in (__file__, _COMPILER):
        linecache.checkcache(file)
        h.update("".join(linecache.getlines(file)).encode())
    for name, fn in [("", loop)] + sorted(kernels.items()):
        if not linecache.getlines(fn.__code__.co_filename):
            return None
        calls = [other for other, kernel in sorted(kernels.items()) if fn.__globals__.get(other) is kernel]
        h.update("{}={}:{} calls {} defaults {!r} {!r}\n".format(name, fn.__module__, fn.__qualname__, calls,
                                                                 fn.__defaults__, fn.__kwdefaults__).encode())
        h.update(fingerprint(fn.__code__).encode())
    return h.hexdigest()


def fingerprint(code):
    """A digest of a code object as compiled (its bytecode, names, constants, nested code
    and lines), the same in every process that runs the same code."""
    h = hashlib.sha256()
    h.update(code.co_code)
    h.update(repr((code.co_names, code.co_varnames, code.co_freevars, code.co_cellvars, code.co_argcount,
                   code.co_kwonlyargcount, code.co_firstlineno, code.co_filename)).encode())
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            h.update(fingerprint(const).encode())
        elif isinstance(const, frozenset):  # its order follows the hash seed
            h.update(repr(sorted(map(repr, const))).encode())
        else:
            h.update(repr(const).encode())
    return h.hexdigest()


def _read(path, key):
    """(code, hoisted) from the cache file at ``path``, or None when it is missing, damaged
    (its CRC) or of another key."""
    data = truth_cache.read_whole(path, _MAX_ENTRY)
    if data is None:
        return None
    try:
        head, line, payload = data.split(b"\n", 2)
        if head != MAGIC + b"%08x" % zlib.crc32(payload, zlib.crc32(line)):
            return None
        header = json.loads(line)
        if header.get("key") != key:
            return None
        return marshal.loads(payload), {name: tuple(spec) for name, spec in header["hoisted"].items()}
    except (OSError, ValueError, EOFError, TypeError, KeyError, AttributeError):
        return None


def _write(path, key, code, hoisted):
    """The compiled loop into the cache, as Python keeps compiled modules (marshal)."""
    payload = marshal.dumps(code)
    line = json.dumps({"key": key, "hoisted": hoisted}, separators=(",", ":")).encode()
    truth_cache.write_whole(path, [MAGIC + b"%08x" % zlib.crc32(payload, zlib.crc32(line)), b"\n", line, b"\n",
                                   payload])


def value_of(fn, what, inner):
    """A hoisted name's value: kernel ``fn``'s global ``what``, or (``what`` None) its code,
    the nested function's ``inner`` for a factory."""
    if what is None:
        return fn.__code__ if inner is None else next(
            c for c in fn.__code__.co_consts if isinstance(c, types.CodeType) and c.co_name == inner)
    return fn.__globals__[what] if what in fn.__globals__ else getattr(builtins, what)


def _cells(instance, code):
    """The closure constants of ``instance``, checked to be the kernel compiled in."""
    if getattr(instance, "__code__", None) is not code:
        raise KernelError("{!r} is not the kernel the loop was compiled with".format(instance))
    return [cell.cell_contents for cell in instance.__closure__ or ()]
