"""The controller FMU's reference governor (Boolean parameter `governor`, outputs r_gov_V
r_gov_gamma r_gov_chi; docs/designs.md, "The reference governor"): fmpy flies the T2 document's severe
combined case (examples/campaigns/t2-severe-combined.json: thrust, load factor and bank each
down to 0.5, at 10, 20 and 30 s) with the governor on through the two FMUs (FMI 2.0 and 3.0
Co-Simulation) and equals `ftc simulate --mode sampled` of the same scenario to 1e-9, the
governed commands included; as Model Exchange under the test's own RK4 master it equals the
core's continuous run."""

import copy
import json
import math
import subprocess
from ctypes import POINTER, c_double

import numpy as np
import pytest

from ftc_cosim import CONTROLS, PLANT_OUTPUTS, ROOT
from test_fault_kinds import H, ZERO, assert_equals_core, core, fly_fmus, signal_at

GOVERNED = ["r_gov_V", "r_gov_gamma", "r_gov_chi"]
FLAGS = ["fault_T", "fault_n", "fault_mu"]


def t2_scenario(governor):
    campaign = json.loads((ROOT / "examples" / "campaigns" / "t2-severe-combined.json").read_text())
    scenario = copy.deepcopy(campaign["scenario"])
    # The plant FMU's disturbance is built in only with the paper's faults (scenario = 1): none here.
    scenario["disturbance"] = {"V": ZERO, "gamma": ZERO, "chi": ZERO}
    scenario["gains"] = {"governor": governor}
    scenario.update(mode="sampled", duration=40.0, comm_step=H, output_interval=H)
    return scenario


@pytest.mark.parametrize("folder", ["", "fmi3/"], ids=["fmi2", "fmi3"])
def test_the_governed_t2_case_through_the_fmus_equals_the_core(fmu_dir, simulate, tmp_path, folder):
    scenario = t2_scenario(governor=True)
    result = core(simulate, tmp_path, scenario)
    time, rows = fly_fmus(fmu_dir, folder, scenario, built_in=False, extra=GOVERNED)
    assert_equals_core(result, time, rows)
    for i, name in enumerate(GOVERNED):
        np.testing.assert_allclose(rows[:, 9 + i], result["signals"][name], rtol=1e-9, atol=1e-9, err_msg=name)
    # The governor acts: after the faults it asks for less heading than the mission.
    gap = np.abs(np.array(result["signals"]["r_gov_chi"]) - result["signals"]["r_chi"])
    assert math.degrees(gap.max()) > 1.0, math.degrees(gap.max())
    assert gap[: int(10.0 / H)].max() == 0.0, "the mission is feasible before the first fault"


def test_governor_off_passes_the_mission_through(fmu_dir, simulate, tmp_path):
    scenario = t2_scenario(governor=False)
    time, rows = fly_fmus(fmu_dir, "", scenario, built_in=False, extra=GOVERNED)
    result = core(simulate, tmp_path, scenario)
    assert_equals_core(result, time, rows)
    for i, name in enumerate(["r_V", "r_gamma", "r_chi"]):
        np.testing.assert_array_equal(rows[:, 9 + i], result["signals"][name], err_msg=name)


class ModelExchange:
    """One FMI 2.0 Model Exchange instance (fmpy's FMU2Model) with its continuous states
    and value references by name."""

    def __init__(self, fmu, name, **parameters):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Model

        md = read_model_description(str(fmu))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        types = {v.name: v.type for v in md.modelVariables}
        self.fmu = FMU2Model(guid=md.guid, unzipDirectory=extract(str(fmu)), modelIdentifier=md.modelExchange.modelIdentifier, instanceName=name)
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        for key, value in parameters.items():
            setter = {"Integer": self.fmu.setInteger, "Boolean": self.fmu.setBoolean, "Real": self.fmu.setReal}[types[key]]
            setter([self.vr[key]], [value])
        self.nx = md.numberOfContinuousStates
        self.x, self.dx = np.zeros(self.nx), np.zeros(self.nx)

    def vrs(self, names):
        return [self.vr[n] for n in names]

    def states(self):
        self.fmu.getContinuousStates(self.x.ctypes.data_as(POINTER(c_double)), self.nx)
        return self.x.copy()

    def derivatives(self, t, x):
        self.fmu.setTime(t)
        self.x[:] = x
        self.fmu.setContinuousStates(self.x.ctypes.data_as(POINTER(c_double)), self.nx)

    def read_derivatives(self):
        self.fmu.getDerivatives(self.dx.ctypes.data_as(POINTER(c_double)), self.nx)
        return self.dx.copy()

    def events(self):
        """The event iteration; answers the next time event (or None)."""
        needed, *_, defined, next_time = self.fmu.newDiscreteStates()
        while needed:
            needed, *_, defined, next_time = self.fmu.newDiscreteStates()
        return next_time if defined else None


