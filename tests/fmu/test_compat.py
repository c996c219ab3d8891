"""The compatibility artifacts of target/fmu/compat (fmu/packager/src/cross_check.rs), laid out as the
FMI cross-check repository wants them (<fmi version>/<type>/<platform>/<tool>/<version>/<Model>/):
fmpy's own cross-check validator accepts each folder, and fmpy's `simulate_fmu` with
`<Model>_in.csv` and `<Model>_ref.opt` reproduces `<Model>_ref.csv` within RelTol."""

import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.cross_check.validate_vendor_repo import validate_test_fmu
from fmpy.util import read_csv, read_ref_opt_file

from ftc_cosim import fly, jacobi

MODELS = ["UavPlant", "FtcController"]


def model_dir(fmu_dir, model):
    (folder,) = (fmu_dir / "compat" / "2.0" / "cs" / "linux64" / "ftc-fmu").glob(f"*/{model}")
    return folder


@pytest.mark.parametrize("model", MODELS)
def test_the_folder_follows_the_cross_check_rules(fmu_dir, model):
    folder = model_dir(fmu_dir, model)
    assert validate_test_fmu(str(folder)) == []  # sizes, modelDescription, _ref.opt, names in the CSVs
    assert sorted(p.name for p in folder.iterdir()) == sorted([f"{model}.fmu", f"{model}_in.csv", f"{model}_ref.csv", f"{model}_ref.opt", "ReadMe.md"])
    description = read_model_description(str(folder / f"{model}.fmu"))
    variables = {v.name: v for v in description.modelVariables}
    header = (folder / f"{model}_ref.csv").read_text().splitlines()[0].split(",")
    assert header[0] == '"time"' and all(h.startswith('"') and h.endswith('"') for h in header)
    names = [h.strip('"') for h in header[1:]]
    assert 1 <= len(names) <= 10 and all(variables[n].causality == "output" for n in names)
    inputs = [h.strip('"') for h in (folder / f"{model}_in.csv").read_text().splitlines()[0].split(",")[1:]]
    assert inputs and all(variables[n].causality == "input" for n in inputs)
    assert all(p.stat().st_size < 1_000_000 for p in folder.iterdir() if p.suffix != ".fmu")
    opts = read_ref_opt_file(str(folder / f"{model}_ref.opt"))
    assert opts == {"StartTime": 0.0, "StopTime": 11.0, "StepSize": 0.001, "RelTol": 1e-4}
    readme = (folder / "ReadMe.md").read_text()
    assert f"`{model}_in.csv`" in readme and "simulate_fmu" in readme


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_reproduces_the_reference(fmu_dir, model):
    folder = model_dir(fmu_dir, model)
    opts = read_ref_opt_file(str(folder / f"{model}_ref.opt"))
    reference = read_csv(str(folder / f"{model}_ref.csv"))
    names = list(reference.dtype.names[1:])
    result = simulate_fmu(
        str(folder / f"{model}.fmu"),
        start_time=opts["StartTime"],
        stop_time=opts["StopTime"],
        output_interval=opts["StepSize"],
        input=read_csv(str(folder / f"{model}_in.csv")),
        output=names,
    )
    k = np.rint((reference["time"] - opts["StartTime"]) / opts["StepSize"]).astype(int)
    np.testing.assert_allclose(result["time"][k], reference["time"], rtol=0, atol=1e-9)
    worst = 0.0
    for name in names:
        scale = np.max(np.abs(reference[name]))
        deviation = np.max(np.abs(result[name][k] - reference[name])) / scale
        assert deviation <= opts["RelTol"], f"{name}: {deviation:.3g} of its magnitude"
        worst = max(worst, deviation)
    print(f"{model}: largest deviation {worst:.3g} of a signal's magnitude")  # measured 0 (bit for bit)


def test_the_references_are_the_closed_loop(fmu_dir):
    """Each unit's reference is its part of the closed loop: the plant's x is what the
    controller measured, the controller's u what the plant received; the loop tracks."""
    plant = read_csv(str(model_dir(fmu_dir, "UavPlant") / "UavPlant_ref.csv"))
    controller_in = read_csv(str(model_dir(fmu_dir, "FtcController") / "FtcController_in.csv"))
    controller = read_csv(str(model_dir(fmu_dir, "FtcController") / "FtcController_ref.csv"))
    plant_in = read_csv(str(model_dir(fmu_dir, "UavPlant") / "UavPlant_in.csv"))
    k = np.rint(plant["time"] / 0.001).astype(int)
    for name in ("V", "gamma", "chi"):
        np.testing.assert_array_equal(plant[name], controller_in[name][k])
    for name in ("T", "n", "mu"):
        np.testing.assert_array_equal(controller[name], plant_in[name][k])
    assert abs(plant["V"] - 300).max() < 0.5 and math.degrees(plant["chi"].max()) > 20  # heading toward 30 deg sin(pi t / 18)
    assert abs(controller["sigma_hat_n"][-1] - 1.0) < 0.01 and controller["sigma_hat_T"].min() < 0.97  # thrust fault from 10 s


def test_the_references_are_what_libcosims_ordering_computes(fmu_dir):
    """The loop behind the tables is the Jacobi loop libcosim runs (tests/fmu/test_libcosim.py
    checks libcosim against this master step for step)."""
    rec = fly(h=0.001, duration=11.0, fmu_dir=fmu_dir, master=jacobi)
    plant = read_csv(str(model_dir(fmu_dir, "UavPlant") / "UavPlant_ref.csv"))
    controller = read_csv(str(model_dir(fmu_dir, "FtcController") / "FtcController_ref.csv"))
    k = np.rint(plant["time"] / 0.001).astype(int)
    for name in ("V", "gamma", "chi"):
        np.testing.assert_allclose(plant[name], rec[name][k], rtol=1e-9, atol=1e-12, err_msg=name)
    for name in ("T", "sigma_hat_T", "m"):
        np.testing.assert_allclose(controller[name], rec[name][k], rtol=1e-9, atol=1e-12, err_msg=name)
