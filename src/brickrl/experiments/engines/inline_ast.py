"""The inliner's compiler (``inline``): a loop's source with its kernels' bodies in place
of their calls, as a code object, and the names it takes from its module."""

import ast
import builtins
import collections
import copy
import dis
import inspect
import textwrap

from .inline import PREFIX, KernelError, value_of

_REFUSED = (ast.Global, ast.Nonlocal, ast.Yield, ast.YieldFrom, ast.Await, ast.Delete, ast.Import, ast.ImportFrom,
            ast.Try, getattr(ast, "TryStar", ast.Try), ast.Match)
"""What a kernel may not use: statements binding or unbinding names other than by
assignment, or suspending it."""


def compiled(loop, kernels, prefix):
    """(code, hoisted): the module defining ``prefix + loop``'s name, the loop with its
    kernels inlined, and {local: (kernel, global or None for its code, nested name)} of
    the names it takes from the module (``inline.value_of``)."""
    tree = _function_def(loop)
    parsed = {}
    for name, fn in kernels.items():
        parsed[name] = _Kernel(name, fn, parsed)
    rebinds = [node for node in ast.walk(tree) if isinstance(node, (ast.Nonlocal, ast.NamedExpr))]
    if rebinds:  # a name a kernel's body reads could change under it, which a call's argument cannot
        raise KernelError("{} rebinds a name by nonlocal or := (line {})".format(loop.__name__, rebinds[0].lineno))
    names = {node.id for node in ast.walk(tree) if isinstance(node, ast.Name)}
    clash = sorted(n for n in names if n.startswith(PREFIX))
    if clash:
        raise KernelError("{} uses the inliner's prefix: {}".format(loop.__name__, ", ".join(clash)))
    local = _bound(tree)
    for name, kernel in parsed.items():
        if kernel.factory is None and loop.__globals__.get(name) is not kernel.fn and name not in local:
            raise KernelError("{} calls {} as another function".format(loop.__name__, name))
    job = _Job(prefix)
    body = _expand(tree.body, parsed, job)
    unbound = sorted(job.inlined - job.bound)
    if unbound:
        raise KernelError("{} calls {} without binding it by an assignment".format(loop.__name__, ", ".join(unbound)))
    # The kernels' globals and codes as the loop's locals, bound once per call: a local
    # is the cheapest name to read.
    prologue = ["{} = {}g{}".format(name, PREFIX, name) for name in sorted(job.hoisted)]
    docstring = tree.body[:1] if tree.body and _is_docstring(tree.body[0]) else []
    tree.body = docstring + [_located(ast.parse(line).body[0], tree.body[0]) for line in prologue] \
        + body[len(docstring):]
    tree.name = prefix + loop.__name__
    tree.decorator_list = []
    module = ast.Module(body=[tree], type_ignores=[])
    ast.increment_lineno(module, loop.__code__.co_firstlineno - 1)
    ast.fix_missing_locations(module)
    return compile(module, loop.__code__.co_filename, "exec"), job.hoisted


def _function_def(fn):
    """``fn``'s ``def`` as parsed from its source, its first line at 1; OSError when that
    source is not the code running (the file changed since it was imported)."""
    source = textwrap.dedent(inspect.getsource(fn))
    node = ast.parse(source).body[0]
    if not isinstance(node, ast.FunctionDef):
        raise KernelError("{} is not a plain def".format(fn.__qualname__))
    space = dict(fn.__globals__)  # for its defaults
    exec(compile("\n" * (fn.__code__.co_firstlineno - 1) + source, fn.__code__.co_filename, "exec"), space)
    compiled_fn = space[node.name]
    if _instructions(compiled_fn.__code__) != _instructions(fn.__code__) or compiled_fn.__defaults__ != fn.__defaults__:
        raise OSError("the source of {} is not its code".format(fn.__qualname__))
    return node


