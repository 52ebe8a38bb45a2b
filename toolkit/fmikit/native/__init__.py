"""The native (C) FMUs of fmikit: Python-free binaries whose model is compiled to C.

``cs/``: the model-agnostic FMI 2.0 and FMI 3.0 layer (``fmikit_layer.c`` with ``fmi2_cs.c`` and
``fmi3_cs.c`` over a name table) and the build, ``fmikit.native.cs.build.build_native_fmu``
(docs/NATIVE.md); ``model_header.py``: the generator of a model's C variable table from its
modelDescription; ``libm/``: the libm compiled into the binaries of platforms whose C runtime is not
glibc. The model's C comes from :mod:`fmikit.compiler`.

The binary of Python FMUs is :mod:`fmikit.pyfmu`; the toolchain both share is :mod:`fmikit.toolchain`.
"""
