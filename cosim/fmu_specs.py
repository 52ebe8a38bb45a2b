"""The arm's six FMUs: model identifier -> spec reference, where they are built, the generation tool."""
from armcore.controllers.catalog import CONTROLLERS
from cosim import project_dir

FMU_DIR = project_dir() / "fmus"

#: model identifier -> spec reference, in build order
SPECS = {
    "RobotArmPlant": "plant_fmu.RobotArmPlant:SPEC",
    "ReferenceTrajectory": "reference_fmu.ReferenceTrajectory:SPEC",
    **{law.__name__: f"controller_fmu.{law.__name__}:SPEC" for law in CONTROLLERS.values()},
}
GENERATION_TOOL = "fmi-arm-cosim build (fmikit)"
