"""What the compiler refuses: :class:`CompileError` (every construct outside the subset, one
``file:line: construct`` line each) and :class:`Refused` (one construct, recorded while the compilation
goes on to find the others)."""


class CompileError(Exception):
    """The model is outside the compilable subset: ``errors`` is the list of ``file:line: construct``."""

    def __init__(self, errors):
        self.errors = list(errors)
        super().__init__("\n".join(self.errors))


class Refused(Exception):
    """One construct outside the subset (recorded; compilation goes on to find the others)."""


#: how an error names a construct outside the subset, by its ast class name
CONSTRUCTS = {
    "Dict": "dict display", "Set": "set display", "ListComp": "list comprehension",
    "DictComp": "dict comprehension", "SetComp": "set comprehension", "GeneratorExp": "generator expression",
    "Lambda": "lambda expression", "Await": "await", "Yield": "yield", "YieldFrom": "yield from",
    "NamedExpr": "assignment expression (:=)", "Slice": "slice", "Starred": "starred expression",
    "Try": "try statement", "With": "with statement", "Assert": "assert statement", "Delete": "del statement",
    "Global": "global statement", "Nonlocal": "nonlocal statement", "ClassDef": "class definition in a function",
    "Import": "import in a function", "ImportFrom": "import in a function", "Match": "match statement",
    "AsyncFunctionDef": "async function", "TryStar": "try statement",
}


def outside_subset(node, what):
    """The refusal of the ast ``node`` that no compiler method handles (``what``: statement, expression)."""
    name = type(node).__name__
    return Refused(CONSTRUCTS.get(name, f"{what} {name}"))
