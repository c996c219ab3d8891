"""The benchmark suite through the FMI interface (`ftc-score` of the Python package): our FtcController
scores as the core's `ftc benchmark` does, and a controller FMU that is not ours (a
fixed-gain PI controller built here from tests/fmu/pi_controller/pi_controller.c with gcc
against fmpy's FMI 2.0 headers) gets a complete, sensible report."""

import json
import math
import os
import pathlib
import subprocess
import zipfile

import fmpy
from fmpy.validation import validate_fmu
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
#: The package's console command: $FTC_SCORE (tests/run-all sets it), else that of the venv
#: python/install-wheel makes (built here when missing).
SCORE = pathlib.Path(os.environ.get("FTC_SCORE", ROOT / "target" / "python-venv" / "bin" / "ftc-score"))
PI_SOURCE = pathlib.Path(__file__).resolve().parent / "pi_controller" / "pi_controller.c"

#: The reduced flights of three cases: the paper's scenario (faults on every actuator and a
#: disturbance), measurement noise, and the 10 ms communication step (where the paper's design diverges).
CASES = ["--reduced", "--case", "paper", "--case", "noise", "--case", "sampled-10ms"]


@pytest.fixture(scope="session")
def ftc_score():
    if not SCORE.is_file():
        subprocess.run([str(ROOT / "python" / "install-wheel")], cwd=ROOT, check=True)
    return SCORE


def score(ftc_score, fmu, plant, out, *args):
    """The report of `ftc-score FMU --plant PLANT ARGS -o OUT`."""
    subprocess.run([str(ftc_score), str(fmu), "--plant", str(plant), "--quiet", *args, "-o", str(out)], check=True)
    return json.loads((out / "report.json").read_text())


def core(ftc_cli, design, out, *args):
    subprocess.run([str(ftc_cli), "benchmark", "--design", design, "--quiet", *args, "-o", str(out)], check=True)
    return json.loads((out / "report.json").read_text())


def assert_close(a, b, where=""):
    """Equal structure; numbers equal to 1e-9 (absolute, or relative for large ones)."""
    if isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for key in a:
            assert_close(a[key], b[key], f"{where}/{key}")
    elif isinstance(a, float) or isinstance(b, float):
        assert a is not None and b is not None, where
        assert math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-9), f"{where}: {a} != {b}"
    else:
        assert a == b, f"{where}: {a} != {b}"


@pytest.mark.parametrize(
    "design, parameters, fmi3",
    [("paper", ["design=0"], False), ("robust", ["design=1"], False), ("baseline", ["ftc=false"], False), ("robust", ["design=1"], True)],
    ids=["paper", "robust", "baseline", "robust-fmi3"],
)
def test_our_controller_fmu_scores_as_the_core(fmu_dir, ftc_cli, ftc_score, tmp_path, design, parameters, fmi3):
    fmu = fmu_dir / ("fmi3" if fmi3 else "") / "FtcController.fmu"
    args = [a for p in parameters for a in ("--parameter", p)]
    by_fmu = score(ftc_score, fmu, fmu.parent / "UavPlant.fmu", tmp_path / "fmu", *args, "--name", design, *CASES)
    by_core = core(ftc_cli, design, tmp_path / "core", *CASES)
    assert by_fmu["suite"] == by_core["suite"] == "ftc-benchmark/2"
    assert by_fmu["reduced"] and by_fmu["case_names"] == ["paper", "noise", "sampled-10ms"]
    assert_close(by_fmu["designs"], by_core["designs"])
    cases = by_core["designs"][design]["cases"]
    if design == "paper":
        assert cases["paper"]["success_rate"] == 1.0
        assert cases["sampled-10ms"]["completed"] == 0, "the paper's design diverges at 10 ms (`docs/model.md` section 6)"
    if design == "robust":
        assert all(c["success_rate"] == 1.0 for c in cases.values()), cases
        assert cases["paper"]["loe_convergence"]["n"]["settled"] == 1
        # The fault_* outputs are scored: the paper's three faults flagged, each on its actuator.
        fdi = cases["paper"]["fdi"]
        assert [fdi["detection"][a]["settled"] for a in ("T", "n", "mu")] == [1, 1, 1], fdi
        assert (fdi["isolated"], fdi["wrong_actuator"], fdi["false_alarms"]) == (3, 0, 0), fdi
    if design == "baseline":
        assert cases["paper"]["success_rate"] == 0.0, "without FTC the faults cost the tracking (Fig. 2)"


#: The reduced flights of suite version 2's fault kinds beyond the loss of effectiveness.
V2_CASES = ["stuck-T", "stuck-n", "stuck-mu", "actuator-bias", "sensor-bias"]
#: What the plant FMU needs to fly them (issue 18's names, `docs/reference.md`).
V2_PLANT = {"stuck_T", "stuck_n", "stuck_mu", "stuck_T_at", "stuck_n_at", "stuck_mu_at", "bias_T", "bias_n", "bias_mu",
            "bias_V", "bias_gamma", "bias_chi", "V_meas", "gamma_meas", "chi_meas"}


@pytest.mark.parametrize("design, parameters", [("paper", ["design=0"]), ("robust", ["design=1"]), ("baseline", ["ftc=false"])])
def test_suite_v2_cases_score_as_the_core(fmu_dir, ftc_cli, ftc_score, tmp_path, design, parameters):
    """The plant FMU flies the fault kinds (issue 18's names), and our controller scores on
    them as the core does."""
    plant = fmu_dir / "UavPlant.fmu"
    names = {v.name for v in fmpy.read_model_description(str(plant)).modelVariables}
    assert V2_PLANT <= names, V2_PLANT - names
    args = [a for p in parameters for a in ("--parameter", p)] + ["--reduced"] + [a for c in V2_CASES for a in ("--case", c)]
    by_fmu = score(ftc_score, fmu_dir / "FtcController.fmu", plant, tmp_path / "fmu", *args, "--name", design)
    by_core = core(ftc_cli, design, tmp_path / "core", "--reduced", *[a for c in V2_CASES for a in ("--case", c)])
    assert by_fmu["case_names"] == V2_CASES
    assert_close(by_fmu["designs"], by_core["designs"])
    if design == "robust":
        assert by_core["designs"]["robust"]["cases"]["actuator-bias"]["success_rate"] == 1.0


