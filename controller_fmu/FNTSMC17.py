"""FMU spec of the controller FNTSMC17 (armcore.controllers.fntsmc17)."""
from armcore.controllers.fntsmc17 import FNTSMC17
from controller_fmu.common import controller_spec

SPEC = controller_spec(FNTSMC17)
