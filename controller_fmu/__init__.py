"""FMU specs of the four controllers, one module each (``ProposedANFTSMC``, ``ANFTSMC16``, ``FNTSMC17``,
``SFSMC21``), over the common declaration of :mod:`controller_fmu.common`."""
