"""fmikit: a Modelica-free FMI 2.0 co-simulation toolkit in Python.

It knows nothing of any particular model: a model author writes a plain-Python core and one
declarative spec; fmikit makes a strict FMU of it (model description, slave over pythonfmu, the
native binary), runs FMUs together in a fixed-step master, and checks FMUs for conformance.
"""