def test_the_governed_t2_case_as_model_exchange_equals_the_core_continuous(fmu_dir, ftc_cli, tmp_path):
    """Both units as FMI 2.0 Model Exchange under the test's own fixed-step master: classic
    RK4 at the core's 1 ms on the joint state (plant and controller), the controller's
    inputs set from the plant at every stage, the sigma inputs at each stage's time, and a
    step event (fmi2CompletedIntegratorStep) or time event handled at the step's end, as the
    core's continuous engine evaluates the flags and the governor. With the core's grid and
    stage times to the last bit it equals `ftc simulate` (continuous, RK4 at 1 ms) of the
    same scenario bit for bit: state, control, estimates, reference, governed commands and
    flags, every 10 ms. (With stage times k h instead, the step to sigma_mu = 0.5 at 30 s
    falls on the other side of the k4 stage and the runs part by 3e-4 of mu's scale.)"""
    scenario = t2_scenario(governor=True)
    scenario.update(mode="continuous", step=1e-3, output_interval=0.01)
    path = tmp_path / "scenario.json"
    path.write_text(json.dumps(scenario))
    out = subprocess.run([str(ftc_cli), "simulate", "--scenario", str(path)], check=True, capture_output=True, text=True)
    result = json.loads(out.stdout)
    assert result["status"] == "completed"

    plant = ModelExchange(fmu_dir / "UavPlant.fmu", "plant", scenario=0, saturate=True)
    controller = ModelExchange(fmu_dir / "FtcController.fmu", "controller", design=1, scenario=1, governor=True)
    faults = [scenario["faults"][a] for a in CONTROLS]
    p_x, p_u, p_sigma = plant.vrs(PLANT_OUTPUTS), plant.vrs(CONTROLS), plant.vrs(["sigma_T", "sigma_n", "sigma_mu"])
    c_x, c_u = controller.vrs(PLANT_OUTPUTS), controller.vrs(CONTROLS)
    recorded = ["sigma_hat_T", "sigma_hat_n", "sigma_hat_mu", "V_m", "gamma_m", "chi_m", *GOVERNED]
    c_rec, c_flags = controller.vrs(recorded), controller.vrs(FLAGS)

    def connect(t):
        """The loop at time t with the states set: plant outputs in, control out."""
        plant.fmu.setReal(p_sigma, [signal_at(f, t) for f in faults])
        x = plant.fmu.getReal(p_x)
        controller.fmu.setReal(c_x, x)
        u = controller.fmu.getReal(c_u)
        plant.fmu.setReal(p_u, u)
        return x, u

    def rhs(t, z):
        plant.derivatives(t, z[: plant.nx])
        controller.derivatives(t, z[plant.nx :])
        connect(t)
        return np.concatenate([plant.read_derivatives(), controller.read_derivatives()])

    for unit in (plant, controller):
        unit.fmu.enterInitializationMode()
    connect(0.0)
    for unit in (plant, controller):
        unit.fmu.exitInitializationMode()
    next_event = [unit.events() for unit in (plant, controller)]
    for unit in (plant, controller):
        unit.fmu.enterContinuousTimeMode()
    z = np.concatenate([plant.states(), controller.states()])

    # The core's grid and stage times (src/simulation/engine.rs, rk4.rs), to the last bit:
    # t_k = k base, h = t_{k+1} - t_k, stages at t + h/2 and t + h.
    base, steps, every = 1e-3, round(scenario["duration"] / 1e-3), 10
    rows, events = [], 0
    try:
        for k in range(steps + 1):
            t = k * base
            if k > 0:
                # At the step's end: the loop evaluated there, then the units' events.
                rhs(t, z)
                wanted = [unit.fmu.completedIntegratorStep()[0] for unit in (plant, controller)]
                timed = [e is not None and e <= t + 1e-9 for e in next_event]
                for i, unit in enumerate((plant, controller)):
                    if wanted[i] or timed[i]:
                        events += 1
                        unit.fmu.enterEventMode()
                        next_event[i] = unit.events()
                        unit.fmu.enterContinuousTimeMode()
                z = np.concatenate([plant.states(), controller.states()])
            if k % every == 0:
                plant.derivatives(t, z[: plant.nx])
                controller.derivatives(t, z[plant.nx :])
                x, u = connect(t)
                flags = [float(f) for f in controller.fmu.getBoolean(c_flags)]
                rows.append(list(x) + list(u) + list(controller.fmu.getReal(c_rec)) + flags)
            if k == steps:
                break
            h = (k + 1) * base - t
            k1 = rhs(t, z)
            k2 = rhs(t + 0.5 * h, z + k1 * (0.5 * h))
            k3 = rhs(t + 0.5 * h, z + k2 * (0.5 * h))
            k4 = rhs(t + h, z + k3 * h)
            z = z + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0)
    finally:
        for unit in (plant, controller):
            unit.fmu.terminate()
            unit.fmu.freeInstance()
    rows = np.array(rows)
    names = PLANT_OUTPUTS + CONTROLS + recorded + FLAGS
    assert len(rows) == len(result["time"]) and events > 0
    for i, name in enumerate(names):
        np.testing.assert_array_equal(rows[:, i], result["signals"][name], err_msg=name)
    # The three faults are flagged, and the governor acts: degrees of heading given up.
    assert all(rows[:, names.index(f)].max() == 1.0 for f in FLAGS)
    gap = np.abs(rows[:, names.index("r_gov_chi")] - np.array(result["signals"]["r_chi"]))
    assert math.degrees(gap.max()) > 1.0
