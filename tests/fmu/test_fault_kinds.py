"""The plant FMU's faults beyond the loss of effectiveness (docs/designs.md, "Faults beyond the loss of effectiveness"):
an actuator locked in place (parameters stuck_T/n/mu and stuck_*_at), an actuator bias
(inputs bias_T/n/mu) and a sensor bias (inputs bias_V/gamma/chi, outputs V_meas gamma_meas
chi_meas). fmpy flies a case of each campaign document of examples/campaigns/ with the two
FMUs under the Gauss-Seidel master (FMI 2.0 and 3.0 Co-Simulation; the master drives the
bias inputs with the scenario's signals at every communication point, as it drives sigma and
w, and connects *_meas to the controller) and equals `ftc simulate --mode sampled` of the
same scenario to 1e-9. Under Model Exchange the lock-in-place is a time event."""

import copy
import json
import math

import numpy as np
import pytest
from fmpy import simulate_fmu

from ftc_cosim import CONTROLS, PLANT_OUTPUTS, ROOT, Unit, grid, initialize

H = 0.01
DURATION = 30.0
ACTUATOR_BIAS = ["bias_T", "bias_n", "bias_mu"]
SENSOR_BIAS = ["bias_V", "bias_gamma", "bias_chi"]
MEASURED = ["V_meas", "gamma_meas", "chi_meas"]
ZERO = {"constant": 0.0}

#: One case of each campaign document: the values its variations take here (within their ranges).
CASES = {
    "stuck": ("actuator-stuck-n.json", {"/actuator_faults/n/stuck_at": 12.3456}),
    "actuator-bias": (
        "actuator-bias.json",
        {"/actuator_faults/T/bias/points/2/1": 20000, "/actuator_faults/n/bias/points/2/1": -0.5, "/actuator_faults/mu/bias/points/2/1": 0.1745},
    ),
    "sensor-bias": (
        "sensor-bias.json",
        {"/sensor_faults/V/bias/points/2/1": 5, "/sensor_faults/gamma/bias/points/2/1": 0.008727, "/sensor_faults/chi/bias/points/2/1": -0.017453},
    ),
}


def set_pointer(document, pointer, value):
    *parents, last = [int(p) if p.isdigit() else p for p in pointer.lstrip("/").split("/")]
    node = document
    for p in parents:
        node = node[p]
    node[last] = value


def signal_at(signal, t):
    """A `constant` or `points` signal at t, as src/documents/signal.rs evaluates it (at a
    repeated time the first point holds)."""
    if signal is None:
        return 0.0
    if "constant" in signal:
        return float(signal["constant"])
    points = signal["points"]
    i = next((i for i, p in enumerate(points) if p[0] >= t), len(points))
    if i == 0:
        return float(points[0][1])
    if i == len(points):
        return float(points[-1][1])
    (t0, v0), (t1, v1) = points[i - 1], points[i]
    return float(v1) if t1 == t else v0 + (v1 - v0) * (t - t0) / (t1 - t0)


def case_scenario(name, built_in):
    """The campaign's scenario with the case's values; the sampled mode at H. `built_in`:
    with the paper's Section 4 LOE faults and disturbance (the plant FMU's scenario = 1),
    else with no disturbance and the campaign's faults (constant 1: scenario = 0)."""
    document, values = CASES[name]
    campaign = json.loads((ROOT / "examples" / "campaigns" / document).read_text())
    scenario = copy.deepcopy(campaign["scenario"])
    for pointer, value in values.items():
        set_pointer(scenario, pointer, value)
    if built_in:
        del scenario["faults"]  # the robust preset's: the paper's
    else:
        scenario["disturbance"] = {"V": ZERO, "gamma": ZERO, "chi": ZERO}
    scenario.update(mode="sampled", duration=DURATION, comm_step=H, output_interval=H)
    return scenario


def core(simulate, tmp_path, scenario):
    path = tmp_path / "scenario.json"
    path.write_text(json.dumps(scenario))
    result = simulate("--scenario", str(path))
    assert result["status"] == "completed", result.get("divergence")
    return result


def fly_fmus(fmu_dir, folder, scenario, built_in, extra=()):
    """The two FMUs under the Gauss-Seidel master of ftc_cosim, the scenario's new faults
    set on the plant (without `built_in`, also its LOE faults on the sigma inputs, held at
    their value inside each step: exact for steps on the grid, as in the documents here) and
    `gains.governor` on the controller; the plant's true state, the control, the
    measurement and the controller's outputs `extra` at every communication point."""
    plant = Unit(fmu_dir / f"{folder}UavPlant.fmu", "plant")
    controller = Unit(fmu_dir / f"{folder}FtcController.fmu", "controller")
    actuators = scenario.get("actuator_faults", {})
    sensors = scenario.get("sensor_faults", {})
    plant.set(scenario=int(built_in), saturate=True)
    for axis in ["T", "n", "mu"]:
        stuck = actuators.get(axis, {}).get("stuck_at")
        if stuck is not None:
            plant.set(**{f"stuck_{axis}": True, f"stuck_{axis}_at": stuck})
    controller.set(design=1, scenario=1, governor=scenario.get("gains", {}).get("governor", False))
    faults = [None if built_in else scenario["faults"][a] for a in ["T", "n", "mu"]]
    initialize(plant, controller)
    vrs = {
        "b": plant.vrs(ACTUATOR_BIAS), "s": plant.vrs(SENSOR_BIAS), "meas": plant.vrs(MEASURED), "x": plant.vrs(PLANT_OUTPUTS),
        "u": plant.vrs(CONTROLS), "c_x": controller.vrs(PLANT_OUTPUTS), "c_u": controller.vrs(CONTROLS),
        "sigma": plant.vrs(["sigma_T", "sigma_n", "sigma_mu"]), "extra": controller.vrs(list(extra)),
    }
    points = grid(scenario["duration"], H)
    rows = []
    try:
        for k, t in enumerate(points):
            if not built_in and k + 1 < len(points):
                middle = 0.5 * (t + points[k + 1])
                plant.set_real(vrs["sigma"], [signal_at(f, middle) for f in faults])
            plant.set_real(vrs["b"], [signal_at(actuators.get(a, {}).get("bias"), t) for a in ["T", "n", "mu"]])
            plant.set_real(vrs["s"], [signal_at(sensors.get(a, {}).get("bias"), t) for a in PLANT_OUTPUTS])
            controller.set_real(vrs["c_x"], plant.get_real(vrs["meas"]))
            u = controller.get_real(vrs["c_u"])
            plant.set_real(vrs["u"], u)
            rows.append(plant.get_real(vrs["x"]) + u + plant.get_real(vrs["meas"]) + controller.get_real(vrs["extra"]))
            if k + 1 == len(points):
                break
            controller.step(t, points[k + 1] - t)
            plant.step(t, points[k + 1] - t)
    finally:
        plant.free()
        controller.free()
    return np.array(points), np.array(rows)


