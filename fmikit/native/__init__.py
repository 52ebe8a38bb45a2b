"""Native (C) FMUs: a model-agnostic FMI 2.0 Co-Simulation layer (``cs/``), the generator of a model's C
variable table from its modelDescription (``model_header``) and the native model description
(``description``). The build is ``fmikit.native.cs.build.build_native_fmu``."""
