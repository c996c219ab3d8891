"""valgrind memcheck over the C API of all four archives: 60 s of closed loop as
Co-Simulation and as Model Exchange, then the misuse sequences, for FMI 2.0 and
FMI 3.0 (fmu/tests/drivers/memcheck.rs opens each archive's binary with dlopen). No
suppression file: the release build of the driver and the library runs clean."""

import pathlib
import re
import shutil
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
RELEASE = ROOT / "target" / "release"


@pytest.fixture(scope="module")
def driver():
    exe = RELEASE / "examples" / "memcheck"
    if not exe.is_file():
        subprocess.run(["cargo", "build", "--release", "-p", "ftc-fmu-runtime", "--example", "memcheck"], cwd=ROOT, check=True)
    return exe


@pytest.mark.skipif(shutil.which("valgrind") is None, reason="valgrind is installed by tests/run-all")
def test_valgrind_finds_no_error_and_no_leak(fmu_dir, driver):
    out = subprocess.run(
        ["valgrind", "--leak-check=full", "--errors-for-leak-kinds=definite", "--error-exitcode=99", str(driver), str(fmu_dir)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=600,
    )
    log = out.stdout + out.stderr
    assert out.returncode == 0, log
    for loop in ["FMI 2.0 CS", "FMI 2.0 ME", "FMI 3.0 CS", "FMI 3.0 ME"]:
        assert f"{loop}: 60 s" in out.stdout, log
    assert re.search(r"ERROR SUMMARY: 0 errors from 0 contexts", log), log
    assert re.search(r"definitely lost: 0 bytes in 0 blocks", log) or "All heap blocks were freed" in log, log
