"""The four controllers of the study, by key (Table 1 and Table 2 of the paper).

The key names a controller in the study; the class name is its FMU's model identifier."""

from .anftsmc16 import ANFTSMC16
from .fntsmc17 import FNTSMC17
from .proposed import ProposedANFTSMC
from .sfsmc21 import SFSMC21

#: study key -> controller class, in the order of Table 3
CONTROLLERS = {
    cls.KEY: cls for cls in (ProposedANFTSMC, ANFTSMC16, FNTSMC17, SFSMC21)
}
