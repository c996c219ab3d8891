"""The controller FMU's fault flags (Boolean outputs fault_T fault_n fault_mu, docs/designs.md, "Fault
detection and isolation"): under Co-Simulation they rise at the communication point the
core's sampled engine raises them for the paper's abrupt faults; under Model Exchange they
change at the step events fmi2CompletedIntegratorStep asks for, within a step of the core's."""

import numpy as np
import pytest
from fmpy import simulate_fmu

from ftc_cosim import PLANT_OUTPUTS, Unit, grid, initialize

FLAGS = ["fault_T", "fault_n", "fault_mu"]
H = 0.01


def rise_times(time, flags):
    """Per flag, the times at which it goes from 0 to 1 and from 1 to 0."""
    out = {}
    for name, values in flags.items():
        v = np.asarray(values, dtype=float)
        up = np.flatnonzero((v[1:] > 0.5) & (v[:-1] < 0.5)) + 1
        down = np.flatnonzero((v[1:] < 0.5) & (v[:-1] > 0.5)) + 1
        out[name] = (list(np.asarray(time)[up]), list(np.asarray(time)[down]))
    return out


@pytest.fixture(scope="module")
def core_sampled(simulate):
    """The robust preset (the paper's faults: the thrust ramp, sigma_n and sigma_mu steps at
    20 s) in the core's sampled engine at the same communication step."""
    result = simulate("--preset", "robust", "--comm-step", str(H), "--output-interval", str(H))
    assert result["status"] == "completed"
    return result


@pytest.mark.parametrize("archive", ["UavPlant.fmu", "fmi3/UavPlant.fmu"])
def test_flags_rise_at_the_cores_communication_points(fmu_dir, core_sampled, archive):
    folder = "fmi3/" if archive.startswith("fmi3") else ""
    plant = Unit(fmu_dir / archive, "plant")
    controller = Unit(fmu_dir / f"{folder}FtcController.fmu", "controller")
    plant.set(saturate=True)
    controller.set(design=1)
    initialize(plant, controller)
    flag_vrs = controller.vrs(FLAGS)
    x_vrs, u_vrs = plant.vrs(PLANT_OUTPUTS), plant.vrs(["T", "n", "mu"])
    points = grid(60.0, H)
    flags = {name: [] for name in FLAGS}
    for k, t in enumerate(points):
        controller.set_real(controller.vrs(PLANT_OUTPUTS), plant.get_real(x_vrs))
        plant.set_real(u_vrs, controller.get(["T", "n", "mu"]))
        for name, value in zip(FLAGS, controller.fmu.getBoolean(flag_vrs)):
            flags[name].append(bool(value))
        if k + 1 == len(points):
            break
        controller.step(t, points[k + 1] - t)
        plant.step(t, points[k + 1] - t)
    for unit in (controller, plant):
        unit.fmu.terminate()
        unit.free()
    fmu = rise_times(points, flags)
    core = rise_times(core_sampled["time"], {name: core_sampled["signals"][name] for name in FLAGS})
    assert fmu == core, f"FMU {fmu} vs core {core}"
    # The abrupt steps at 20 s are flagged within 0.5 s, on the right actuators only.
    (n_up, _), (mu_up, _) = fmu["fault_n"], fmu["fault_mu"]
    assert len(n_up) == 1 and 20.0 < n_up[0] <= 20.5, fmu
    assert len(mu_up) <= 1 and all(20.0 < t <= 22.0 for t in mu_up), fmu
    assert not any(flags["fault_n"][: int(20.0 / H) + 1]), "fault_n before the fault"


@pytest.fixture(scope="module")
def core_continuous(ftc_cli):
    """The robust preset in the core's continuous engine, every 1 ms: the measurement the
    Model Exchange controller replays, and the flags it should raise."""
    import json
    import subprocess

    out = subprocess.run([str(ftc_cli), "simulate", "--preset", "robust"], check=True, capture_output=True, text=True)
    result = json.loads(out.stdout)
    assert result["status"] == "completed"
    return result


def test_model_exchange_flags_change_at_step_events(fmu_dir, core_continuous):
    s = core_continuous["signals"]
    time = np.array(core_continuous["time"])
    table = np.array(list(zip(time, s["V"], s["gamma"], s["chi"])), dtype=[("time", float), ("V", float), ("gamma", float), ("chi", float)])
    result = simulate_fmu(
        str(fmu_dir / "FtcController.fmu"),
        fmi_type="ModelExchange",
        solver="Euler",
        step_size=1e-3,
        start_time=0.0,
        stop_time=60.0,
        output_interval=1e-3,
        start_values={"design": 1},
        input=table,
        output=FLAGS + ["sigma_hat_n"],
    )
    fmu = rise_times(result["time"], {name: result[name] for name in FLAGS})
    core = rise_times(time, {name: s[name] for name in FLAGS})
    # sigma_mu = 0.8 is a loss of exactly the threshold 0.2: whether fault_mu rises turns on
    # the last digits of sigma^_mu, which the replay does not keep; T and n are clear of it.
    for name in ["fault_T", "fault_n"]:
        for fmu_times, core_times in zip(fmu[name], core[name]):
            assert len(fmu_times) == len(core_times), f"{name}: FMU {fmu[name]} vs core {core[name]}"
            # Replayed open loop through Euler at the core's 1 ms: within 20 ms of the core's.
            assert np.all(np.abs(np.array(fmu_times) - np.array(core_times)) <= 0.02), f"{name}: FMU {fmu[name]} vs core {core[name]}"
    (n_up, _), (t_up, t_down) = fmu["fault_n"], fmu["fault_T"]
    assert len(n_up) == 1 and 20.0 < n_up[0] <= 20.5, fmu
    # The thrust ramp's loss crosses 0.2 at 16.7 s and falls back below 0.12 before 50 s.
    assert len(t_up) == 1 and 16.7 < t_up[0] < 18.0 and len(t_down) == 1 and 40.0 < t_down[0] < 50.5, fmu
    # A flag is a discrete output: it holds between events, as the estimate moves continuously.
    assert set(np.unique(result["fault_n"])) <= {0, 1}
