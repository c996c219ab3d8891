"""Wall-clock cost of 60 s of the paper's closed loop at 1 ms, three ways (not a test):

    tests/.venv/bin/python tests/fmu/bench_closed_loop.py [--repeat 3]

- our Gauss-Seidel master in Python on fmpy.fmi2.FMU2Slave (examples/ftc_cosim.py);
- libcosim's fixed-step (Jacobi) algorithm through libcosimpy;
- the core engine in process: `ftc simulate --mode sampled --comm-step 0.001`
  (one process run, output thinned to one sample a minute).
Prints the best of --repeat runs of each. Needs target/fmu and target/release/ftc."""

import argparse
import pathlib
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "examples"))
sys.path.insert(0, str(ROOT / "tests" / "fmu"))

from ftc_cosim import fly  # noqa: E402
from test_libcosim import closed_loop  # noqa: E402

FMU_DIR = ROOT / "target" / "fmu"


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
    }
    for name, run in runs.items():
        seconds = best(args.repeat, run)
        print(f"{name:40s} {seconds:7.3f} s  ({seconds / 60_000 * 1e6:6.1f} us per communication step)")


if __name__ == "__main__":
    main()
