"""FMU spec of the plant (``RobotArmPlant``); built by ``python cosim/build.py``."""