def _instructions(code):
    """``code``'s instructions and those of the code it nests, without what a def compiled
    alone may lay out apart from the same def in its module: jump targets, and whether a
    method is loaded as an attribute (CPython 3.11 does both by context)."""
    out = [("LOAD_ATTR" if i.opname == "LOAD_METHOD" else i.opname,
            None if i.opcode in dis.hasjrel or i.opcode in dis.hasjabs or inspect.iscode(i.argval) else repr(i.argval))
           for i in dis.get_instructions(code)]
    return out + [_instructions(c) for c in code.co_consts if inspect.iscode(c)]


def _bound(tree):
    """Names the function assigns (its locals)."""
    return {node.id for node in ast.walk(tree) if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store)}


class _Kernel:
    """One kernel's parameters, body and final return value, from its source; ``every``:
    all the loop's kernels (those this one calls are inlined in it too)."""

    def __init__(self, name, fn, every):
        self.name, self.fn, self.every = name, fn, every
        outer = _function_def(fn)
        last = outer.body[-1]
        inner = {node.name: node for node in outer.body if isinstance(node, ast.FunctionDef)}
        if isinstance(last, ast.Return) and isinstance(last.value, ast.Name) and last.value.id in inner:
            self.factory, node = fn, inner[last.value.id]
            self.inner = node.name
        else:
            self.factory, node, self.inner = None, outer, None
        self.code = value_of(fn, None, self.inner)
        self.free = self.code.co_freevars if self.factory is not None else ()
        self._check(node)
        body = node.body[1:] if _is_docstring(node.body[0]) else node.body
        self.params = [a.arg for a in node.args.args]
        self.defaults = node.args.defaults
        self.body, self.result = (body[:-1], body[-1].value) if body and isinstance(body[-1], ast.Return) \
            else (body, None)
        self.locals = set(self.params) | _bound(node)
        self.globals = sorted({n.id for n in ast.walk(node) if isinstance(n, ast.Name)} - self.locals - set(self.free))

    def _check(self, node):
        a = node.args
        if a.vararg or a.kwarg or a.kwonlyargs or a.posonlyargs \
                or not all(isinstance(d, ast.Constant) for d in a.defaults):
            raise KernelError("kernel {} takes only plain parameters (defaults constants)".format(self.name))
        body = node.body
        for inner in ast.walk(node):
            if inner is not node and isinstance(inner, (ast.FunctionDef, ast.Lambda, ast.ClassDef)):
                raise KernelError("kernel {} defines a function".format(self.name))
            if isinstance(inner, _REFUSED):
                raise KernelError("kernel {} uses {}".format(self.name, type(inner).__name__.lower()))
            if isinstance(inner, ast.Return) and inner is not body[-1]:
                raise KernelError("kernel {} returns before its last statement (line {})".format(
                    self.name, inner.lineno))

    def rename(self, prefix, args):
        """(assignments of ``args`` to the parameters, body, result), every name of the
        kernel renamed under ``prefix``; a parameter the body never assigns, given a name,
        is read as that name."""
        assigned = _bound_in(self.body)
        names = {n: ast.Name(prefix + n) for n in set(self.params) | assigned | set(self.free) | set(self.globals)}
        assigns = []
        for param, arg in zip(self.params, args):
            if param not in assigned and isinstance(arg, ast.Name):
                names[param] = arg
            else:
                assigns.append(ast.Assign(targets=[ast.Name(prefix + param, ast.Store())], value=arg))
        renamer = _Renamer(names)
        body = [renamer.visit(copy.deepcopy(s)) for s in self.body]
        result = renamer.visit(copy.deepcopy(self.result)) if self.result is not None else None
        return assigns, body, result


def _named(prefix, kernel):
    """The prefix of a kernel's names in the loop: its name's length first, so that no two
    (kernel, name) pairs meet (``k`` + ``a_b`` and ``k_a`` + ``b``)."""
    return "{}{}{}_".format(prefix, len(kernel), kernel)


