"""The FMUs load without a warning: fmpy's validation, fmutool's checks, the archive
layout and the modelDescription facts other programs rely on (`docs/reference.md`)."""

import math
import pathlib
import subprocess
import sys
import zipfile

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

FMUS = ["UavPlant", "FtcController"]
#: Every archive: (FMI version, path under target/fmu, platform folder of its binary).
ARCHIVES = [(version, f"{folder}{name}.fmu", platform) for version, folder, platform in [("2", "", "linux64"), ("3", "fmi3/", "x86_64-linux")] for name in FMUS]
IDS = [path for _, path, _ in ARCHIVES]


@pytest.mark.parametrize("version,path,platform", ARCHIVES, ids=IDS)
def test_fmpy_validation_finds_no_problem(fmu_dir, version, path, platform):
    assert validate_fmu(str(fmu_dir / path)) == []


@pytest.mark.parametrize("version,path,platform", ARCHIVES, ids=IDS)
def test_fmutool_check_passes(fmu_dir, version, path, platform):
    fmutool = str(pathlib.Path(sys.executable).with_name("fmutool"))
    out = subprocess.run([fmutool, "-input", str(fmu_dir / path), "-check"], capture_output=True, text=True)
    log = out.stdout + out.stderr
    assert out.returncode == 0, log
    assert f"This FMU seems to be compliant with FMI-{version}.0." in log
    assert f"No semantic error against the FMI-{version} standard." in log
    assert "ERROR" not in log and "WARNING" not in log, log


@pytest.mark.parametrize("version,path,platform", ARCHIVES, ids=IDS)
def test_archive_layout(fmu_dir, version, path, platform):
    name = pathlib.Path(path).stem
    with zipfile.ZipFile(fmu_dir / path) as z:
        names = z.namelist()
        # The Linux binary always; fmu/build-platforms adds the other platforms' (test_platforms.py).
        assert f"binaries/{platform}/{name}.so" in names
        assert sorted(n for n in names if not n.startswith("binaries/")) == ["documentation/index.html", "modelDescription.xml"]
        assert all("\\" not in n for n in names)
        html = z.read("documentation/index.html").decode()
    assert f"<h1>{name}</h1>" in html
    assert "Communication step" in html and "m_max" in html
    assert "<code>V</code>" in html or "<code>T</code>" in html
    md = read_model_description(str(fmu_dir / path))
    assert md.fmiVersion == f"{version}.0"
    # Both interfaces, one instantiation token for both versions of a model.
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier == name
    assert md.guid == read_model_description(str(fmu_dir / f"{name}.fmu")).guid


def test_controller_states_and_derivatives(controller_fmu):
    md = read_model_description(str(controller_fmu))
    states = [d.variable.derivative.name for d in md.derivatives]
    assert states == ["x_hat_V", "x_hat_gamma", "x_hat_chi", "sigma_hat_T", "sigma_hat_n", "sigma_hat_mu", "m", "u_n_T", "u_n_n", "u_n_mu", "V_m", "gamma_m", "gamma_m_dot", "chi_m"]
    deps = {d.variable.name: sorted(v.name for v in d.dependencies) for d in md.derivatives}
    assert deps["der(gamma_m)"] == ["gamma_m_dot"] and deps["der(chi_m)"] == ["chi_m", "r_chi"]
    assert len(deps["der(sigma_hat_T)"]) == 20, "the adaptive law depends on every input and state through u"


def variables(fmu):
    return {v.name: v for v in read_model_description(str(fmu)).modelVariables}


