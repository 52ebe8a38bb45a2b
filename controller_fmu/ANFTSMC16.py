"""FMU spec of the controller ANFTSMC16 (armcore.controllers.anftsmc16)."""
from armcore.controllers.anftsmc16 import ANFTSMC16
from controller_fmu.common import controller_spec

SPEC = controller_spec(ANFTSMC16)