def _bound_in(statements):
    return {n.id for s in statements for n in ast.walk(s) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store)}


def _is_docstring(statement):
    return isinstance(statement, ast.Expr) and isinstance(statement.value, ast.Constant) \
        and isinstance(statement.value.value, str)


class _Renamer(ast.NodeTransformer):
    def __init__(self, names):
        self.names = names

    def visit_Name(self, node):
        given = self.names.get(node.id)
        if given is None:
            return node
        return ast.Name(given.id, node.ctx)


def _call_of(statement, kernels):
    """(targets or None, call) when ``statement`` is a whole-statement call of a kernel."""
    if isinstance(statement, ast.Assign) and len(statement.targets) == 1:
        targets, value = statement.targets[0], statement.value
    elif isinstance(statement, ast.Expr):
        targets, value = None, statement.value
    else:
        return None
    if isinstance(value, ast.Call) and isinstance(value.func, ast.Name) and value.func.id in kernels \
            and not value.keywords and not any(isinstance(a, ast.Starred) for a in value.args):
        return targets, value
    return None


class _Job:
    """One loop's compilation: its names' ``prefix``, the ``hoisted`` names it takes from
    its module (``compiled``), the factories whose instances it binds and inlines."""

    def __init__(self, prefix):
        self.prefix, self.hoisted, self.bound, self.inlined = prefix, {}, set(), set()


def _expand(statements, kernels, job, stack=()):
    """``statements`` with every whole-statement kernel call replaced by the kernel's body,
    and each factory's closure taken after the statement that binds its instance;
    ``stack``: the kernels being inlined (none is inlined into itself)."""
    out = []
    for statement in statements:
        for field in ("body", "orelse", "finalbody"):
            if isinstance(getattr(statement, field, None), list) and not isinstance(statement, ast.FunctionDef):
                setattr(statement, field, _expand(getattr(statement, field), kernels, job, stack))
        for handler in getattr(statement, "handlers", ()):
            handler.body = _expand(handler.body, kernels, job, stack)
        found = _call_of(statement, kernels)
        if found is None:
            out.append(statement)
            out.extend(_unpacks(statement, kernels, job))
        else:
            out.extend(_inline(statement, found, kernels, job, stack))
    return out


def _unpacks(statement, kernels, job):
    """After a statement that binds a kernel's instance: its closure's constants."""
    if not isinstance(statement, ast.Assign):
        return []
    bound = {n.id for t in statement.targets for n in ast.walk(t) if isinstance(n, ast.Name)}
    out = []
    for name in sorted(bound & set(kernels)):
        kernel = kernels[name]
        named = _named(job.prefix, name)
        job.hoisted[named + "code"] = (name, None, kernel.inner)
        job.bound.add(name)
        targets = ", ".join(named + f for f in kernel.free) + ("," if len(kernel.free) == 1 else "")
        text = "{}{}cells({}, {}code)".format(targets + " = " if kernel.free else "", PREFIX, name, named)
        out.append(_located(ast.parse(text).body[0], statement))
    return out


