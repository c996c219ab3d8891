"""Both units as FMI 2.0 Model Exchange in the closed loop under a CVode master of the
tests' own (tests/fmu/cvode_master/cvode_master.c, CVODE BDF with a dense linear solver,
built here with gcc against Debian's libsundials-dev): the trajectory against the core's
continuous run, and the master's statistics with CVODE's difference-quotient Jacobian
and with the one assembled from fmi2GetDirectionalDerivative (when the model
descriptions declare providesDirectionalDerivative)."""

import csv
import json
import pathlib
import subprocess

import fmpy
import numpy as np
import pytest
from fmpy import extract, read_model_description

SOURCE = pathlib.Path(__file__).parent / "cvode_master" / "cvode_master.c"
SUNDIALS = ["-lsundials_cvode", "-lsundials_nvecserial", "-lsundials_sunlinsoldense", "-lsundials_sunmatrixdense"]
RECORD = ["sigma_hat_T", "sigma_hat_n", "sigma_hat_mu", "m", "V_m", "gamma_m", "chi_m"]
INTERVAL = 0.01
RTOL, ATOL = 1e-8, 1e-10


@pytest.fixture(scope="session")
def cvode_master(tmp_path_factory):
    exe = tmp_path_factory.mktemp("cvode") / "cvode_master"
    headers = pathlib.Path(fmpy.__file__).parent / "c-code"
    subprocess.run(["gcc", "-O2", "-Wall", "-Werror", "-Wno-unused-parameter", f"-I{headers}", "-o", str(exe),
                    str(SOURCE), *SUNDIALS, "-ldl", "-lm"], check=True)
    return exe


def unit(fmu, folder):
    """The shared library, the model description and its value references by name."""
    md = read_model_description(str(fmu))
    directory = pathlib.Path(extract(str(fmu), unzipdir=str(folder)))
    library = directory / "binaries" / "linux64" / f"{md.modelExchange.modelIdentifier}.so"
    vr = {v.name: v.valueReference for v in md.modelVariables}
    return library, md, vr


def joined(vrs):
    return ",".join(str(v) for v in vrs)


@pytest.fixture(scope="module")
def loop(fmu_dir, tmp_path_factory):
    folder = tmp_path_factory.mktemp("units")
    plant = unit(fmu_dir / "UavPlant.fmu", folder / "plant")
    controller = unit(fmu_dir / "FtcController.fmu", folder / "controller")
    return plant, controller


def run(cvode_master, loop, out, jacobian, rtol=RTOL, atol=ATOL, duration=60.0):
    (plant, pmd, pvr), (controller, cmd, cvr) = loop
    x, u = ["V", "gamma", "chi"], ["T", "n", "mu"]
    args = {
        "plant": plant, "plant_guid": pmd.guid, "controller": controller, "controller_guid": cmd.guid,
        "plant_x": joined(pvr[n] for n in x), "plant_u": joined(pvr[n] for n in u),
        "ctrl_x": joined(cvr[n] for n in x), "ctrl_u": joined(cvr[n] for n in u),
        "plant_states": joined(d.variable.derivative.valueReference for d in pmd.derivatives),
        "plant_ders": joined(d.variable.valueReference for d in pmd.derivatives),
        "ctrl_states": joined(d.variable.derivative.valueReference for d in cmd.derivatives),
        "ctrl_ders": joined(d.variable.valueReference for d in cmd.derivatives),
        "record": joined(cvr[n] for n in RECORD), "record_names": ",".join(RECORD),
        "jacobian": jacobian, "rtol": rtol, "atol": atol, "duration": duration, "interval": INTERVAL, "csv": out,
    }
    done = subprocess.run([str(cvode_master), *(f"{k}={v}" for k, v in args.items())], check=True, capture_output=True, text=True)
    stats = json.loads(done.stdout)
    with open(out) as f:
        rows = list(csv.DictReader(f))
    samples = {name: np.array([float(r[name]) for r in rows]) for name in rows[0]}
    return stats, samples


def rms(time, e):
    """The time-weighted (trapezoidal) RMS over the run, as the core's metrics define it."""
    return np.sqrt(np.trapezoid(e**2, time) / (time[-1] - time[0]))


