"""The closed loop as one file: target/fmu/ClosedLoop.ssp (SSP 1.0) and
target/fmu/osp/OspSystemStructure*.xml (OSP-IS), written by `cargo run --release -p ftc-fmu`.

- The SSD and every .ssv validate against the SSP 1.0 schemas fmpy ships; the
  schemas have no key references, so a connection naming a connector that does not
  exist passes them: `problems()` adds the reference checks, and libcosim refuses it.
- fmpy: `simulate_ssp` cannot run the loop (it sets every input connector to 0.0
  before the first step; the controller refuses V = 0), shown with its exact error.
  The SSP read with fmpy's reader under our Gauss-Seidel master reproduces the core.
- libcosim (libcosimpy 0.0.6) loads the SSP and the OSP structures and computes
  exactly what tests/fmu/test_libcosim.py's wire-up computes.
- fmu-manipulation-toolbox's fmucontainer builds one FMU from the SSP, and fmpy runs it."""

import io
import math
import pathlib
import re
import shutil
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.ssp.ssd import read_ssd
from libcosimpy._internal import get_last_error_message
from libcosimpy.CosimExecution import CosimExecution
from lxml import etree

import fmpy.ssp

from ftc_cosim import CONTROLS, PLANT_OUTPUTS, fly, fly_ssp, jacobi, tracking_errors
from test_libcosim import Execution

DEG = math.pi / 180
SCHEMAS = pathlib.Path(fmpy.ssp.__file__).parent / "schema"
SSD_NAMESPACES = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription", "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}


def schema(name):
    return etree.XMLSchema(etree.parse(str(SCHEMAS / name)))


def problems(ssp_path):
    """Everything wrong with an SSP: XSD errors of the SSD and of every .ssv, then what the
    schemas cannot see: connections naming missing elements or connectors, connectors that
    are no variable of their FMU with that causality, parameters that are no settable variable."""
    found = []
    with zipfile.ZipFile(ssp_path) as archive:
        ssd = etree.fromstring(archive.read("SystemStructure.ssd"))
        xsd = schema("SystemStructureDescription.xsd")
        if not xsd.validate(ssd):
            found += [f"SystemStructure.ssd:{e.line}: {e.message}" for e in xsd.error_log]
        ssv_schema = schema("SystemStructureParameterValues.xsd")
        for name in (n for n in archive.namelist() if n.endswith(".ssv")):
            if not ssv_schema.validate(etree.fromstring(archive.read(name))):
                found += [f"{name}:{e.line}: {e.message}" for e in ssv_schema.error_log]
        connectors = {}
        for component in ssd.iterfind(".//ssd:Component", SSD_NAMESPACES):
            name, source = component.get("name"), component.get("source")
            variables = {v.name: v for v in read_model_description(io.BytesIO(archive.read(source))).modelVariables}
            connectors[name] = {c.get("name"): c.get("kind") for c in component.iterfind("ssd:Connectors/ssd:Connector", SSD_NAMESPACES)}
            for connector, kind in connectors[name].items():
                if connector not in variables or variables[connector].causality != kind:
                    found.append(f"{name}.{connector}: no {kind} of {source}")
            for binding in component.iterfind("ssd:ParameterBindings/ssd:ParameterBinding", SSD_NAMESPACES):
                ssv = etree.fromstring(archive.read(binding.get("source")))
                for p in ssv.iterfind("ssv:Parameters/ssv:Parameter", SSD_NAMESPACES):
                    v = variables.get(p.get("name"))
                    if v is None or v.causality not in ("parameter", "input"):
                        found.append(f"{binding.get('source')}: {p.get('name')} is no parameter or input of {source}")
        for c in ssd.iterfind(".//ssd:Connection", SSD_NAMESPACES):
            for end in ("start", "end"):
                element, connector = c.get(end + "Element"), c.get(end + "Connector")
                if connector not in connectors.get(element, {}):
                    found.append(f"connection {end}: {element}.{connector} is no connector")
    return found


def rewrite_ssd(ssp_path, target, edit):
    """A copy of the SSP with `edit` applied to the SSD's text."""
    with zipfile.ZipFile(ssp_path) as source, zipfile.ZipFile(target, "w") as out:
        for item in source.infolist():
            data = source.read(item.filename)
            out.writestr(item, edit(data.decode()).encode() if item.filename == "SystemStructure.ssd" else data)
    return target


