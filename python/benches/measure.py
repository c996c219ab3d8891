#!/usr/bin/env python3
"""The package's numbers (a benchmark, not a test): run with the installed wheel's Python.

    cargo build --release -p ftc-python --example core_time
    target/python-venv/bin/python python/benches/measure.py [RUNS]

1. `ftc.simulate` of the paper (60 s, 1 ms RK4, 60,001 samples of 31 signals) against
   the core's in-process `ftc::simulate` of the same document (`core_time`, the wheel's
   build profile), interleaved, RUNS pairs (default 7): the medians and their ratio;
2. the conversions of that full-resolution result: `signals` (the numpy arrays),
   `to_arrow()` (a pyarrow Table through `__arrow_c_stream__`), `to_pandas()`: medians;
3. two Python threads simulating the paper at once against one: the ratio of wall times;
4. `import ftc` in a fresh interpreter, less the interpreter's own start: median;
5. the wheel's size (target/wheels).
"""

import json
import pathlib
import statistics
import subprocess
import sys
import threading
import time

import ftc

ROOT = pathlib.Path(__file__).resolve().parents[2]
CORE_TIME = ROOT / "target" / "release" / "examples" / "core_time"
PAPER = {}


def timed(f, *args):
    t0 = time.perf_counter()
    value = f(*args)
    return time.perf_counter() - t0, value


def simulate_ratio(runs):
    core = subprocess.Popen([str(CORE_TIME)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    py, rs = [], []
    for i in range(runs):
        for side in ("py", "rs") if i % 2 == 0 else ("rs", "py"):
            if side == "py":
                py.append(timed(ftc.simulate, PAPER)[0])
            else:
                core.stdin.write(json.dumps(PAPER) + "\n")
                core.stdin.flush()
                rs.append(float(core.stdout.readline()))
    core.stdin.close()
    core.wait()
    a, b = statistics.median(py), statistics.median(rs)
    print(f"1. ftc.simulate(paper) {a * 1e3:.1f} ms, core in process {b * 1e3:.1f} ms: {a / b:.3f}x "
          f"(median of {runs} interleaved pairs; pairs' ratios {min(x / y for x, y in zip(py, rs)):.3f}-"
          f"{max(x / y for x, y in zip(py, rs)):.3f})")


def conversions(runs):
    result = ftc.simulate(PAPER)
    rows, columns = len(result.time), len(result.signals) + 1
    for name, f in [("signals (numpy)", lambda: result.signals), ("to_arrow()", result.to_arrow),
                    ("to_pandas()", result.to_pandas)]:
        f()
        times = [timed(f)[0] for _ in range(runs * 5)]
        print(f"2. {name} of {rows:,} x {columns}: {statistics.median(times) * 1e6:.0f} us (median of {len(times)})")


def two_threads(runs):
    ratios = []
    for _ in range(max(3, runs // 2)):
        one, _ = timed(ftc.simulate, PAPER)
        threads = [threading.Thread(target=ftc.simulate, args=(PAPER,)) for _ in range(2)]
        t0 = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        ratios.append((time.perf_counter() - t0) / one)
    print(f"3. two threads at once / one: {statistics.median(ratios):.2f}x (median of {len(ratios)}; 1.00 is perfect)")


def import_time(runs):
    def run(code):
        return timed(subprocess.run, [sys.executable, "-c", code])[0]

    bare = statistics.median(run("pass") for _ in range(runs))
    full = statistics.median(run("import ftc") for _ in range(runs))
    print(f"4. import ftc: {(full - bare) * 1e3:.0f} ms (interpreter start {bare * 1e3:.0f} ms excluded; median of {runs})")


def wheel_size():
    for wheel in sorted((ROOT / "target" / "wheels").glob("ftc-*.whl")):
        print(f"5. {wheel.name}: {wheel.stat().st_size:,} B")


def main():
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 7
    if CORE_TIME.is_file():
        simulate_ratio(runs)
    else:
        print(f"1. skipped: no {CORE_TIME} (cargo build --release -p ftc-python --example core_time)")
    conversions(runs)
    two_threads(runs)
    import_time(runs)
    wheel_size()


if __name__ == "__main__":
    main()
