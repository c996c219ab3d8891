"""Misuse of the FMI API: each call gets its exact status, a logged reason, and the
instance (and the process) survive. Also: instances are independent, reset
restarts exactly, and FMU states round-trip through serialization."""

import math
from ctypes import byref

import numpy as np
import pytest
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Discard,
    fmi2DoStepStatus,
    fmi2Error,
    fmi2LastSuccessfulTime,
    fmi2OK,
    fmi2PendingStatus,
    fmi2Terminated,
)
from fmpy.logging import addLoggerProxy

from ftc_cosim import CONTROLS, ESTIMATES, PLANT_OUTPUTS, SIGNALS, Recording, Unit, exchange, fly, gauss_seidel, grid, initialize


class Log:
    """fmi2CallbackFunctions whose logger (behind fmpy's printf proxy) records every message."""

    def __init__(self):
        self.messages = []

        def logger(env, name, status, category, message):
            self.messages.append((name.decode(), status, category.decode(), message.decode()))

        self._logger = fmi2CallbackLoggerTYPE(logger)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._logger
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(byref(self.callbacks))

    def last(self):
        return self.messages[-1]


# fmpy's printf proxy routes every instance's messages to the logger registered last,
# so one Log lives as long as the process.
LOG = Log()


@pytest.fixture
def log():
    LOG.messages.clear()
    return LOG


@pytest.fixture
def plant(plant_fmu, log):
    unit = Unit(plant_fmu, "plant", logger=log.callbacks)
    yield unit
    unit.free()


def status_of(call, *args):
    try:
        call(*args)
        return fmi2OK
    except FMICallException as e:
        return e.status


def start(unit):
    unit.fmu.setupExperiment(startTime=0.0)
    unit.fmu.enterInitializationMode()
    unit.fmu.exitInitializationMode()


def test_wrong_guid_is_rejected(plant_fmu, log):
    md = read_model_description(str(plant_fmu))
    fmu = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=extract(str(plant_fmu)), modelIdentifier="UavPlant", instanceName="wrong")
    with pytest.raises(Exception, match="Failed to instantiate"):
        fmu.instantiate(callbacks=log.callbacks)
    name, status, category, message = log.last()
    assert (name, status, category) == ("wrong", fmi2Error, "logStatusError")
    assert "unknown instantiation token {00000000-0000-0000-0000-000000000000}" in message and md.guid in message
    fmu.freeLibrary()


def test_do_step_before_initialization_and_after_terminate(plant, log):
    assert status_of(plant.fmu.doStep, 0.0, 0.001) == fmi2Error
    assert log.last()[1:] == (fmi2Error, "logStatusError", "fmi2DoStep: illegal call in state Instantiated")
    plant.fmu.setupExperiment(startTime=0.0)
    plant.fmu.enterInitializationMode()
    assert status_of(plant.fmu.doStep, 0.0, 0.001) == fmi2Error
    assert log.last()[3] == "fmi2DoStep: illegal call in state InitializationMode"
    plant.fmu.exitInitializationMode()
    assert status_of(plant.fmu.doStep, 0.0, 0.001) == fmi2OK
    assert status_of(plant.fmu.doStep, 0.0, 0.001) == fmi2Error, "the communication point must be the FMU's time"
    assert log.last()[3] == "fmi2DoStep: currentCommunicationPoint = 0 s is not the FMU's time 0.001 s"
    assert status_of(plant.fmu.doStep, 0.001, 0.0) == fmi2Error
    assert log.last()[3] == "fmi2DoStep: communicationStepSize = 0 must be a finite number > 0"
    assert status_of(plant.fmu.doStep, 0.001, -0.001) == fmi2Error
    before = plant.get(["V"])
    assert math.isfinite(before[0]) and abs(before[0] - 300.0) < 0.01
    plant.fmu.terminate()
    assert status_of(plant.fmu.doStep, 0.001, 0.001) == fmi2Error
    assert log.last()[3] == "fmi2DoStep: illegal call in state Terminated"
    assert plant.get(["V"]) == before, "values stay readable after terminate"


def test_fixed_parameter_cannot_be_set_after_initialization(plant, log):
    start(plant)
    assert status_of(plant.fmu.setReal, plant.vrs(["V0"]), [250.0]) == fmi2Error
    assert log.last()[3] == "fmi2SetReal: V0 is a fixed parameter and cannot be set after initialization (reset first)"
    assert plant.get(["V0", "V"]) == [300.0, 300.0]
    assert status_of(plant.fmu.setInteger, plant.vrs(["scenario"]), [0]) == fmi2Error
    # Inputs stay settable, and the instance steps on.
    assert status_of(plant.fmu.setReal, plant.vrs(["T"]), [50_000.0]) == fmi2OK
    assert status_of(plant.fmu.doStep, 0.0, 0.001) == fmi2OK


