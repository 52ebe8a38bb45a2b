"""Example models built with fmikit (each a plain-Python core and one FmuSpec)."""
