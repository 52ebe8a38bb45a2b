"""One C function being written: a specialization of a Python function (for one signature of its
arguments), with its Python scope and its C text (parameters, locals, temporaries, labels, lines)."""
from __future__ import annotations

from .values import C_TYPE


def cond(c):
    """``(c)`` for an if: without doubled parentheses (clang's -Wparentheses-equality)."""
    if c.startswith("(") and c.endswith(")"):
        depth = 0
        for i, ch in enumerate(c):
            depth += ch == "("
            depth -= ch == ")"
            if depth == 0 and i < len(c) - 1:
                return f"({c})"
        return c
    return f"({c})"


class Function:
    """One specialization of a Python function (for one signature of its arguments) as a C function."""

    def __init__(self, node, filename, cname, globals_, closure_consts):
        self.node, self.filename = node, filename
        self.cname, self.globals, self.closure_consts = cname, globals_, closure_consts
        self.params = []        # C parameter declarations
        self.lines = []
        self.decls = {}         # C local name -> C type
        self.vars = {}          # Python local name -> V (c: the C variable)
        self.ret = None         # V template of the return value (None: not yet known; V('none'): none)
        self.ret_outs = []      # names of the out-parameters
        self.tmp = 0
        self.loops = []         # (break label or None, continue label or None)
        self.depth = 0          # nesting in run-time branches and loops
        self.is_factory = False
        self.model_class = None
        self.locals = set()     # names the function assigns (Python's local variables)
        self.reassigned = set() # names assigned more than once
        self.indent = 1
        self.done = False

    def emit(self, line):
        self.lines.append("    " * self.indent + line)

    def new_tmp(self, kind):
        self.tmp += 1
        name = f"t{self.tmp}"
        self.decls[name] = C_TYPE[kind]
        return name

    def new_label(self, what):
        self.tmp += 1
        return f"L{self.tmp}_{what}"

    def check(self, call):
        """Emit a call of a raising fmikit_pyfloat.h helper."""
        self.emit(f"if ((fk_e = {call}) != 0) return fk_raise(err, fk_e);")

    def where(self, node):
        return f"{self.filename}:{getattr(node, 'lineno', self.node.lineno)}"
