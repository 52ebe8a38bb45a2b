"""Test-only models of the compiler tests (tests/test_native_compiler.py)."""