def test_wrong_types_and_bounds(plant, log):
    assert status_of(plant.fmu.setReal, plant.vrs(["scenario"]), [1.0]) == fmi2Error
    assert log.last()[3] == "fmi2SetReal: scenario is a Integer variable, not Real"
    assert status_of(plant.fmu.setInteger, plant.vrs(["scenario"]), [2]) == fmi2Discard
    assert log.last()[1:3] == (fmi2Discard, "logStatusDiscard")
    assert log.last()[3] == "fmi2SetInteger: scenario = 2 is outside [0, 1]; the value was not taken"
    assert status_of(plant.fmu.setReal, [10_000], [1.0]) == fmi2Error
    assert log.last()[3] == "fmi2SetReal: unknown value reference 10000"
    assert status_of(plant.fmu.setReal, plant.vrs(["V"]), [1.0]) == fmi2Error
    assert log.last()[3] == "fmi2SetReal: V is an output and cannot be set"


def test_nan_input_is_discarded(plant, log):
    start(plant)
    assert status_of(plant.fmu.setReal, plant.vrs(["T", "n"]), [45_000.0, math.nan]) == fmi2Discard
    assert log.last()[3] == "fmi2SetReal: n = NaN is not a finite number; the value was not taken"
    assert plant.get(["T", "n"]) == [40_982.5, 1.0], "all or none of the values are taken"
    assert status_of(plant.fmu.setReal, plant.vrs(["w_V"]), [math.inf]) == fmi2Discard
    assert status_of(plant.fmu.doStep, 0.0, 0.001) == fmi2OK
    assert plant.fmu.getStatus(fmi2DoStepStatus) == fmi2OK


def test_diverging_state_is_discarded_with_the_last_successful_time(plant, log):
    plant.fmu.setupExperiment(startTime=0.0)
    plant.fmu.enterInitializationMode()
    plant.set(V0=1.0, scenario=0)  # 1 m/s: the induced drag stops the aircraft within 2 ms
    plant.fmu.exitInitializationMode()
    plant.set(T=0.0)
    assert status_of(plant.fmu.doStep, 0.0, 0.01) == fmi2Discard
    name, status, category, message = log.last()
    assert (name, status, category) == ("plant", fmi2Discard, "logStatusDiscard")
    assert message.startswith("fmi2DoStep: diverged at t = ") and "airspeed V reached zero" in message
    assert plant.fmu.getBooleanStatus(fmi2Terminated) is True
    last = plant.fmu.getRealStatus(fmi2LastSuccessfulTime)
    assert last in (0.0, 0.001), last
    assert plant.fmu.getStatus(fmi2DoStepStatus) == fmi2Discard
    assert status_of(plant.fmu.getStatus, fmi2PendingStatus) == fmi2Discard
    v = plant.get(["V"])[0]
    assert 0.0 < v <= 1.0, "the outputs are those of the last good sub-step"
    assert status_of(plant.fmu.doStep, last, 0.001) == fmi2Error
    assert log.last()[3] == "fmi2DoStep: illegal call in state StepFailed"
    assert status_of(plant.fmu.terminate) == fmi2OK


def test_percent_signs_reach_the_logger_verbatim(plant_fmu, log):
    unit = Unit(plant_fmu, "plant %s %n %d %%", logger=log.callbacks)
    try:
        assert status_of(unit.fmu.setDebugLogging, True, ["log%s%n%x"]) == fmi2Error
        assert log.last() == ("plant %s %n %d %%", fmi2Error, "logStatusError", 'fmi2SetDebugLogging: unknown log category "log%s%n%x"')
        # Debug logging: every successful call is logged in category logCalls.
        unit.fmu.setDebugLogging(True, ["logCalls"])
        unit.fmu.setupExperiment(startTime=0.0)
        assert log.last() == ("plant %s %n %d %%", fmi2OK, "logCalls", "fmi2SetupExperiment")
    finally:
        unit.free()


def pair(fmu_dir, suffix):
    plant = Unit(fmu_dir / "UavPlant.fmu", "plant" + suffix)
    controller = Unit(fmu_dir / "FtcController.fmu", "controller" + suffix)
    initialize(plant, controller)
    return plant, controller


def assert_identical(a, b):
    assert a.samples == b.samples and a.diverged_at == b.diverged_at
    for name in SIGNALS:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)