def simulate(ftc_cli, *args):
    out = subprocess.run([str(ftc_cli), "simulate", "--mode", "continuous", "--output-interval", str(INTERVAL), *args],
                         check=True, capture_output=True, text=True)
    result = json.loads(out.stdout)
    assert result["status"] == "completed"
    return result


@pytest.fixture(scope="module")
def core(ftc_cli):
    """`ftc simulate` continuous (the paper's scenario, RK4 at 1 ms), samples every 10 ms."""
    return simulate(ftc_cli)


@pytest.fixture(scope="module")
def reference(ftc_cli):
    """The same at reference accuracy (dopri5, rtol 1e-10): RK4 at 1 ms is 0.15 % off in n
    over the transient after the fault jump at 20 s."""
    return simulate(ftc_cli, "--solver", "dopri5", "--rtol", "1e-10", "--atol", "1e-12")


def provides_directional_derivatives(loop):
    return all(md.modelExchange.providesDirectionalDerivative for _, md, _ in loop)


def test_the_closed_loop_under_cvode_equals_the_core(cvode_master, loop, core, reference, tmp_path):
    stats, s = run(cvode_master, loop, tmp_path / "cvode.csv", "cvode")
    time = s["time"]
    np.testing.assert_allclose(time, core["time"], rtol=0, atol=1e-9)
    # RMS e_chi of the FMUs under CVode equals the core's continuous metric within 1 %.
    e_chi = rms(time, s["chi"] - s["chi_m"])
    assert abs(e_chi - core["metrics"]["rms_error"]["chi"]) <= 0.01 * core["metrics"]["rms_error"]["chi"], e_chi
    for name in ("V", "gamma", "chi"):
        e = rms(time, s[name] - s[f"{name}_m"])
        assert abs(e - core["metrics"]["rms_error"][name]) <= 0.01 * core["metrics"]["rms_error"][name], (name, e)
    # The trajectories themselves, against the core at reference accuracy; m integrates the
    # non-smooth |s| of the sliding surface: the core's RK4 and dopri5 differ by 2.8e-5 there.
    for name in ("V", "gamma", "chi", "T", "n", "mu", *RECORD):
        expected = np.array(reference["signals"][name])
        scale = np.max(np.abs(expected))
        tolerance = 5e-5 if name == "m" else 2e-5
        assert np.max(np.abs(s[name] - expected)) <= tolerance * scale, name
    # The fault ramps and jumps and the reference corners are time events; sigma_hat's
    # projection and the fault flags are step events.
    assert stats["events"] >= 8, stats
    # CVODE's difference quotients: 17 right-hand sides (one per state) per Jacobian.
    assert stats["jacobian_evaluations"] > 0 and stats["rhs_for_jacobian"] == 17 * stats["jacobian_evaluations"], stats
    assert stats["steps"] > 1000 and stats["rhs_evaluations"] >= stats["steps"], stats
    assert stats["directional_derivative_calls"] == 0 and stats["discards"] == 0, stats


def test_directional_derivatives_replace_the_difference_quotients(cvode_master, loop, core, tmp_path):
    if not provides_directional_derivatives(loop):
        pytest.skip("the model descriptions do not declare providesDirectionalDerivative")
    without, a = run(cvode_master, loop, tmp_path / "fd.csv", "cvode")
    with_dd, b = run(cvode_master, loop, tmp_path / "dd.csv", "fmu")
    assert with_dd["rhs_for_jacobian"] == 0 and with_dd["directional_derivative_calls"] == 23 * with_dd["jacobian_evaluations"]
    # CVODE's quotients cost 17 right-hand sides per Jacobian.
    assert without["rhs_for_jacobian"] == 17 * without["jacobian_evaluations"], without
    e_chi = rms(b["time"], b["chi"] - b["chi_m"])
    assert abs(e_chi - core["metrics"]["rms_error"]["chi"]) <= 0.01 * core["metrics"]["rms_error"]["chi"], e_chi
    for name in ("V", "gamma", "chi", *RECORD):
        assert np.max(np.abs(a[name] - b[name])) <= 1e-5 * np.max(np.abs(a[name])), name
