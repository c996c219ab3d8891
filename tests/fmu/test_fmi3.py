"""The FMI 3.0 archives (target/fmu/fmi3) under fmpy's FMU3Slave: the Co-Simulation
closed loop equals the FMI 2.0 one bit for bit, FMU states round-trip through
serialization, every misuse gets its exact status and a logged reason, and after a
discarded step the outputs are the last successful values (FMI 2.0 and 3.0)."""

import ctypes
import math

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2Discard
from fmpy.fmi3 import FMU3Slave, fmi3Discard, fmi3Error, fmi3OK

from ftc_cosim import CONTROLS, ESTIMATES, SIGNALS, Unit, fly, gauss_seidel, initialize


class Log3:
    """An fmi3LogMessageCallback that records (status, category, message)."""

    def __init__(self):
        self.messages = []

    def __call__(self, env, status, category, message):
        self.messages.append((status, category.decode(), message.decode()))

    def last(self):
        return self.messages[-1]


@pytest.fixture
def log():
    return Log3()


@pytest.fixture
def fmi3_dir(fmu_dir):
    return fmu_dir / "fmi3"


def status_of(call, *args):
    try:
        call(*args)
        return fmi3OK
    except FMICallException as e:
        return e.status


def assert_identical(a, b):
    assert a.samples == b.samples and a.diverged_at == b.diverged_at
    for name in SIGNALS:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)


def test_fmi3_co_simulation_equals_fmi2_bit_for_bit(fmu_dir, fmi3_dir):
    fmi2 = fly(h=0.001, duration=60.0, fmu_dir=fmu_dir)
    fmi3 = fly(h=0.001, duration=60.0, fmu_dir=fmi3_dir)
    assert fmi2.diverged_at is None and fmi2.samples == 60_001
    assert_identical(fmi3, fmi2)


def test_fmi3_state_saved_serialized_restored_and_replayed(fmi3_dir):
    plant, controller = Unit(fmi3_dir / "UavPlant.fmu", "plant"), Unit(fmi3_dir / "FtcController.fmu", "controller")
    try:
        initialize(plant, controller)
        saved = {}

        def save(k, t):
            if k == 5000:
                states = [u.fmu.getFMUState() for u in (plant, controller)]
                saved["bytes"] = [u.fmu.serializeFMUState(s) for u, s in zip((plant, controller), states)]
                saved["states"] = states

        first = gauss_seidel(plant, controller, 0.001, 10.0, on_step=save)
        assert all(b.startswith(b"ftc-fmu\0") for b in saved["bytes"])
        assert saved["bytes"][0][8:46].decode() == plant.description.guid, "bound to the instantiation token"
        # Roll back in memory and replay; then from the serialized bytes into fresh instances.
        for u, s in zip((plant, controller), saved["states"]):
            u.fmu.setFMUState(s)
        replay = gauss_seidel(plant, controller, 0.001, 10.0, first=5000)
        for name in SIGNALS:
            np.testing.assert_array_equal(replay[name], first[name][5000:], err_msg=name)
        fresh = [Unit(fmi3_dir / f"{n}.fmu", n + "2") for n in ("UavPlant", "FtcController")]
        try:
            for u, b in zip(fresh, saved["bytes"]):
                u.fmu.setFMUState(u.fmu.deserializeFMUState(b))
            again = gauss_seidel(*fresh, 0.001, 10.0, first=5000)
            for name in SIGNALS:
                np.testing.assert_array_equal(again[name], first[name][5000:], err_msg=name)
        finally:
            for u in fresh:
                u.free()
    finally:
        plant.free()
        controller.free()


def fmu3(path, name, log, token=None):
    md = read_model_description(str(path))
    fmu = FMU3Slave(guid=token or md.guid, unzipDirectory=extract(str(path)), modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    fmu.instantiate(logMessage=log)
    return fmu, {v.name: v.valueReference for v in md.modelVariables}


def raw_do_step(fmu, t, h):
    """fmi3DoStep through the C ABI, returning the status and every output argument."""
    f = fmu.dll.fmi3DoStep
    f.restype = ctypes.c_int
    f.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_bool] + [ctypes.POINTER(ctypes.c_bool)] * 3 + [ctypes.POINTER(ctypes.c_double)]
    event, terminate, early, last = ctypes.c_bool(True), ctypes.c_bool(), ctypes.c_bool(True), ctypes.c_double(math.nan)
    status = f(fmu.component, t, h, True, ctypes.byref(event), ctypes.byref(terminate), ctypes.byref(early), ctypes.byref(last))
    return status, event.value, terminate.value, early.value, last.value