def test_the_ssp_validates_and_describes_the_loop(ssp):
    assert problems(ssp) == []
    with zipfile.ZipFile(ssp) as archive:
        assert sorted(archive.namelist()) == [
            "SystemStructure.ssd",
            "resources/FtcController.fmu",
            "resources/UavPlant.fmu",
            "resources/paper.ssv",
            "resources/robust.ssv",
            "resources/sampled-bounded.ssv",
        ]
        ssd_text = archive.read("SystemStructure.ssd").decode()
    assert 'xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"' in ssd_text and 'version="1.0"' in ssd_text
    assert '<ssd:DefaultExperiment startTime="0.0" stopTime="60.0">' in ssd_text
    assert '<osp:FixedStepAlgorithm baseStepSize="0.001"/>' in ssd_text
    ssd = read_ssd(str(ssp))  # fmpy's reader validates too
    assert [c.name for c in ssd.system.elements] == ["plant", "controller"]
    assert len(ssd.system.connections) == 6
    plant_inputs = [k.name for k in ssd.system.elements[0].connectors if k.kind == "input"]
    assert plant_inputs == CONTROLS, "only the connected inputs are connectors (sigma, w keep their start values)"


def test_a_broken_connection_fails_validation(ssp, tmp_path):
    broken = rewrite_ssd(ssp, tmp_path / "broken.ssp", lambda t: t.replace('endElement="plant" endConnector="mu"', 'endElement="plant" endConnector="mu_cmd"'))
    with zipfile.ZipFile(broken) as archive:
        ssd = etree.fromstring(archive.read("SystemStructure.ssd"))
    # The SSP 1.0 schemas have no key references: the dangling name passes them ...
    assert schema("SystemStructureDescription.xsd").validate(ssd)
    # ... the reference check finds it, and libcosim refuses to load it.
    assert problems(broken) == ["connection end: plant.mu_cmd is no connector"]
    with pytest.raises(AssertionError, match="Unable to create execution"):
        CosimExecution.from_ssp_file(str(broken))
    assert get_last_error_message() == "No connector named: 'mu_cmd' in Component 'plant'!"
    # A structural break fails the schemas themselves.
    no_end = rewrite_ssd(ssp, tmp_path / "no_end.ssp", lambda t: re.sub(r' endConnector="mu"', "", t, count=1))
    found = problems(no_end)
    assert len(found) == 2 and found[1] == "connection end: plant.None is no connector", found
    assert re.fullmatch(r"SystemStructure.ssd:\d+: Element '\{http://ssp-standard.org/SSP1/SystemStructureDescription\}Connection': "
                        r"The attribute 'endConnector' is required but missing.", found[0]), found[0]


def test_fmpy_simulate_ssp_sets_zero_inputs_before_the_first_step(ssp):
    """fmpy 0.3.32's simulate_ssp starts every connector at 0.0 and sets the input connectors
    before the first step: the controller measures V = 0 and discards the step, as it must.
    (In a process of its own, so that fmpy's default logger prints where we can read it.)"""
    script = f"from fmpy.ssp.simulation import simulate_ssp; simulate_ssp({str(ssp)!r}, stop_time=1.0, step_size=0.001)"
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert run.returncode == 1
    assert run.stderr.strip().endswith("fmpy.fmi1.FMICallException: fmi2DoStep failed with status 2 (discard)."), run.stderr
    assert "[DISCARD] fmi2DoStep: diverged at t = 0 s: airspeed V reached zero" in run.stdout, run.stdout


@pytest.fixture(scope="module")
def cli_sampled(simulate):
    return {h: simulate("--comm-step", str(h), "--output-interval", str(h), *(["--m-max", "0.3"] if h == 0.01 else [])) for h in (0.001, 0.01)}


def test_the_ssp_flies_the_papers_design_as_the_core(ssp, cli_sampled):
    """Gauss-Seidel on the SSP's system and bound parameter set: the core's sampled numbers."""
    rec = fly_ssp(ssp, h=0.001)
    result = cli_sampled[0.001]
    assert rec.diverged_at is None and rec.samples == 60001
    assert abs(tracking_errors(rec)["chi"] / DEG - 0.130) < 0.005  # `docs/model.md` section 6
    assert math.isclose(tracking_errors(rec)["chi"], result["metrics"]["rms_error"]["chi"], rel_tol=1e-9)
    for name in ("chi", "T", "sigma_hat_n", "m"):
        expected = np.array(result["signals"][name])
        np.testing.assert_allclose(rec[name], expected, rtol=1e-9, atol=1e-9 * np.max(np.abs(expected)), err_msg=name)


