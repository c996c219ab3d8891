"""The FMUs inside the wheel: every platform's binary in each archive, and fmpy flies them
right after `pip install` (alone, and as the benchmark's closed loop)."""

import pathlib
import zipfile

import fmpy
import pytest

import ftc

#: The folders of the binaries of the FMUs' platforms (FMI 2.0 names; FMI 3.0 names).
PLATFORMS = {"2.0": ["linux64", "win64", "darwin64"], "3.0": ["x86_64-linux", "x86_64-windows", "aarch64-darwin", "x86_64-darwin"]}


@pytest.mark.parametrize("fmi", ["2.0", "3.0"])
def test_the_archives_are_in_the_package_with_every_platform(fmi):
    names = ftc.fmus(fmi)
    assert {"FtcController", "UavPlant"} <= set(names), names
    package = pathlib.Path(ftc.__file__).resolve().parent
    for name in names:
        path = ftc.fmu(name, fmi)
        assert path.is_relative_to(package) and "site-packages" in path.parts
        with zipfile.ZipFile(path) as archive:
            folders = {pathlib.PurePosixPath(n).parts[1] for n in archive.namelist() if n.startswith("binaries/") and not n.endswith("/")}
        assert set(PLATFORMS[fmi]) <= folders, (name, folders)


@pytest.mark.parametrize("fmi", ["2.0", "3.0"])
def test_fmpy_simulates_the_packaged_controller_and_plant(fmi):
    controller = fmpy.simulate_fmu(str(ftc.fmu("FtcController", fmi)), stop_time=1.0, output_interval=0.01,
                                   output=["T", "n", "mu", "sigma_hat_T"])
    assert len(controller) == 101 and controller["T"][-1] > 0
    plant = fmpy.simulate_fmu(str(ftc.fmu("UavPlant", fmi)), stop_time=1.0, output_interval=0.01, output=["V", "gamma", "chi"])
    assert len(plant) == 101 and abs(plant["V"][-1] - 300) < 50, "from V0 = 300 m/s, one second without thrust"


def test_the_packaged_fmus_score_as_the_core_on_the_paper():
    """The benchmark's closed loop through the packaged FtcController and UavPlant (fmpy,
    Gauss-Seidel) scores as the core's robust design does, to rounding."""
    by_fmu = ftc.benchmark(ftc.fmu("FtcController"), reduced=True, cases=["paper"], parameters={"design": 1},
                           name="robust", progress=False)
    by_core = ftc.benchmark(design="robust", reduced=True, cases=["paper"], progress=False)
    fmu_case, core_case = by_fmu["designs"]["robust"]["cases"]["paper"], by_core["designs"]["robust"]["cases"]["paper"]
    assert fmu_case["flights"] == core_case["flights"] >= 1
    assert fmu_case["success_rate"] == core_case["success_rate"] == 1.0
    for channel in ("V", "gamma", "chi"):
        assert fmu_case["rms_error"][channel] == pytest.approx(core_case["rms_error"][channel], rel=1e-9, abs=1e-12)