def assert_equals_core(result, time, rows):
    np.testing.assert_array_equal(time, result["time"])
    for i, name in enumerate(PLANT_OUTPUTS + CONTROLS):
        np.testing.assert_allclose(rows[:, i], result["signals"][name], rtol=1e-9, atol=1e-9, err_msg=name)


@pytest.mark.parametrize("folder", ["", "fmi3/"], ids=["fmi2", "fmi3"])
@pytest.mark.parametrize("case", CASES)
def test_a_campaign_case_through_the_fmus_equals_the_core(fmu_dir, simulate, tmp_path, case, folder):
    scenario = case_scenario(case, built_in=False)
    result = core(simulate, tmp_path, scenario)
    time, rows = fly_fmus(fmu_dir, folder, scenario, built_in=False)
    assert_equals_core(result, time, rows)
    # What the controller measured: the state plus the sensor bias (none but in the sensor case).
    bias = np.array([[signal_at(scenario.get("sensor_faults", {}).get(a, {}).get("bias"), t) for a in PLANT_OUTPUTS] for t in time])
    np.testing.assert_array_equal(rows[:, 6:9], rows[:, 0:3] + bias)
    # The fault is felt: the run leaves the healthy one.
    healthy = {k: v for k, v in scenario.items() if k not in ("actuator_faults", "sensor_faults")}
    reference = core(simulate, tmp_path, healthy)
    departs = max(np.abs(np.array(result["signals"][n]) - reference["signals"][n]).max() for n in ["gamma", "chi"])
    assert departs > 1e-3, f"{case}: the faulty run stays within {departs} rad of the healthy one"
    before = int(12.0 / H)
    for n in PLANT_OUTPUTS:
        np.testing.assert_array_equal(result["signals"][n][:before], reference["signals"][n][:before], err_msg=f"{n} before the onset")


def test_a_stuck_load_factor_on_the_papers_faults_equals_the_core(fmu_dir, simulate, tmp_path):
    """With the plant's built-in Section 4 profiles: the lock-in-place composes with the LOE
    (sigma_n = 0.6 after 20 s acts on the frozen command) and the disturbance."""
    scenario = case_scenario("stuck", built_in=True)
    time, rows = fly_fmus(fmu_dir, "", scenario, built_in=True)
    assert_equals_core(core(simulate, tmp_path, scenario), time, rows)


def model_exchange(fmu_dir, stuck, n_after):
    """The plant alone under fmpy's Model Exchange (Euler, 1 ms), the command held at trim
    but n stepped to `n_after` at 8 s, bias_V = 2 m/s; with n stuck from 5 s or not."""
    trim_t = 40982.5
    rows = [(0.0, trim_t, 1.0, 0.0, 2.0), (8.0, trim_t, 1.0, 0.0, 2.0), (8.0, trim_t, n_after, 0.0, 2.0), (12.0, trim_t, n_after, 0.0, 2.0)]
    table = np.array(rows, dtype=[("time", float), ("T", float), ("n", float), ("mu", float), ("bias_V", float)])
    return simulate_fmu(
        str(fmu_dir / "UavPlant.fmu"),
        fmi_type="ModelExchange",
        solver="Euler",
        step_size=1e-3,
        stop_time=12.0,
        output_interval=1e-2,
        start_values={"scenario": 0, "stuck_n": stuck, "stuck_n_at": 5.0},
        input=table,
        output=["V", "gamma", "chi", "V_meas"],
    )


def test_model_exchange_freezes_at_the_stuck_time_event(fmu_dir):
    free = model_exchange(fmu_dir, stuck=False, n_after=2.0)
    stuck = model_exchange(fmu_dir, stuck=True, n_after=2.0)
    level = model_exchange(fmu_dir, stuck=False, n_after=1.0)
    # Unstuck, the pull-up at 8 s climbs; stuck from 5 s, n stays at 1 and the run is the level one.
    assert math.degrees(free["gamma"][-1] - level["gamma"][-1]) > 5.0
    # (The time event adds output rows at 5 s: compared on the level run's times.)
    np.testing.assert_allclose(np.interp(level["time"], stuck["time"], stuck["gamma"]), level["gamma"], rtol=0, atol=1e-9)
    np.testing.assert_array_equal(stuck["V_meas"], stuck["V"] + 2.0)