def _inline(statement, found, kernels, job, stack):
    """The kernel's body in place of ``statement``, a whole-statement call."""
    targets, call = found
    kernel = kernels[call.func.id]
    args = list(call.args)
    missing = len(kernel.params) - len(args)
    if not 0 <= missing <= len(kernel.defaults):
        raise KernelError("{} takes {} arguments, called with {} (line {})".format(
            kernel.name, len(kernel.params), len(args), statement.lineno))
    args += [copy.deepcopy(d) for d in kernel.defaults[len(kernel.defaults) - missing:]]
    named = _named(job.prefix, kernel.name)
    copies_in, body, result = kernel.rename(named, args)
    if kernel.factory is not None:
        job.inlined.add(call.func.id)
    for name in kernel.globals:
        if name not in kernel.fn.__globals__ and not hasattr(builtins, name):
            raise KernelError("kernel {} uses {}, which is not defined".format(kernel.name, name))
        job.hoisted[named + name] = (kernel.name, name, None)
    every, stack = kernel.every, stack + (kernel.name,)
    nested = {named + n: every[n] for n in kernel.globals if n in every and n not in stack
              and every[n].factory is None and kernel.fn.__globals__.get(n) is every[n].fn}
    out = copies_in + (_expand(body, nested, job, stack) if nested else body)
    if targets is not None and result is not None:
        own = {named + n for n in kernel.locals}
        out, targets, result = _into_targets(out, copies_in, targets, result, own)
    if targets is None:
        if result is not None:
            out.append(ast.Expr(result))
    elif _one_by_one(targets, result):
        out.extend(ast.Assign(targets=[t], value=v) for t, v in zip(targets.elts, result.elts))
    else:
        out.append(ast.Assign(targets=[targets], value=result if result is not None else ast.Constant(None)))
    return [_located(s, statement) for s in out]


def _into_targets(out, copies_in, targets, result, own):
    """The kernel's statements ``out`` computing straight into the call's target names
    where the result is one of the kernel's ``own`` locals and no other statement reads
    the target (the parameter's copy in, one of ``copies_in``, is then dropped):
    (statements, targets left, result left)."""
    tuples = isinstance(targets, ast.Tuple) and isinstance(result, ast.Tuple) and len(targets.elts) == len(result.elts)
    pairs = list(zip(targets.elts, result.elts)) if tuples else [(targets, result)]
    if not all(isinstance(t, ast.Name) for t, _ in pairs):
        return out, targets, result
    seen = collections.Counter(n.id for node in out + [v for _, v in pairs] for n in ast.walk(node)
                               if isinstance(n, ast.Name))
    results = collections.Counter(v.id for _, v in pairs if isinstance(v, ast.Name))
    wanted = collections.Counter(t.id for t, _ in pairs)
    copies = {s.targets[0].id: s for s in copies_in if isinstance(s.value, ast.Name)}
    into, dropped, kept = {}, set(), []
    for t, v in pairs:
        r = v.id if isinstance(v, ast.Name) and v.id in own else None
        copy_in = copies.get(r)
        copy_in = copy_in if copy_in is not None and copy_in.value.id == t.id else None
        if r is None or results[r] > 1 or wanted[t.id] > 1 or seen[t.id] != (copy_in is not None):
            kept.append((t, v))
            continue
        into[r] = ast.Name(t.id)
        if copy_in is not None:
            dropped.add(id(copy_in))
    renamer = _Renamer(into)
    out = [renamer.visit(node) for node in out if id(node) not in dropped]
    kept = [(t, renamer.visit(v)) for t, v in kept]
    if not kept:
        return out, None, None
    if len(kept) == 1:
        return out, kept[0][0], kept[0][1]
    return out, ast.Tuple([t for t, _ in kept], ast.Store()), ast.Tuple([v for _, v in kept], ast.Load())


def _one_by_one(targets, result):
    """Whether a tuple result may be assigned to its names one by one: no element reads a
    name assigned before it."""
    if not (isinstance(targets, ast.Tuple) and isinstance(result, ast.Tuple) and len(targets.elts) == len(result.elts)
            and all(isinstance(t, ast.Name) for t in targets.elts)):
        return False
    read = {n.id for n in ast.walk(result) if isinstance(n, ast.Name)}
    return not read & {t.id for t in targets.elts}


def _located(node, at):
    """``node`` and everything in it at ``at``'s line, for tracebacks into the loop."""
    for inner in ast.walk(node):
        if isinstance(inner, (ast.stmt, ast.expr, ast.excepthandler, ast.arg, ast.keyword)):
            inner.lineno, inner.end_lineno = at.lineno, at.end_lineno
            inner.col_offset, inner.end_col_offset = at.col_offset, at.end_col_offset
    return node