def test_the_bounded_set_flies_at_10ms(ssp, cli_sampled):
    rec = fly_ssp(ssp, "sampled-bounded", h=0.01)
    result = cli_sampled[0.01]
    assert rec.diverged_at is None and result["status"] == "completed"
    assert 1.0 * DEG < tracking_errors(rec)["chi"] < 3.0 * DEG  # measured 2.11 deg
    assert math.isclose(tracking_errors(rec)["chi"], result["metrics"]["rms_error"]["chi"], rel_tol=1e-9)
    assert rec["m"].max() == pytest.approx(0.3)
    # The paper's set at 10 ms diverges (about 2.1 s).
    assert 1.0 < fly_ssp(ssp, "paper", h=0.01, duration=5.0).diverged_at < 3.0


def test_the_robust_set_flies_at_20ms(ssp):
    """The robust parameter set (design = 1) at the coarsest step of issue 9's T3."""
    rec = fly_ssp(ssp, "robust", h=0.02)
    assert rec.diverged_at is None
    assert tracking_errors(rec)["chi"] < 0.2 * DEG  # docs/designs.md: 0.012 deg in the core
    for axis, truth in (("T", 1.0), ("n", 0.6), ("mu", 0.8)):
        assert abs(rec[f"sigma_hat_{axis}"][-1] - truth) <= 0.03, axis


@pytest.fixture(scope="module")
def jacobi_1ms(fmu_dir):
    """tests/fmu/test_libcosim.py's reference: our Jacobi master on the two FMUs."""
    return fly(h=0.001, fmu_dir=fmu_dir, master=jacobi)


def run_libcosim(execution, step, duration=60.0):
    ex = Execution(step, execution)
    plant, controller = ex.slave("plant"), ex.slave("controller")
    ex.observe(plant, PLANT_OUTPUTS)
    ex.observe(controller, ["chi_m", "sigma_hat_n", "m"])
    completed = ex.run(duration)
    count = round(duration / step) + 1
    s = {name: ex.samples(plant, name, count)[1] for name in PLANT_OUTPUTS}
    time, s["chi_m"] = ex.samples(controller, "chi_m", count)
    for name in ("sigma_hat_n", "m"):
        s[name] = ex.samples(controller, name, count)[1]
    return completed, time, s


def assert_like_test_libcosim(completed, time, s, reference):
    assert completed and math.isclose(time[-1], 60.0 - 0.001, abs_tol=1e-9)
    rms_chi = math.sqrt(np.mean((s["chi"] - s["chi_m"]) ** 2))
    assert abs(rms_chi / DEG - 0.130) < 0.005, f"RMS e_chi {rms_chi / DEG:.4f} deg"
    assert abs(s["sigma_hat_n"][-1] - 0.6) < 0.03
    np.testing.assert_allclose(s["chi"], reference["chi"][:-1], rtol=0, atol=1e-9)
    np.testing.assert_allclose(s["sigma_hat_n"], reference["sigma_hat_n"][:-1], rtol=0, atol=1e-9)


def test_libcosim_runs_the_ssp(ssp, jacobi_1ms):
    """The step comes from the SSD's osp:FixedStepAlgorithm annotation, the parameters from its binding."""
    assert_like_test_libcosim(*run_libcosim(CosimExecution.from_ssp_file(str(ssp)), 0.001), jacobi_1ms)


def test_libcosim_runs_the_osp_structure(fmu_dir, jacobi_1ms):
    assert_like_test_libcosim(*run_libcosim(CosimExecution.from_osp_config_file(str(fmu_dir / "osp" / "OspSystemStructure.xml")), 0.001), jacobi_1ms)


def test_libcosim_at_2ms_the_paper_diverges_and_the_bounded_structure_flies(ssp, fmu_dir, tmp_path):
    """test_libcosim.py's 2 ms numbers: unbounded m diverges at 28.6 s, m_max = 0.3 flies (0.35 deg)."""
    completed, time, _ = run_libcosim(CosimExecution.from_ssp_file(str(ssp), step_size=2_000_000), 0.002)
    assert not completed and 28.0 < time[-1] < 29.0, time[-1]
    # The bounded structure, its base step set to 2 ms in a copy.
    osp = tmp_path / "osp"
    shutil.copytree(fmu_dir / "osp", osp)
    bounded = osp / "OspSystemStructure_sampled-bounded.xml"
    bounded.write_text(bounded.read_text().replace("<BaseStepSize>0.001</BaseStepSize>", "<BaseStepSize>0.002</BaseStepSize>"))
    completed, time, s = run_libcosim(CosimExecution.from_osp_config_file(str(bounded)), 0.002)
    assert completed
    rms_chi = math.sqrt(np.mean((s["chi"] - s["chi_m"]) ** 2))
    assert 0.2 * DEG < rms_chi < 0.5 * DEG, rms_chi / DEG  # measured 0.35 deg
    assert s["m"].max() == pytest.approx(0.3)