def test_fmi3_misuse_matrix(fmi3_dir, log):
    path = fmi3_dir / "UavPlant.fmu"
    with pytest.raises(Exception, match="Failed to instantiate"):
        fmu3(path, "wrong", log, token="{00000000-0000-0000-0000-000000000000}")
    status, category, message = log.last()
    assert (status, category) == (fmi3Error, "logStatusError")
    assert message.startswith("fmi3InstantiateCoSimulation: wrong: unknown instantiation token {00000000-0000-0000-0000-000000000000}")

    fmu, vr = fmu3(path, "plant", log)
    try:
        assert status_of(fmu.doStep, 0.0, 0.001) == fmi3Error
        assert log.last() == (fmi3Error, "logStatusError", "fmi3DoStep: illegal call in state Instantiated")
        assert status_of(fmu.getFloat64, [vr["V"]]) == fmi3Error, "no values before initialization"
        assert status_of(fmu.setFloat64, [vr["scenario"]], [1.0]) == fmi3Error
        assert log.last()[2] == "fmi3SetFloat64: scenario is a Integer variable, not Real"
        assert status_of(fmu.setInt32, [vr["scenario"]], [2]) == fmi3Discard
        assert log.last() == (fmi3Discard, "logStatusDiscard", "fmi3SetInt32: scenario = 2 is outside [0, 1]; the value was not taken")
        assert status_of(fmu.setFloat64, [10_000], [1.0]) == fmi3Error
        assert log.last()[2] == "fmi3SetFloat64: unknown value reference 10000"
        assert status_of(fmu.setFloat64, [vr["V"]], [1.0]) == fmi3Error
        assert log.last()[2] == "fmi3SetFloat64: V is an output and cannot be set"
        assert status_of(fmu.setFloat64, [vr["time"]], [1.0]) == fmi3Error
        assert status_of(fmu.setFloat32, [vr["T"]], [1.0]) == fmi3Error
        assert log.last()[2] == "fmi3SetFloat32: value reference 0 is no Float32 variable: the model has Float64, Int32 and Boolean variables only"
        assert status_of(fmu.exitInitializationMode) == fmi3Error
        assert log.last()[2] == "fmi3ExitInitializationMode: illegal call in state Instantiated"
        fmu.enterInitializationMode(startTime=0.0)
        assert status_of(fmu.enterInitializationMode) == fmi3Error
        assert fmu.getFloat64([vr["V"], vr["time"]]) == [300.0, 0.0]
        # nValues must equal nValueReferences: every variable is a scalar.
        values = (ctypes.c_double * 2)()
        refs = (ctypes.c_uint32 * 1)(vr["V"])
        assert status_of(fmu.fmi3GetFloat64, fmu.component, refs, 1, values, 2) == fmi3Error
        assert log.last()[2] == "fmi3GetFloat64: nValues = 2, but the 1 variables are scalars (nValues must be 1)"
        fmu.exitInitializationMode()
        assert status_of(fmu.setFloat64, [vr["V0"]], [250.0]) == fmi3Error
        assert log.last()[2] == "fmi3SetFloat64: V0 is a fixed parameter and cannot be set after initialization (reset first)"
        assert status_of(fmu.setFloat64, [vr["T"], vr["n"]], [45_000.0, math.nan]) == fmi3Discard
        assert fmu.getFloat64([vr["T"], vr["n"]]) == [40_982.5, 1.0], "all or none of the values are taken"
        # Model Exchange functions on a Co-Simulation instance; no event mode in Co-Simulation.
        assert status_of(fmu.fmi3SetTime, fmu.component, 1.0) == fmi3Error
        assert status_of(fmu.enterEventMode) == fmi3Error
        assert log.last()[2] == "fmi3EnterEventMode: event mode needs a ModelExchange instance; this one was instantiated for CoSimulation"
        assert status_of(fmu.enterStepMode) == fmi3Error, "already in Step Mode"
        assert raw_do_step(fmu, 0.0, 0.001) == (fmi3OK, False, False, False, 0.001)
        assert raw_do_step(fmu, 0.0, 0.001)[0] == fmi3Error
        assert log.last()[2] == "fmi3DoStep: currentCommunicationPoint = 0 s is not the FMU's time 0.001 s"
        assert raw_do_step(fmu, 0.001, 0.0)[0] == fmi3Error
        assert log.last()[2] == "fmi3DoStep: communicationStepSize = 0 must be a finite number > 0"
        assert fmu.getFloat64([vr["time"]]) == [0.001]
        # A serialized state of the other model is refused with a reason.
        other, _ = fmu3(fmi3_dir / "FtcController.fmu", "controller", log)
        try:
            foreign = other.serializeFMUState(other.getFMUState())
            assert status_of(fmu.deserializeFMUState, foreign) == fmi3Error
            assert "the serialized state belongs to instantiation token" in log.last()[2]
        finally:
            other.freeInstance()
        assert status_of(fmu.deserializeFMUState, b"garbage") == fmi3Error
        assert log.last()[2] == "fmi3DeserializeFMUState: not a serialized ftc-fmu state"
        before = fmu.getFloat64([vr["V"]])
        fmu.terminate()
        assert raw_do_step(fmu, 0.001, 0.001)[0] == fmi3Error
        assert log.last()[2] == "fmi3DoStep: illegal call in state Terminated"
        assert fmu.getFloat64([vr["V"]]) == before, "values stay readable after terminate"
        assert status_of(fmu.terminate) == fmi3Error
        fmu.reset()
        fmu.enterInitializationMode(startTime=0.0)
        assert fmu.getFloat64([vr["V0"], vr["V"]]) == [300.0, 300.0], "reset restores the start values"
    finally:
        fmu.freeInstance()


