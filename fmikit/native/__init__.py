"""The FMU binary (fmi2_python.c) and its cross-compilation (runtime.py)."""
