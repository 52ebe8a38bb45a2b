"""Drive one FMU instance through fmpy's low-level FMI 2.0 API (for tests)."""
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave


class Instance:
    def __init__(self, fmu_path, unzipdir, name="inst", start_time=0.0, parameters=None, logger=None):
        self.md = read_model_description(str(fmu_path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.var = {v.name: v for v in self.md.modelVariables}
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=unzipdir,
                               modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.slave.instantiate(loggingOn=False)
        self.slave.setupExperiment(startTime=start_time)
        for k, v in (parameters or {}).items():
            if self.var[k].type == "Boolean":
                self.slave.setBoolean([self.vr[k]], [bool(v)])
            else:
                self.slave.setReal([self.vr[k]], [float(v)])
        self.slave.enterInitializationMode()
        self.slave.exitInitializationMode()

    def names(self, causality):
        return [v.name for v in self.md.modelVariables if v.causality == causality]

    def set(self, **values):
        self.slave.setReal([self.vr[k] for k in values], [float(x) for x in values.values()])

    def get(self, *names):
        return self.slave.getReal([self.vr[n] for n in names])

    def step(self, t, h):
        self.slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def close(self):
        self.slave.terminate()
        self.slave.freeInstance()
