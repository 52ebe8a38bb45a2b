"""FMU spec of the controller ProposedANFTSMC (armcore.controllers.proposed)."""
from armcore.controllers.proposed import ProposedANFTSMC
from controller_fmu.common import controller_spec

SPEC = controller_spec(ProposedANFTSMC)