def test_libcosim_validates_the_osp_structure(fmu_dir, tmp_path):
    """libcosim checks an OSP structure against the OSP-IS schema and its connections against the FMUs."""
    osp = tmp_path / "osp"
    shutil.copytree(fmu_dir / "osp", osp)
    structure = (osp / "OspSystemStructure.xml").read_text()
    dangling = osp / "dangling.xml"
    dangling.write_text(structure.replace('name="mu" causality="input"', 'name="mu_cmd" causality="input"'))
    with pytest.raises(AssertionError, match="Invalid system structure: No such variable: plant:mu_cmd"):
        CosimExecution.from_osp_config_file(str(dangling))
    misspelt = osp / "misspelt.xml"
    misspelt.write_text(structure.replace("BaseStepSize>", "BaseStep>"))
    with pytest.raises(AssertionError, match=f"Validation of {re.escape(str(misspelt))} failed"):
        CosimExecution.from_osp_config_file(str(misspelt))


def test_the_osp_structure_carries_the_design(fmu_dir):
    text = (fmu_dir / "osp" / "OspSystemStructure.xml").read_text()
    assert text.count("<VariableConnection>") == 6 and "<BaseStepSize>0.001</BaseStepSize>" in text
    assert '<InitialValue variable="m_max"><Real value="0.0"/></InitialValue>' in text
    bounded = (fmu_dir / "osp" / "OspSystemStructure_sampled-bounded.xml").read_text()
    assert '<InitialValue variable="m_max"><Real value="0.3"/></InitialValue>' in bounded
    robust = (fmu_dir / "osp" / "OspSystemStructure_robust.xml").read_text()
    assert '<InitialValue variable="design"><Integer value="1"/></InitialValue>' in robust
    assert sorted(p.name for p in (fmu_dir / "osp").iterdir()) == [
        "FtcController.fmu",
        "OspSystemStructure.xml",
        "OspSystemStructure_robust.xml",
        "OspSystemStructure_sampled-bounded.xml",
        "UavPlant.fmu",
    ]
    assert subprocess.run(["cmp", fmu_dir / "UavPlant.fmu", fmu_dir / "osp" / "UavPlant.fmu"]).returncode == 0


def test_fmucontainer_builds_one_fmu_from_the_ssp(ssp, tmp_path, jacobi_1ms):
    """fmu-manipulation-toolbox's fmucontainer turns the SSP into one FMU (its parallel, i.e.
    Jacobi, scheduling); fmpy runs that FMU as libcosim runs the pair."""
    shutil.copy(ssp, tmp_path / ssp.name)
    fmucontainer = pathlib.Path(sys.executable).parent / "fmucontainer"
    build = subprocess.run([str(fmucontainer), "-container", f"{ssp.name}:0.001"], cwd=tmp_path, capture_output=True, text=True)
    assert build.returncode == 0, build.stdout + build.stderr
    log = build.stdout + build.stderr
    assert "Involved FMU #1: 'UavPlant.fmu'" in log and "'ClosedLoop.fmu' is available." in log
    # It reports the inputs no connection feeds (they keep their start values).
    assert "Input 'Port UavPlant.fmu/sigma_T' is not connected" in log
    result = simulate_fmu(str(tmp_path / "ClosedLoop.fmu"), stop_time=60.0, output_interval=0.001, output=["uavplant.chi", "ftccontroller.mu"])
    assert len(result) == 60001
    # Step for step the same calls: equal bit for bit over the first steps, then round-off
    # (the container's clock is a running sum of steps).
    np.testing.assert_array_equal(result["ftccontroller.mu"][:10], jacobi_1ms["mu"][:10])
    np.testing.assert_allclose(result["uavplant.chi"], jacobi_1ms["chi"], rtol=0, atol=1e-4)  # measured 1.4e-5 rad
    rms_chi = math.sqrt(np.mean((result["uavplant.chi"] - jacobi_1ms["chi_m"]) ** 2))
    assert abs(rms_chi / DEG - 0.130) < 0.005, rms_chi / DEG  # measured 0.1301 deg
