"""Source discovery: the Python source of what a model core reaches, read with :mod:`ast`.

A function's def (or lambda) is found in its module's tree by name and first line; a class's members
are looked up along its method resolution order, as Python does. Nothing here writes C.
"""
from __future__ import annotations

import ast
import inspect
from pathlib import Path

from .errors import Refused

_TREES = {}


def _module_tree(filename):
    if filename not in _TREES:
        _TREES[filename] = ast.parse(Path(filename).read_text(encoding="utf-8"), filename)
    return _TREES[filename]


def function_node(func):
    """(ast node of ``func``'s def or lambda, file name)."""
    code = func.__code__
    filename = inspect.getsourcefile(func) or code.co_filename
    if not filename or not Path(filename).exists():
        raise Refused(f"no source for {func.__qualname__}")
    tree = _module_tree(filename)
    want = "lambda" if func.__name__ == "<lambda>" else func.__name__
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.Lambda)):
            name = "lambda" if isinstance(node, ast.Lambda) else node.name
            first = node.lineno
            if isinstance(node, ast.FunctionDef) and node.decorator_list:
                first = node.decorator_list[0].lineno
            if name == want and first == code.co_firstlineno:
                args = [a.arg for a in node.args.args]
                if args == list(code.co_varnames[:code.co_argcount]):
                    return node, filename
    raise Refused(f"source of {func.__qualname__} not found")


def function_body(node):
    """The statements of a def, or of a lambda (its expression returned)."""
    return [ast.Return(node.body, lineno=node.body.lineno)] if isinstance(node, ast.Lambda) else node.body


def closure_constants(func):
    """{name: value} of the variables ``func`` reads from its enclosing functions (constants to it)."""
    if not func.__closure__:
        return {}
    return {name: cell.cell_contents for name, cell in zip(func.__code__.co_freevars, func.__closure__)}


def class_member(cls, name):
    """(True, the object ``name`` names in the class dict of ``cls`` or of its first base defining it),
    or (False, None)."""
    for klass in cls.__mro__:
        if name in klass.__dict__:
            return True, klass.__dict__[name]
    return False, None


def may_call(node):
    """True when compiling ``node`` may emit a call of the model's code (which may assign attributes)."""
    return any(isinstance(n, ast.Call) for n in ast.walk(node))


def _own_nodes(node):
    """The nodes of a function body, not descending into nested functions and classes."""
    todo = list(node.body) if isinstance(node.body, list) else [node.body]
    while todo:
        n = todo.pop()
        yield n
        if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Lambda)):
            continue
        todo.extend(ast.iter_child_nodes(n))


def assigned_names(node):
    """(names a function assigns, names it assigns at more than one place)."""
    count = {}
    for n in _own_nodes(node):
        if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store):
            count[n.id] = count.get(n.id, 0) + 1
        elif isinstance(n, (ast.FunctionDef, ast.ClassDef)):
            count[n.name] = count.get(n.name, 0) + 1
    params = {a.arg for a in node.args.args}
    return set(count) | params, {k for k, c in count.items() if c > 1 or k in params}


def free_names(node):
    """The names a nested def reads and neither takes as a parameter nor assigns, sorted."""
    params = {p.arg for p in node.args.args}
    assigned = {n.id for n in ast.walk(node) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store)}
    return sorted({n.id for n in ast.walk(node) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load)}
                  - params - assigned)
