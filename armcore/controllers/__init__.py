"""The controllers of the study, one module each; ``catalog.CONTROLLERS`` maps the study's keys to them.

This file imports nothing, so that a controller's FMU bundles only its own law.
"""
