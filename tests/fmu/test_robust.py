"""The controller FMU's robust design (`design = 1`): T3 (the paper's scenario at
communication steps 1-20 ms, under an fmpy Gauss-Seidel master and under libcosim) and
T4 (the controller held open loop at trim measurements for 60 s)."""

import math

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2OK, fmi2True

from ftc_cosim import CONTROLS, ESTIMATES, Unit, fly, tracking_errors

from test_closed_loop import assert_same_trajectories
from test_libcosim import CONTROLS as LIBCOSIM_CONTROLS, PLANT_OUTPUTS, Execution

DEG = math.pi / 180
STEPS = [0.001, 0.002, 0.005, 0.01, 0.02]
# Table 1 and the core's default plant.mu_max (src/model/uav.rs).
T_MAX, N_MAX, MU_MAX = 113_868.0, 7.0, 160 * DEG


def final_sigma_errors(rec):
    return np.abs(np.array([rec[f"sigma_hat_{c}"][-1] for c in ("T", "n", "mu")]) - [1.0, 0.6, 0.8])


def test_design_is_an_integer_parameter_documented_in_the_model_description(controller_fmu):
    unit = Unit(controller_fmu, "controller")
    try:
        design = unit.variables["design"]
        assert (design.type, design.causality, design.variability, design.start) == ("Integer", "parameter", "fixed", "0")
        assert (design.min, design.max) == ("0", "1")
        assert "robust" in design.description and "paper" in design.description
    finally:
        unit.free()


@pytest.mark.parametrize("h", STEPS)
def test_t3_gauss_seidel_equals_the_core_and_meets_the_target(fmu_dir, simulate, h):
    rec = fly(h=h, design=1, fmu_dir=fmu_dir)
    assert rec.diverged_at is None
    assert tracking_errors(rec)["chi"] <= 0.2 * DEG, tracking_errors(rec)  # measured 0.0083-0.012 deg
    assert np.all(final_sigma_errors(rec) <= 0.03), final_sigma_errors(rec)
    assert_same_trajectories(rec, simulate("--preset", "robust", "--comm-step", str(h), "--output-interval", str(h)), every=1)


def libcosim_closed_loop(plant_fmu, controller_fmu, step, duration=60.0):
    ex = Execution(step)
    plant, controller = ex.add(plant_fmu, "plant"), ex.add(controller_fmu, "controller")
    ex.initial(controller, design=1)
    ex.connect(plant, controller, PLANT_OUTPUTS)
    ex.connect(controller, plant, LIBCOSIM_CONTROLS)
    ex.observe(plant, PLANT_OUTPUTS)
    ex.observe(controller, ["chi_m", "sigma_hat_T", "sigma_hat_n", "sigma_hat_mu"])
    completed = ex.run(duration)
    count = round(duration / step) + 1
    s = {name: ex.samples(plant, name, count)[1] for name in PLANT_OUTPUTS}
    for name in ["chi_m", "sigma_hat_T", "sigma_hat_n", "sigma_hat_mu"]:
        s[name] = ex.samples(controller, name, count)[1]
    return completed, s


# libcosim steps both units in parallel (Jacobi): it reads the controller's output before
# it sets the new measurement. The robust design then outputs the law at its own
# extrapolation of the measurement to the step's end, which removes the one-step delay
# (RMS e_chi without it: 0.048, 0.095, 0.237, 0.469, 0.920 deg; with it 0.0085-0.0166 deg).
@pytest.mark.parametrize("h", STEPS)
def test_t3_libcosim_meets_the_target(plant_fmu, controller_fmu, h):
    completed, s = libcosim_closed_loop(plant_fmu, controller_fmu, h)
    assert completed
    rms_chi = math.sqrt(np.mean((s["chi"] - s["chi_m"]) ** 2))
    assert rms_chi <= 0.2 * DEG, f"RMS e_chi {rms_chi / DEG:.4f} deg"  # measured 0.0085-0.0166 deg
    final = np.array([s["sigma_hat_T"][-1], s["sigma_hat_n"][-1], s["sigma_hat_mu"][-1]])
    assert np.all(np.abs(final - [1.0, 0.6, 0.8]) <= 0.03), final


def open_loop_at_trim(controller_fmu, design, duration=60.0, h=0.001):
    """The controller alone, its measurement inputs held at trim (V = 300, gamma = chi = 0)
    with the paper's references built in. Returns every doStep status, the outputs after
    each step, and the time the first non-OK status came."""
    unit = Unit(controller_fmu, "controller")
    outputs = unit.vrs(CONTROLS + ESTIMATES)
    try:
        unit.set(design=design, scenario=1, V=300.0, gamma=0.0, chi=0.0)
        unit.fmu.setupExperiment(startTime=0.0)
        unit.fmu.enterInitializationMode()
        unit.fmu.exitInitializationMode()
        samples = []
        for k in range(round(duration / h)):
            try:
                status = unit.fmu.fmi2DoStep(unit.fmu.component, k * h, h, fmi2True)
            except FMICallException as e:
                status = e.status
            if status != fmi2OK:
                return status, k * h, np.array(samples)
            samples.append(unit.fmu.getReal(outputs))
        return fmi2OK, None, np.array(samples)
    finally:
        unit.free()


def test_t4_robust_design_held_open_loop_at_trim_for_60s(controller_fmu):
    status, failed_at, y = open_loop_at_trim(controller_fmu, design=1)
    assert status == fmi2OK and failed_at is None, f"status {status} at {failed_at} s"
    assert len(y) == 60_000 and np.all(np.isfinite(y))
    thrust, load, bank = y[:, 0], y[:, 1], y[:, 2]
    assert np.all((thrust >= 0.0) & (thrust <= T_MAX))
    assert np.all(np.abs(load) <= N_MAX) and np.all(np.abs(bank) <= MU_MAX)
    # The plant does not follow: the command sits at its limits, the estimates in their bounds.
    assert np.isclose(np.abs(bank).max(), MU_MAX)
    sigma_hat = y[:, 3:6]
    assert np.all((sigma_hat >= 0.2) & (sigma_hat <= 1.2))
    assert np.all(y[:, 9] <= 0.3 + 1e-12), "m stays at or below m_max"


def test_t4_the_papers_design_winds_up(controller_fmu):
    """The issue's row: the paper's command filter winds up and the step is discarded."""
    status, failed_at, _ = open_loop_at_trim(controller_fmu, design=0, duration=5.0)
    assert status != fmi2OK and 1.0 < failed_at < 3.0, (status, failed_at)
