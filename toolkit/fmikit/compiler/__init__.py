"""Compile a spec's model core, written in a subset of Python, to C over the native layer (fmikit_model.h).

``compile_spec(spec)`` reads the Python source of what the spec's model reaches (the ``model=`` factory,
the class it builds and its base classes, ``evaluate``/``advance``, and the functions, methods and module
constants they call) with :mod:`ast`, and writes one C file whose results are those of CPython bit for
bit: every float operation is written in Python's order (no reassociation, no fused multiply-add: the
build uses ``-ffp-contract=off``), ``/ // % **`` and the ``math`` functions go through
``fmikit_pyfloat.h`` (CPython's special cases and its exceptions), ``sin cos exp pow`` through the libm
layer (glibc's results on every platform), and a ``raise`` gives Python's message byte for byte.

The subset is stated in docs/COMPILER.md. Anything outside it is a :class:`CompileError` listing every
offending construct, one ``file:line: construct`` line each: the compiler never writes code that would
behave differently from the Python.

Types are fixed at compile time: float, int (64-bit; beyond that OverflowError, where Python would grow),
bool, fixed-size tuples (unpacked into C variables), fixed-size lists of numbers as attributes, and
objects of the model's classes (a C struct per class, sub-objects embedded). Strings exist at compile
time only (constant names and the text of error messages). The FMU state is the model object's struct
(the layer saves and restores it whole), so ``get_state``/``set_state`` are not compiled.

The modules, from the ground up: errors; values (the C types and Python's number rules) and sources
(reading the core); cfunction and cfile (the C text), builtin_calls; the compiler's parts statements,
assignments, expressions, operators and calls; model (ModelCompiler and compile_spec).
"""
from .errors import CompileError
from .model import CompiledModel, compile_spec

__all__ = ["CompileError", "CompiledModel", "compile_spec"]
