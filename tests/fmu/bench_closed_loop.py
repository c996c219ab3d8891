"""Wall-clock cost of 60 s of the paper's closed loop at 1 ms, several ways (not a test):

    tests/.venv/bin/python tests/fmu/bench_closed_loop.py [--repeat 3]

- our Gauss-Seidel master in Python on fmpy.fmi2.FMU2Slave (examples/ftc_cosim.py);
- libcosim's fixed-step (Jacobi) algorithm through libcosimpy;
- the core engine in process: `ftc simulate --mode sampled --comm-step 0.001`
  (one process run, output thinned to one sample a minute);
- the closed loop as one file: our Gauss-Seidel master on ClosedLoop.ssp, libcosim from
  ClosedLoop.ssp and from osp/OspSystemStructure.xml, and the FMU fmucontainer builds
  from ClosedLoop.ssp under fmpy's simulate_fmu (built once, outside the timing).
Prints the best of --repeat runs of each. Needs target/fmu and target/release/ftc."""

import argparse
import pathlib
import shutil
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "examples"))
sys.path.insert(0, str(ROOT / "tests" / "fmu"))

from fmpy import simulate_fmu  # noqa: E402
from libcosimpy.CosimExecution import CosimExecution  # noqa: E402

from ftc_cosim import fly, fly_ssp  # noqa: E402
from test_libcosim import closed_loop  # noqa: E402
from test_system_structure import run_libcosim  # noqa: E402

FMU_DIR = ROOT / "target" / "fmu"


def container():
    """ClosedLoop.fmu built by fmucontainer from ClosedLoop.ssp into target/fmu/container."""
    out = FMU_DIR / "container"
    if not (out / "ClosedLoop.fmu").is_file():
        out.mkdir(exist_ok=True)
        shutil.copy(FMU_DIR / "ClosedLoop.ssp", out)
        subprocess.run([str(pathlib.Path(sys.executable).parent / "fmucontainer"), "-container", "ClosedLoop.ssp:0.001"], cwd=out, check=True, capture_output=True)
    return out / "ClosedLoop.fmu"


def best(repeat, run):
    times = []
    for _ in range(repeat):
        started = time.perf_counter()
        run()
        times.append(time.perf_counter() - started)
    return min(times)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    cli = [str(ROOT / "target" / "release" / "ftc"), "simulate", "--mode", "sampled", "--comm-step", "0.001", "--output-interval", "60"]
    runs = {
        "fmpy Gauss-Seidel master (Python)": lambda: fly(h=0.001, fmu_dir=FMU_DIR),
        "libcosim fixed-step (Jacobi)": lambda: closed_loop(FMU_DIR / "UavPlant.fmu", FMU_DIR / "FtcController.fmu", 0.001, 0.0),
        "core sampled engine (ftc simulate)": lambda: subprocess.run(cli, check=True, capture_output=True),
        "fmpy Gauss-Seidel master on ClosedLoop.ssp": lambda: fly_ssp(FMU_DIR / "ClosedLoop.ssp"),
        "libcosim from ClosedLoop.ssp": lambda: run_libcosim(CosimExecution.from_ssp_file(str(FMU_DIR / "ClosedLoop.ssp")), 0.001),
        "libcosim from OspSystemStructure.xml": lambda: run_libcosim(
            CosimExecution.from_osp_config_file(str(FMU_DIR / "osp" / "OspSystemStructure.xml")), 0.001
        ),
        "fmucontainer ClosedLoop.fmu, fmpy": lambda: simulate_fmu(str(container()), stop_time=60.0, output_interval=0.001),
    }
    for name, run in runs.items():
        seconds = best(args.repeat, run)
        print(f"{name:44s} {seconds:7.3f} s  ({seconds / 60_000 * 1e6:6.1f} us per communication step)")


if __name__ == "__main__":
    main()
