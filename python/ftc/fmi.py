"""One FMU instance addressed by variable names, through fmpy: what `ftc.score` flies
the benchmark with, and the master of the repository's FMU tests (`examples/ftc_cosim.py`)
too. This module imports nothing of the package, so that the master loads it by path."""

import pathlib

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2LastSuccessfulTime
from fmpy.fmi3 import FMU3Slave


class Unit:
    """One FMU instance addressed by variable names: an FMI 2.0 archive through
    fmpy's FMU2Slave, an FMI 3.0 archive (target/fmu/fmi3) through FMU3Slave."""

    def __init__(self, fmu_path, instance_name, unzip_dir=None, logger=None):
        self.path = pathlib.Path(fmu_path)
        self.description = read_model_description(str(self.path))
        self.unzip_dir = unzip_dir or extract(str(self.path))
        self.variables = {v.name: v for v in self.description.modelVariables}
        self.fmi3 = self.description.fmiVersion == "3.0"
        kind = FMU3Slave if self.fmi3 else FMU2Slave
        self.fmu = kind(
            guid=self.description.guid,
            unzipDirectory=self.unzip_dir,
            modelIdentifier=self.description.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        if self.fmi3:
            self.fmu.instantiate(logMessage=logger)
        else:
            self.fmu.instantiate(callbacks=logger)
        self.get_real = self.fmu.getFloat64 if self.fmi3 else self.fmu.getReal
        self.set_real = self.fmu.setFloat64 if self.fmi3 else self.fmu.setReal

    def vrs(self, names):
        return [self.variables[n].valueReference for n in names]

    def set(self, **values):
        """Sets variables by name, each through the setter of its type."""
        for name, value in values.items():
            v = self.variables[name]
            if v.type in ("Real", "Float64"):
                self.set_real([v.valueReference], [float(value)])
            elif v.type in ("Integer", "Int32"):
                (self.fmu.setInt32 if self.fmi3 else self.fmu.setInteger)([v.valueReference], [int(value)])
            else:
                self.fmu.setBoolean([v.valueReference], [bool(value)])

    def get(self, names):
        """Reads Real (Float64) variables by name."""
        return self.get_real(self.vrs(names))

    def start(self, start_time=0.0):
        """Into initialization mode at `start_time`."""
        if self.fmi3:
            self.fmu.enterInitializationMode(startTime=start_time)
        else:
            self.fmu.setupExperiment(startTime=start_time)
            self.fmu.enterInitializationMode()

    def step(self, t, h):
        """One doStep; raises FMICallException when it is discarded."""
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def last_successful_time(self):
        """After a discarded step (FMI 3.0: the independent variable `time`)."""
        if self.fmi3:
            return self.get(["time"])[0]
        return self.fmu.getRealStatus(fmi2LastSuccessfulTime)

    def free(self):
        self.fmu.freeInstance()
