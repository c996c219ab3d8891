"""Fixtures of the FMU harness: the built FMUs, the core CLI and the open-loop oracle.

The FMUs are taken from target/fmu (written by `cargo run --release -p ftc-fmu`,
which tests/run-all runs first); missing artefacts are built here."""

import json
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "examples"))

FMU_DIR = ROOT / "target" / "fmu"
RELEASE = ROOT / "target" / "release"


def _cargo(*args):
    subprocess.run(["cargo", *args], cwd=ROOT, check=True)


@pytest.fixture(scope="session")
def fmu_dir():
    wanted = [FMU_DIR / folder / f"{name}.fmu" for name in ("UavPlant", "FtcController") for folder in ("", "fmi3")]
    if not all(path.is_file() for path in [*wanted, FMU_DIR / "ClosedLoop.ssp", FMU_DIR / "osp" / "OspSystemStructure.xml"]):
        _cargo("run", "--release", "-p", "ftc-fmu")
    return FMU_DIR


@pytest.fixture(scope="session")
def plant_fmu(fmu_dir):
    return fmu_dir / "UavPlant.fmu"


@pytest.fixture(scope="session")
def controller_fmu(fmu_dir):
    return fmu_dir / "FtcController.fmu"


@pytest.fixture(scope="session")
def ssp(fmu_dir):
    return fmu_dir / "ClosedLoop.ssp"


@pytest.fixture(scope="session")
def ftc_cli():
    cli = RELEASE / "ftc"
    if not cli.is_file():
        _cargo("build", "--release", "--bin", "ftc")
    return cli


@pytest.fixture(scope="session")
def simulate(ftc_cli):
    """`ftc simulate --mode sampled ARGS...` as a parsed JSON result."""

    def run(*args):
        out = subprocess.run([str(ftc_cli), "simulate", "--mode", "sampled", *args], check=True, capture_output=True, text=True)
        return json.loads(out.stdout)

    return run


@pytest.fixture(scope="session")
def plant_reference():
    """The core library's PlantUnit driven open loop (fmu/src/bin/plant-reference.rs)."""
    exe = RELEASE / "plant-reference"
    if not exe.is_file():
        _cargo("build", "--release", "-p", "ftc-fmu-runtime", "--bin", "plant-reference")

    def run(document):
        out = subprocess.run([str(exe)], input=json.dumps(document), check=True, capture_output=True, text=True)
        return json.loads(out.stdout)

    return run
