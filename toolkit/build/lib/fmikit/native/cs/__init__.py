"""The model-agnostic FMI 2.0 Co-Simulation layer in C (fmi2_cs.c, fmikit_model.h) and its build."""