@pytest.fixture(scope="session")
def pi_controller_fmu(tmp_path_factory):
    """The PI controller as an FMI 2.0 Co-Simulation archive for linux64."""
    work = tmp_path_factory.mktemp("pi")
    headers = pathlib.Path(fmpy.__file__).parent / "c-code"
    library = work / "pi_controller.so"
    subprocess.run(["gcc", "-shared", "-fPIC", "-O2", "-Wall", "-Werror", "-Wno-unused-parameter",
                    f"-I{headers}", "-o", str(library), str(PI_SOURCE), "-lm"], check=True)
    variables = [("V", "input", 300), ("gamma", "input", 0), ("chi", "input", 0),
                 ("r_V", "input", 300), ("r_gamma", "input", 0), ("r_chi", "input", 0),
                 ("T", "output", None), ("n", "output", None), ("mu", "output", None),
                 ("kp_V", "parameter", 2000), ("ki_V", "parameter", 200), ("kp_gamma", "parameter", 2),
                 ("ki_gamma", "parameter", 0.5), ("kp_chi", "parameter", 1), ("ki_chi", "parameter", 0.1),
                 ("T0", "parameter", 41000)]
    scalars = []
    for vr, (name, causality, start) in enumerate(variables):
        variability = "fixed" if causality == "parameter" else "continuous"
        real = f'<Real start="{start}"/>' if start is not None else "<Real/>"
        scalars.append(f'<ScalarVariable name="{name}" valueReference="{vr}" causality="{causality}" variability="{variability}">{real}</ScalarVariable>')
    outputs = "".join(f'<Unknown index="{i + 1}"/>' for i, v in enumerate(variables) if v[1] == "output")
    description = f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="PiController" guid="{{5f3a1c2e-pi-controller}}" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="pi_controller" canHandleVariableCommunicationStepSize="true"/>
  <ModelVariables>{"".join(scalars)}</ModelVariables>
  <ModelStructure><Outputs>{outputs}</Outputs><InitialUnknowns>{outputs}</InitialUnknowns></ModelStructure>
</fmiModelDescription>
"""
    fmu = work / "PiController.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.writestr("modelDescription.xml", description)
        z.write(library, "binaries/linux64/pi_controller.so")
    assert validate_fmu(str(fmu)) == []
    return fmu


def test_a_controller_fmu_that_is_not_ours_gets_a_complete_report(fmu_dir, ftc_score, pi_controller_fmu, tmp_path):
    cases = ["nominal", "paper", "abrupt-combined", "severe", "sampled-20ms"]
    report = score(ftc_score, pi_controller_fmu, fmu_dir / "UavPlant.fmu", tmp_path, "--reduced",
                   *[a for c in cases for a in ("--case", c)])
    assert list(report["designs"]) == ["PiController"]
    assert report["case_names"] == cases and report["cores"] >= 1 and report["commit"]
    design = report["designs"]["PiController"]
    assert design["flights"] == len(cases) and set(design["cases"]) == set(cases)
    for name, case in design["cases"].items():
        assert case["flights"] == 1 and case["success_rate"] == 0.0, (name, case)
        assert case["loe_convergence"] is None and case["loe_final_error"] is None, "no sigma_hat outputs"
        assert case["fdi"] is None, "no fault_* outputs: not reported"
        assert case["min_effectiveness"] is None, "no successful flight"
        if name == "severe":
            # sigma down to 0.2-0.5 on every actuator: gamma reaches 90 deg at 35.3 s.
            assert case["completed"] == 0 and case["rms_error"] is None and case["recovery"]["events"] == 0
            continue
        assert case["completed"] == 1, (name, case)
        rms, peak = case["rms_error"], case["max_abs_error"]
        for channel in ("V", "gamma", "chi"):
            assert 0 < rms[channel] <= peak[channel], (name, channel)
        assert all(0 <= s <= 1 for s in case["saturation"].values())
    # It tracks r, not the reference model's response x_m: about 2 deg RMS in heading.
    nominal = design["cases"]["nominal"]
    assert nominal["recovery"]["events"] == 0, "no fault, no recovery to time"
    assert 0.5 < math.degrees(nominal["rms_error"]["chi"]) < 5, nominal
    assert design["cases"]["abrupt-combined"]["recovery"]["events"] == 3, "one onset per actuator"
    # Its integrators halve the baseline's 12.9 m/s RMS airspeed error under the paper's faults.
    assert 1 < design["cases"]["paper"]["rms_error"]["V"] < 10
    text = (tmp_path / "report.md").read_text()
    assert "## PiController" in text and "| severe |" in text
    assert "| not reported | not reported |" in text
    html = (tmp_path / "report.html").read_text()
    assert "<svg" in html and "http://" not in html.replace('xmlns="http://www.w3.org/2000/svg"', "")


def test_score_rejects_an_unknown_parameter(ftc_score, fmu_dir, tmp_path):
    out = subprocess.run([str(ftc_score), str(fmu_dir / "FtcController.fmu"), "--parameter", "nope=1",
                          "--reduced", "-o", str(tmp_path)], capture_output=True, text=True)
    assert out.returncode != 0 and "no variable `nope`" in out.stderr
    assert not (tmp_path / "report.json").exists()
