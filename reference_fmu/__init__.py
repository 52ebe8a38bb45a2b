"""FMU spec of the reference trajectory (``ReferenceTrajectory``); built by ``python cosim/build.py``."""
