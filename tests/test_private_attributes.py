"""No module reaches into another's private attributes: ``obj._name``, with ``obj`` not
``self`` or ``cls``, is used only where ``_name`` is the module's own (assigned, or a
function or class it defines), and never through a name the module imports from
brickrl (``Base._helper(self)``)."""

import ast
import pathlib

SRC = pathlib.Path(__file__).resolve().parent.parent / "src" / "brickrl"


def _private(name):
    return name.startswith("_") and not name.startswith("__")


def cross_module_uses(path):
    """``(line, "obj._name")`` of each private attribute ``path`` uses that is not its own."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    own, imported = set(), set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            own.add(node.name)
        elif isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store):
            own.add(node.attr)
        elif isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").startswith("brickrl")):
            imported.update(alias.asname or alias.name for alias in node.names)
        elif isinstance(node, ast.Import):
            imported.update(alias.asname or alias.name for alias in node.names
                            if alias.name.startswith("brickrl"))
    uses = []
    for node in ast.walk(tree):
        if not (isinstance(node, ast.Attribute) and _private(node.attr)):
            continue
        base = node.value.id if isinstance(node.value, ast.Name) else None
        if base in ("self", "cls"):
            continue
        if node.attr not in own or base in imported:
            if base is not None and base not in imported and base not in own and not _local(tree, base):
                continue  # a standard module's (os._exit)
            uses.append((node.lineno, "{}.{}".format(ast.unparse(node.value), node.attr)))
    return uses


def _local(tree, name):
    """Whether ``name`` is bound in the module other than by an import (a variable)."""
    return any(isinstance(n, ast.Name) and n.id == name and isinstance(n.ctx, ast.Store) for n in ast.walk(tree)) \
        or any(isinstance(n, ast.arg) and n.arg == name for n in ast.walk(tree))


def test_no_module_uses_another_module_s_private_attributes():
    found = ["{}:{}: {}".format(p.relative_to(SRC), line, use)
             for p in sorted(SRC.rglob("*.py")) for line, use in cross_module_uses(p)]
    assert found == []


def test_the_scan_finds_a_planted_use(tmp_path):
    planted = tmp_path / "planted.py"
    planted.write_text("from brickrl.core.agent import Agent\n\n\ndef f(world, agent):\n"
                       "    return world._px, Agent._hidden(agent)\n")
    assert [use for _, use in cross_module_uses(planted)] == ["world._px", "Agent._hidden"]