def test_interleaved_instances_equal_one_alone(fmu_dir):
    alone = fly(h=0.001, duration=5.0, fmu_dir=fmu_dir)
    (p1, c1), (p2, c2) = pair(fmu_dir, "1"), pair(fmu_dir, "2")
    # The two pairs alternate call by call through the same shared library.
    points = grid(5.0, 0.001)
    recs = [Recording(len(points)), Recording(len(points))]
    units = [(p1, c1), (p2, c2)]
    vrs = [({"x": p.vrs(PLANT_OUTPUTS), "u": p.vrs(CONTROLS)}, {"x": c.vrs(PLANT_OUTPUTS), "outputs": c.vrs(CONTROLS + ESTIMATES)}) for p, c in units]
    for k, t in enumerate(points):
        for (p, c), (pv, cv), rec in zip(units, vrs, recs):
            rec.push(t, exchange(p, c, pv, cv))
        if k + 1 == len(points):
            break
        for p, c in units:
            c.fmu.doStep(t, points[k + 1] - t)
        for p, c in units:
            p.fmu.doStep(t, points[k + 1] - t)
    for rec in recs:
        assert_identical(rec, alone)
    for unit in (p1, c1, p2, c2):
        unit.free()


def test_reset_then_rerun_is_identical(fmu_dir):
    plant, controller = Unit(fmu_dir / "UavPlant.fmu", "plant"), Unit(fmu_dir / "FtcController.fmu", "controller")

    def run():
        plant.set(V0=295.0)  # parameters set in the Instantiated state
        controller.set(m_max=0.3)
        initialize(plant, controller)
        return gauss_seidel(plant, controller, 0.002, 3.0)

    try:
        first = run()
        assert first.signals["V"][0] == 295.0
        for unit in (plant, controller):
            assert status_of(unit.fmu.reset) == fmi2OK
            assert status_of(unit.fmu.getReal, unit.vrs(["step"])) == fmi2Error, "values are not readable in Instantiated"
        for unit in (plant, controller):
            unit.fmu.setupExperiment(startTime=0.0)
            unit.fmu.enterInitializationMode()
        assert plant.get(["V0", "V"]) == [300.0, 300.0] and controller.get(["m_max", "m"]) == [0.0, 0.15], "reset restores the start values"
        for unit in (plant, controller):
            assert status_of(unit.fmu.reset) == fmi2OK, "reset is legal in initialization mode too"
        second = run()
        assert_identical(first, second)
    finally:
        plant.free()
        controller.free()


# Header: magic, instantiation token, 7 words, start time; then every variable and the model state.
HEADER = 8 + 38 + 4 * 7 + 8
# The controller's values: 77, the fault flags and the fdi_* parameters (6), governor and r_gov_* (4); its model state: 26,
# and the flags' persistence timers and raised states (6; snapshot layout 3). The plant's values: 30,
# and the stuck_*, bias_* and *_meas variables (15); its model state: 13, the actuator bias (3) and
# the frozen commands (6; snapshot layout 2).
SERIALIZED_SIZE = {"UavPlant": HEADER + 8 * (30 + 15 + 13 + 3 + 6), "FtcController": HEADER + 8 * (77 + 6 + 4 + 26 + 6)}


def test_fmu_state_round_trip_reproduces_the_trajectory(fmu_dir):
    plant, controller = pair(fmu_dir, "")
    saved = {}

    def save(k, t):
        if k == 2000:
            saved["states"] = [u.fmu.getFMUstate() for u in (plant, controller)]

    try:
        reference = gauss_seidel(plant, controller, 0.001, 4.0, on_step=save)
        blobs = [u.fmu.serializeFMUstate(s) for u, s in zip((plant, controller), saved["states"])]
        assert [len(b) for b in blobs] == [SERIALIZED_SIZE["UavPlant"], SERIALIZED_SIZE["FtcController"]]
        assert all(b.startswith(b"ftc-fmu\0") for b in blobs)
        # Roll back in memory, then from the serialized bytes: both continue exactly as before.
        for u, s in zip((plant, controller), saved["states"]):
            u.fmu.setFMUstate(s)
        rerun = gauss_seidel(plant, controller, 0.001, 4.0, first=2000)
        restored = [u.fmu.deSerializeFMUstate(b) for u, b in zip((plant, controller), blobs)]
        for u, s in zip((plant, controller), restored):
            u.fmu.setFMUstate(s)
        from_bytes = gauss_seidel(plant, controller, 0.001, 4.0, first=2000)
        for rec in (rerun, from_bytes):
            assert rec.samples == 2001
            for name in SIGNALS:
                np.testing.assert_array_equal(rec[name], reference[name][2000:], err_msg=name)
        # A truncated or foreign byte string is refused.
        assert status_of(plant.fmu.deSerializeFMUstate, blobs[0][:-8]) == fmi2Error
        assert status_of(controller.fmu.deSerializeFMUstate, blobs[0]) == fmi2Error
        for u, states in ((plant, (saved["states"][0], restored[0])), (controller, (saved["states"][1], restored[1]))):
            for s in states:
                u.fmu.freeFMUstate(s)
    finally:
        plant.free()
        controller.free()
