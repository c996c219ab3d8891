"""The plant alone under fmpy.simulate_fmu with a thrust/load/bank input table
equals the core library's plant (PlantUnit) driven the same way."""

import numpy as np
import pytest
from fmpy import simulate_fmu

# Ramps only (no jumps on the communication grid): fmpy and the core both sample
# the table by linear interpolation at t_k and hold the value over the step.
TABLE = [
    (0.0, 40_982.0, 1.0, 0.0),
    (2.0, 40_982.0, 1.0, 0.0),
    (4.0, 60_000.0, 1.8, 0.5),
    (7.0, 30_000.0, 0.9, -0.4),
    (10.0, 45_000.0, 1.2, 0.1),
]


@pytest.mark.parametrize("scenario", [0, 1])
def test_plant_matches_the_core(plant_fmu, plant_reference, scenario):
    # The remaining inputs at their start values (sigma = 1, w = 0), so that every input has a column.
    held = ["sigma_T", "sigma_n", "sigma_mu", "w_V", "w_gamma", "w_chi"]
    rows = [row + (1.0, 1.0, 1.0, 0.0, 0.0, 0.0) for row in TABLE]
    signals = np.array(rows, dtype=[(name, np.float64) for name in ["time", "T", "n", "mu"] + held])
    result = simulate_fmu(
        str(plant_fmu),
        start_time=0.0,
        stop_time=10.0,
        output_interval=0.001,
        input=signals,
        start_values={"scenario": scenario},
        output=["V", "gamma", "chi"],
    )
    inputs = {name: [[row[0], row[i + 1]] for row in TABLE] for i, name in enumerate(["T", "n", "mu"])}
    expected = plant_reference({"comm_step": 0.001, "duration": 10.0, "scenario": scenario, "initial": [300.0, 0.0, 0.0], "inputs": inputs})
    assert len(result) == len(expected["time"]) == 10_001
    np.testing.assert_allclose(result["time"], expected["time"], rtol=0, atol=1e-12)
    for name in ["V", "gamma", "chi"]:
        reference = np.array(expected[name])
        np.testing.assert_allclose(result[name], reference, rtol=1e-9, atol=1e-9 * np.max(np.abs(reference)), err_msg=name)
    # The inputs did something: the aircraft accelerated, climbed and turned.
    assert result["V"].max() > 301.0 and np.abs(result["gamma"]).max() > 0.02 and np.abs(result["chi"]).max() > 0.02


def test_plant_outputs_do_not_depend_on_the_inputs(plant_fmu):
    """No direct feedthrough: after a step, changing u leaves V, gamma, chi alone."""
    from ftc_cosim import Unit

    plant = Unit(plant_fmu, "plant")
    try:
        plant.fmu.setupExperiment(startTime=0.0)
        plant.fmu.enterInitializationMode()
        plant.set(V0=280.0, gamma0=0.05, chi0=-0.3)
        assert plant.get(["V", "gamma", "chi"]) == [280.0, 0.05, -0.3]
        plant.fmu.exitInitializationMode()
        plant.fmu.doStep(0.0, 0.01)
        before = plant.get(["V", "gamma", "chi"])
        plant.set(T=90_000.0, n=3.0, mu=0.7)
        assert plant.get(["V", "gamma", "chi"]) == before
    finally:
        plant.free()