def test_plant_interface(plant_fmu):
    md = read_model_description(str(plant_fmu))
    assert md.fmiVersion == "2.0" and md.coSimulation.modelIdentifier == "UavPlant"
    cs = md.coSimulation
    assert cs.canHandleVariableCommunicationStepSize and cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    assert (md.defaultExperiment.startTime, md.defaultExperiment.stopTime, md.defaultExperiment.stepSize) == ("0.0", "60.0", "0.001")
    v = variables(plant_fmu)
    assert [n for n in v if v[n].causality == "input"] == [
        "T", "n", "mu", "sigma_T", "sigma_n", "sigma_mu", "w_V", "w_gamma", "w_chi", "bias_T", "bias_n", "bias_mu", "bias_V", "bias_gamma", "bias_chi",
    ]
    assert [n for n in v if v[n].causality == "output"] == ["V", "gamma", "chi", "V_meas", "gamma_meas", "chi_meas"]
    for name in ["rho", "W", "S", "CD0", "k", "g", "V0", "gamma0", "chi0", "step", "scenario"]:
        assert v[name].causality == "parameter" and v[name].variability == "fixed", name
    assert v["scenario"].type == "Integer" and v["scenario"].start == "1"
    assert [v[s].start for s in ("sigma_T", "sigma_n", "sigma_mu")] == ["1.0"] * 3
    assert [v[s].start for s in ("w_V", "w_gamma", "w_chi")] == ["0.0"] * 3
    # The faults beyond the LOE (issue 18): off at their defaults.
    for a in ("T", "n", "mu"):
        assert (v[f"stuck_{a}"].type, v[f"stuck_{a}"].start, v[f"stuck_{a}"].causality) == ("Boolean", "false", "parameter"), a
        assert (v[f"stuck_{a}_at"].unit, v[f"stuck_{a}_at"].start, v[f"stuck_{a}_at"].min) == ("s", "0.0", "0.0"), a
    assert [v[f"bias_{s}"].start for s in ("T", "n", "mu", "V", "gamma", "chi")] == ["0.0"] * 6
    assert [v[f"bias_{s}"].unit for s in ("T", "mu", "V", "gamma")] == ["N", "rad", "m/s", "rad"]
    assert all(v[n].description for n in v), "every variable is documented"
    assert (v["V"].unit, v["gamma"].unit, v["gamma"].displayUnit, v["T"].unit) == ("m/s", "rad", "deg", "N")
    deg = next(u for u in md.unitDefinitions if u.name == "rad").displayUnits[0]
    assert deg.name == "deg" and math.isclose(deg.factor, 180 / math.pi, rel_tol=1e-15)
    # The plant's outputs are states: no direct dependency on any input; the measurements are
    # the states plus the sensor bias inputs (direct feedthrough).
    deps = {u.variable.name: [d.name for d in u.dependencies] for u in md.outputs}
    assert deps == {"V": [], "gamma": [], "chi": [], "V_meas": ["V", "bias_V"], "gamma_meas": ["gamma", "bias_gamma"], "chi_meas": ["chi", "bias_chi"]}


def test_controller_interface(controller_fmu):
    md = read_model_description(str(controller_fmu))
    v = variables(controller_fmu)
    assert [n for n in v if v[n].causality == "input"] == ["V", "gamma", "chi", "r_V", "r_gamma", "r_chi"]
    assert [n for n in v if v[n].causality == "output"] == [
        "T", "n", "mu", "sigma_hat_T", "sigma_hat_n", "sigma_hat_mu", "V_hat", "gamma_hat", "chi_hat", "m", "V_m", "gamma_m", "chi_m",
        "fault_T", "fault_n", "fault_mu", "r_gov_V", "r_gov_gamma", "r_gov_chi",
    ]
    # The reference governor (`docs/reference.md`): off by default, as in both designs.
    assert (v["governor"].type, v["governor"].start, v["governor"].causality) == ("Boolean", "false", "parameter")
    assert (v["r_gov_V"].unit, v["r_gov_chi"].unit, v["r_gov_chi"].displayUnit) == ("m/s", "rad", "deg")
    # The fault flags (`docs/reference.md`): discrete Boolean outputs.
    for a in ("T", "n", "mu"):
        assert (v[f"fault_{a}"].type, v[f"fault_{a}"].variability) == ("Boolean", "discrete"), a
    gains = ["gamma1", "G", "delta0", "delta1", "zeta", "a_V", "m0", "m_max"]
    gains += [f"{m}_{a}" for m in ("A", "K", "P") for a in ("V", "gamma", "chi")]
    gains += [f"{b}_{a}" for b in ("sigma_min", "sigma_max", "sigma_hat0") for a in ("T", "n", "mu")]
    for name in gains + ["rho", "W", "S", "CD0", "k", "g", "ftc", "step", "scenario"]:
        assert v[name].causality == "parameter", name
    assert v["ftc"].type == "Boolean" and v["ftc"].start == "true"
    assert (v["G"].start, v["P_gamma"].start, v["m0"].start, v["m_max"].start) == ("1000.0", "1800.0", "0.15", "0.0")
    deps = {u.variable.name: sorted(d.name for d in u.dependencies) for u in md.outputs}
    # Direct feedthrough: the control depends on every input and every continuous state; the estimate on
    # the measurement (baseline: x^ = x) or the state x^.
    states = ["x_hat_V", "x_hat_gamma", "x_hat_chi", "sigma_hat_T", "sigma_hat_n", "sigma_hat_mu", "m", "u_n_T", "u_n_n", "u_n_mu"]
    states += ["V_m", "gamma_m", "gamma_m_dot", "chi_m"]
    assert deps["T"] == deps["n"] == deps["mu"] == sorted(["V", "gamma", "chi", "r_V", "r_gamma", "r_chi"] + states)
    assert deps["V_hat"] == sorted(["V", "x_hat_V"])
    assert deps["sigma_hat_T"] == deps["m"] == deps["chi_m"] == []