def test_fmi3_discarded_step_reports_termination(fmi3_dir, log):
    fmu, vr = fmu3(fmi3_dir / "UavPlant.fmu", "plant", log)
    try:
        fmu.enterInitializationMode(startTime=0.0)
        fmu.setFloat64([vr["V0"]], [1.0])  # 1 m/s: the induced drag stops the aircraft within 2 ms
        fmu.setInt32([vr["scenario"]], [0])
        fmu.exitInitializationMode()
        fmu.setFloat64([vr["T"]], [0.0])
        status, event, terminate, early, last = raw_do_step(fmu, 0.0, 0.01)
        assert (status, event, terminate, early) == (fmi3Discard, False, True, False)
        assert last in (0.0, 0.001) and fmu.getFloat64([vr["time"]]) == [last]
        assert log.last()[:2] == (fmi3Discard, "logStatusDiscard") and "airspeed V reached zero" in log.last()[2]
        assert raw_do_step(fmu, last, 0.001)[0] == fmi3Error
        assert log.last()[2] == "fmi3DoStep: illegal call in state StepFailed"
        fmu.terminate()
    finally:
        fmu.freeInstance()


@pytest.mark.parametrize("folder", ["", "fmi3"])
def test_outputs_after_a_discarded_step_are_the_last_successful_values(fmu_dir, folder):
    """As a new user would with another importer: the controller stepped at 0.12 s
    (far beyond the stable step) diverges; every output read after the discard is the
    value of the last communication point, never NaN."""
    plant, controller = Unit(fmu_dir / folder / "UavPlant.fmu", "plant"), Unit(fmu_dir / folder / "FtcController.fmu", "controller")
    outputs = CONTROLS + ESTIMATES
    try:
        initialize(plant, controller)
        t, h = 0.0, 0.12
        while True:
            x = plant.get(["V", "gamma", "chi"])
            controller.set_real(controller.vrs(["V", "gamma", "chi"]), x)
            last_read = controller.get(outputs)
            plant.set_real(plant.vrs(CONTROLS), last_read[:3])
            try:
                controller.step(t, h)
            except FMICallException as e:
                assert e.status in (fmi2Discard, fmi3Discard)
                break
            plant.step(t, h)
            t += h
            assert t < 60.0, "the loop was expected to diverge at a 0.12 s step"
        assert 1.0 < t < 60.0
        after = controller.get(outputs)
        assert all(math.isfinite(v) for v in after), dict(zip(outputs, after))
        assert after == last_read, "the outputs of the last communication point"
        assert controller.last_successful_time() >= t
    finally:
        plant.free()
        controller.free()
