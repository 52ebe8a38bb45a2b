"""FMU spec of the controller SFSMC21 (armcore.controllers.sfsmc21)."""
from armcore.controllers.sfsmc21 import SFSMC21
from controller_fmu.common import controller_spec

SPEC = controller_spec(SFSMC21)
