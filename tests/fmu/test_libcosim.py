"""A second, independent importer: libcosim (Open Simulation Platform) through
libcosimpy loads, initializes and steps both FMUs, open loop and connected.

libcosim's fixed-step algorithm steps every unit in parallel and reads outputs right
after each step (Jacobi type): the controller's step sees the current measurement,
but the control the plant holds over a step was computed one step earlier."""

import math

import numpy as np
import pytest
from libcosimpy.CosimConstants import success
from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

from ftc_cosim import CONTROLS, PLANT_OUTPUTS, fly, jacobi

DEG = math.pi / 180
NS = 1_000_000_000

log_output_level(CosimLogLevel.ERROR)


class Execution:
    """A libcosim execution with a fixed step, slaves and a time-series observer
    (`execution`: one loaded from a system structure instead of an empty one)."""

    def __init__(self, step, execution=None):
        self.steps_per_second = round(1 / step)
        self.execution = execution or CosimExecution.from_step_size(step_size=round(step * NS))
        self.observer = CosimObserver.create_time_series(buffer_size=200_000)
        self.execution.add_observer(self.observer)
        self.vr = {}

    def add(self, fmu, name):
        return self._variables(self.execution.add_local_slave(CosimLocalSlave(fmu_path=str(fmu), instance_name=name)))

    def slave(self, name):
        """A slave the system structure brought, by instance name."""
        return self._variables(self.execution.slave_index_from_instance_name(name))

    def _variables(self, index):
        self.vr[index] = {v.name.decode(): v.reference for v in self.execution.slave_variables(index)}
        return index

    def initial(self, slave, **values):
        for name, value in values.items():
            if isinstance(value, bool):
                self.execution.boolean_initial_value(slave, self.vr[slave][name], value)
            elif isinstance(value, int):
                self.execution.integer_initial_value(slave, self.vr[slave][name], value)
            else:
                self.execution.real_initial_value(slave, self.vr[slave][name], value)

    def connect(self, source, target, names):
        for name in names:
            assert self.execution.connect_real_variables(source, self.vr[source][name], target, self.vr[target][name]) == success

    def observe(self, slave, names):
        for name in names:
            self.observer.start_time_series(slave, self.vr[slave][name], CosimVariableType.REAL)

    def run(self, duration):
        return self.execution.simulate_until(target_time=round(duration * NS))

    def samples(self, slave, name, count):
        time, _, values = self.observer.time_series_real_samples(slave, self.vr[slave][name], from_step=0, sample_count=count)
        return np.array(time) / NS, np.array(values)


def test_plant_open_loop_matches_the_core(plant_fmu, plant_reference):
    """Constant inputs set as initial values; the plant's faults built in (scenario 1)."""
    ex = Execution(0.001)
    plant = ex.add(plant_fmu, "plant")
    u = {"T": 52_000.0, "n": 1.3, "mu": 0.2}
    ex.initial(plant, scenario=1, V0=290.0, **u)
    ex.observe(plant, PLANT_OUTPUTS)
    assert ex.run(25.0)
    expected = plant_reference(
        {"comm_step": 0.001, "duration": 25.0, "scenario": 1, "initial": [290.0, 0.0, 0.0], "inputs": {k: [[0.0, v]] for k, v in u.items()}}
    )
    for name in PLANT_OUTPUTS:
        time, values = ex.samples(plant, name, 25_001)
        # libcosim samples t = 0 .. 24.999 s here.
        k = np.rint(time * 1000).astype(int)
        assert len(k) > 24_000 and k[0] <= 1
        reference = np.array(expected[name])[k]
        np.testing.assert_allclose(values, reference, rtol=1e-12, atol=1e-12 * np.max(np.abs(reference)), err_msg=name)
    _, chi = ex.samples(plant, "chi", 25_001)
    assert chi[-1] > 0.15, "the bank angle turned the aircraft (0.18 rad after 25 s)"


def closed_loop(plant_fmu, controller_fmu, step, m_max, duration=60.0):
    ex = Execution(step)
    plant, controller = ex.add(plant_fmu, "plant"), ex.add(controller_fmu, "controller")
    ex.initial(controller, m_max=m_max)
    ex.connect(plant, controller, PLANT_OUTPUTS)
    ex.connect(controller, plant, CONTROLS)
    ex.observe(plant, PLANT_OUTPUTS)
    ex.observe(controller, ["chi_m", "sigma_hat_T", "sigma_hat_n", "sigma_hat_mu", "m"])
    completed = ex.run(duration)
    count = round(duration / step) + 1
    series = {name: ex.samples(plant, name, count)[1] for name in PLANT_OUTPUTS}
    time, series["chi_m"] = ex.samples(controller, "chi_m", count)
    for name in ["sigma_hat_T", "sigma_hat_n", "sigma_hat_mu", "m"]:
        series[name] = ex.samples(controller, name, count)[1]
    return completed, time, series


@pytest.mark.parametrize("m_max", [0.0, 0.3], ids=["unbounded m (paper)", "m_max 0.3"])
def test_closed_loop_tracks_at_1ms(plant_fmu, controller_fmu, fmu_dir, m_max):
    completed, time, s = closed_loop(plant_fmu, controller_fmu, 0.001, m_max)
    assert completed and math.isclose(time[-1], 60.0 - 0.001, abs_tol=1e-9)
    rms_chi = math.sqrt(np.mean((s["chi"] - s["chi_m"]) ** 2))
    assert rms_chi < 0.5 * DEG, f"RMS e_chi {rms_chi / DEG:.3f} deg"  # measured 0.130 deg
    final = np.array([s["sigma_hat_T"][-1], s["sigma_hat_n"][-1], s["sigma_hat_mu"][-1]])
    assert np.all(np.abs(final - [1.0, 0.6, 0.8]) < 0.03), final
    assert s["m"].max() < 0.3, "at 1 ms the sliding gain never reaches the bound"
    # libcosim is our Jacobi master, step for step (its samples: t = 0 .. 59.999 s).
    rec = fly(h=0.001, m_max=m_max, fmu_dir=fmu_dir, master=jacobi)
    np.testing.assert_allclose(s["chi"], rec["chi"][:-1], rtol=0, atol=1e-9)
    np.testing.assert_allclose(s["sigma_hat_n"], rec["sigma_hat_n"][:-1], rtol=0, atol=1e-9)


@pytest.mark.parametrize("m_max, flies", [(0.0, False), (0.3, True)], ids=["unbounded m (paper)", "m_max 0.3"])
def test_closed_loop_at_2ms(plant_fmu, controller_fmu, m_max, flies):
    """At 2 ms the paper's unbounded sliding gain diverges (at 28.6 s); bounded, the loop flies."""
    completed, time, s = closed_loop(plant_fmu, controller_fmu, 0.002, m_max)
    assert completed == flies
    if flies:
        rms_chi = math.sqrt(np.mean((s["chi"] - s["chi_m"]) ** 2))
        assert 0.2 * DEG < rms_chi < 0.5 * DEG  # measured 0.35 deg
        assert abs(s["sigma_hat_n"][-1] - 0.6) < 0.03
    else:
        assert 28.0 < time[-1] < 29.0, time[-1]
