"""Closed loop under our own Gauss-Seidel master on fmpy.fmi2.FMU2Slave
(examples/ftc_cosim.py): the paper's scenario, the baseline, and the same numbers
as the core engine's sampled mode (`ftc simulate --mode sampled`)."""

import math

import numpy as np
import pytest

from ftc_cosim import SIGNALS, fly, tracking_errors

DEG = math.pi / 180


@pytest.fixture(scope="module")
def ftc_run(fmu_dir):
    return fly(h=0.001, ftc=True, fmu_dir=fmu_dir)


@pytest.fixture(scope="module")
def baseline_run(fmu_dir):
    return fly(h=0.001, ftc=False, fmu_dir=fmu_dir)


def assert_same_trajectories(rec, result, every):
    """Every sample of the CLI's result equals the master's recording to 1e-9 relative
    (relative to the signal's magnitude over the run, for signals crossing zero)."""
    assert result["status"] == "completed"
    time = np.array(result["time"])
    np.testing.assert_allclose(rec.time[: rec.samples][::every], time, rtol=0, atol=1e-12)
    for name in SIGNALS:
        expected = np.array(result["signals"][name])
        actual = rec[name][::every]
        scale = np.max(np.abs(expected))
        np.testing.assert_allclose(actual, expected, rtol=1e-9, atol=1e-9 * scale, err_msg=name)


def test_ftc_tracks_the_papers_references(ftc_run):
    assert ftc_run.diverged_at is None and ftc_run.samples == 60001
    e = tracking_errors(ftc_run)
    # As the core's sampled test (tests/paper.rs): RMS e_chi 0.13 deg (`docs/model.md` section 6) within 0.01 deg.
    assert e["chi"] < 0.3 * DEG and abs(e["chi"] / DEG - 0.13) < 0.01
    assert e["V"] < 0.01 and e["gamma"] < 0.02 * DEG  # measured 0.0012 m/s, 0.0089 deg
    final = [ftc_run[f"sigma_hat_{c}"][-1] for c in ("T", "n", "mu")]
    assert np.all(np.abs(np.array(final) - [1.0, 0.6, 0.8]) < 0.03), final
    assert 40e3 < ftc_run["T"].min() and ftc_run["T"].max() < 113_868


def test_baseline_errors_are_large(baseline_run, ftc_run):
    assert baseline_run.diverged_at is None
    e, e_ftc = tracking_errors(baseline_run), tracking_errors(ftc_run)
    # `docs/model.md` section 6: the baseline loses 12.9 m/s RMS in V and 2.3 deg in chi.
    assert e["V"] > 5.0 and e["chi"] > 1.0 * DEG
    assert e["V"] > 1000 * e_ftc["V"] and e["chi"] > 5 * e_ftc["chi"]
    assert np.all(baseline_run["sigma_hat_n"] == 1.0), "the baseline has no LOE estimate"
    np.testing.assert_array_equal(baseline_run["V_hat"], baseline_run["V"])


def test_ftc_equals_the_core_sampled_engine(ftc_run, simulate):
    result = simulate("--comm-step", "0.001", "--output-interval", "0.01")
    assert_same_trajectories(ftc_run, result, every=10)
    cli_chi = result["metrics"]["rms_error"]["chi"]
    assert math.isclose(tracking_errors(ftc_run)["chi"], cli_chi, rel_tol=1e-9)


def test_baseline_equals_the_core_sampled_engine(baseline_run, simulate):
    assert_same_trajectories(baseline_run, simulate("--comm-step", "0.001", "--output-interval", "0.01", "--controller", "baseline"), every=10)


@pytest.mark.parametrize(
    "h, m_max, rms_chi_deg",
    [
        (0.002, 0.0, None),  # the paper's unbounded m: diverges
        (0.002, 0.3, (0.2, 0.5)),  # measured 0.37 deg
        (0.01, 0.3, (1.0, 3.0)),  # measured 2.1 deg
    ],
)
def test_stability_map_matches_the_core(fmu_dir, simulate, h, m_max, rms_chi_deg):
    """Larger communication steps: the FMUs diverge, or fly, exactly where the core does."""
    rec = fly(h=h, m_max=m_max, fmu_dir=fmu_dir)
    args = ["--comm-step", str(h), "--output-interval", str(h)]
    if m_max:
        args += ["--m-max", str(m_max)]
    result = simulate(*args)
    if rms_chi_deg is None:
        assert result["status"] == "diverged" and rec.diverged_at is not None
        assert 1.0 < rec.diverged_at < 60.0
        # The core reports the time the failing sub-step would have reached, the FMU its last good one.
        assert result["diverged_at"] - 0.001 - 1e-9 <= rec.diverged_at <= result["diverged_at"]
    else:
        assert rec.diverged_at is None
        low, high = rms_chi_deg
        assert low * DEG < tracking_errors(rec)["chi"] < high * DEG
        assert_same_trajectories(rec, result, every=1)


def test_example_script_reports_the_run(fmu_dir, capsys):
    import ftc_cosim

    assert ftc_cosim.main(["--duration", "2"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("completed: RMS e_V ") and "sigma_hat at the end (" in out
    assert ftc_cosim.main(["--duration", "5", "--step", "0.01"]) == 1, "10 ms with unbounded m diverges (at about 2.1 s)"
    assert capsys.readouterr().out.startswith("diverged at t = ")
