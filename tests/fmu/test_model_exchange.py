"""Model Exchange under fmpy: the plant integrated by CVode with the paper's control
(recorded from the core's continuous run) as input equals the core's open-loop
plant, and the FMI 3.0 archive's ME interface does the same."""

import subprocess

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

INTERVAL = 0.01  # the recorded control, held over each interval by fmpy and by the oracle


@pytest.fixture(scope="module")
def paper_control(ftc_cli):
    """T, n, mu of `ftc simulate` (continuous, the paper's scenario) every 10 ms."""
    import json

    out = subprocess.run([str(ftc_cli), "simulate", "--output-interval", str(INTERVAL)], check=True, capture_output=True, text=True)
    result = json.loads(out.stdout)
    assert result["status"] == "completed"
    return result["time"], {name: result["signals"][name] for name in ("T", "n", "mu")}


@pytest.fixture(scope="module")
def open_loop_reference(paper_control, plant_reference):
    """The core's PlantUnit under the same held control, RK4 sub-steps of 10 us
    (the paper's fault jump at 20 s costs one RK4 stage: 2e-8 rad at this step)."""
    time, u = paper_control
    inputs = {name: [[t, v] for t, v in zip(time, values)] for name, values in u.items()}
    document = {"comm_step": INTERVAL, "step": 1e-5, "duration": 60.0, "scenario": 1, "initial": [300.0, 0.0, 0.0], "inputs": inputs}
    return plant_reference(document)


def held(paper_control):
    """The recorded control as an fmpy input table, each sample held up to the next one."""
    time, u = paper_control
    rows = []
    for k, t in enumerate(time):
        if k > 0:
            rows.append((t, u["T"][k - 1], u["n"][k - 1], u["mu"][k - 1]))
        rows.append((t, u["T"][k], u["n"][k], u["mu"][k]))
    return np.array(rows, dtype=[("time", np.float64), ("T", np.float64), ("n", np.float64), ("mu", np.float64)])


@pytest.mark.parametrize("archive", ["UavPlant.fmu", "fmi3/UavPlant.fmu"])
def test_plant_as_model_exchange_under_cvode_equals_the_core(fmu_dir, paper_control, open_loop_reference, archive):
    path = fmu_dir / archive
    md = read_model_description(str(path))
    assert md.modelExchange is not None and [d.variable.name for d in md.derivatives] == ["der(V)", "der(gamma)", "der(chi)"]
    time, u = paper_control
    # Held over each interval: fmpy interpolates an input linearly inside CVode's steps, unless
    # the table repeats a time (an input event), so every sample is held up to the next one.
    table = held(paper_control)
    result = simulate_fmu(
        str(path),
        fmi_type="ModelExchange",
        solver="CVode",
        relative_tolerance=1e-10,
        start_time=0.0,
        stop_time=60.0,
        output_interval=INTERVAL,
        input=table,
        output=["V", "gamma", "chi"],
    )
    expected = open_loop_reference
    # One sample per interval, and one more at each time event (10, 20, 30, 50 s): keep the grid.
    on_grid = np.isin(np.round(result["time"] / INTERVAL), np.arange(len(expected["time"])))
    _, first = np.unique(np.round(result["time"] / INTERVAL), return_index=True)
    samples = result[first]
    assert len(samples) == len(expected["time"]) == 6001 and on_grid.all()
    for name in ["V", "gamma", "chi"]:
        reference = np.array(expected[name])
        worst = np.max(np.abs(samples[name] - reference)) / np.max(np.abs(reference))
        assert worst < 1e-6, f"{name}: {worst:.2e} relative"
    # The paper's flight: the heading follows 30 deg sin(pi t / 18).
    assert np.degrees(np.abs(samples["chi"]).max()) > 25.0


def test_plant_co_simulation_equals_model_exchange_across_the_fault_jumps(plant_fmu, paper_control):
    """Issue 21 part 5: the Co-Simulation sub-steps end on the breakpoints of the faults and
    disturbance, so the jump at 20 s costs no first-order error (it used to leave gamma
    2.4e-6 rad and V 1.4e-4 m/s off the Model Exchange/CVode solution, shrinking tenfold
    with step = 1e-4): CS at 1 ms equals CS at 10 us to round-off, and the CS-ME gap is
    CVode's own, shrinking with its tolerance."""
    table = held(paper_control)
    common = dict(start_time=0.0, stop_time=60.0, output_interval=INTERVAL, input=table, output=["V", "gamma", "chi"])
    cs = {step: simulate_fmu(str(plant_fmu), fmi_type="CoSimulation", start_values={"step": step}, **common) for step in (1e-3, 1e-5)}
    for name, tol in (("V", 1e-9), ("gamma", 1e-12), ("chi", 1e-11)):
        assert np.max(np.abs(cs[1e-3][name] - cs[1e-5][name])) < tol, name
    gaps = {}
    for rtol in (1e-8, 1e-10):
        me = simulate_fmu(str(plant_fmu), fmi_type="ModelExchange", solver="CVode", relative_tolerance=rtol, **common)
        _, first = np.unique(np.round(me["time"] / INTERVAL), return_index=True)  # one row per sample
        gaps[rtol] = {name: np.max(np.abs(cs[1e-3][name] - me[first][name])) for name in ("V", "gamma", "chi")}
    # Measured: V 2.6e-3 -> 3.7e-5 m/s, gamma 1.4e-6 -> 2.4e-8 rad, chi 9.9e-6 -> 1.7e-7 rad.
    assert gaps[1e-10]["gamma"] < 1e-7 and gaps[1e-10]["V"] < 1e-4, gaps
    for name in ("V", "gamma", "chi"):
        assert gaps[1e-10][name] < 0.1 * gaps[1e-8][name], (name, gaps)
