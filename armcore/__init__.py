"""Model core of the two-link arm study: plain Python, no FMI, no numpy.

Every equation of the paper lives once in this package. The FMU specs (``plant_fmu``,
``reference_fmu``, ``controller_fmu``) and the direct closed loop (``cosim.direct``) call it; nothing
here knows about FMI or about a master. Module-level state is constants only, so that several FMUs can
load their own copy of the package in one process.
"""
