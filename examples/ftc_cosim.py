#!/usr/bin/env python3
"""Fly the paper's scenario with the two FMUs under a Gauss-Seidel master in fmpy.

    cargo run --release -p ftc-fmu                  # writes target/fmu/*.fmu and target/fmu/fmi3/*.fmu
    python examples/ftc_cosim.py [--step 0.001] [--m-max 0.3] [--baseline] [--fmi3] [--plot out.png]
    python examples/ftc_cosim.py --ssp target/fmu/ClosedLoop.ssp [--parameter-set sampled-bounded]

At every communication point t_k the master reads the plant's outputs x_k, sets them
into the controller, reads the control u_k (direct feedthrough), sets it into the
plant, then steps both FMUs over h with their inputs held: exactly what
`ftc simulate --mode sampled` computes in process (`docs/model.md` section 7). The module is
also the master the pytest harness in tests/fmu uses.
"""

import argparse
import contextlib
import importlib.util
import math
import pathlib
import shutil
import sys

import numpy as np
from fmpy import extract
from fmpy.fmi1 import FMICallException
from fmpy.ssp.ssd import find_components, get_connections, read_ssd, read_ssv

ROOT = pathlib.Path(__file__).resolve().parent.parent
FMU_DIR = ROOT / "target" / "fmu"

PLANT_OUTPUTS = ["V", "gamma", "chi"]
CONTROLS = ["T", "n", "mu"]
#: Controller outputs recorded besides the control, named as in `ftc simulate`.
ESTIMATES = ["sigma_hat_T", "sigma_hat_n", "sigma_hat_mu", "V_hat", "gamma_hat", "chi_hat", "m", "V_m", "gamma_m", "chi_m"]
SIGNALS = PLANT_OUTPUTS + CONTROLS + ESTIMATES


def _load_unit():
    """The package's FMU unit (python/ftc/fmi.py), loaded by path: this master runs
    without the package installed."""
    path = ROOT / "python" / "ftc" / "fmi.py"
    spec = importlib.util.spec_from_file_location("ftc_fmi_unit", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.Unit


Unit = _load_unit()


def initialize(plant, controller, start_time=0.0):
    """Initializes both units, the plant's initial outputs propagated to the controller."""
    for unit in (plant, controller):
        unit.start(start_time)
    controller.set_real(controller.vrs(PLANT_OUTPUTS), plant.get(PLANT_OUTPUTS))
    plant.fmu.exitInitializationMode()
    controller.fmu.exitInitializationMode()


def grid(duration, h):
    """Communication points k h, the last one exactly at `duration` (as the core engine)."""
    steps = max(1, math.ceil(duration / h - 1e-9))
    return [k * h if k < steps else duration for k in range(steps + 1)]


class Recording:
    """Samples of every signal at the communication points, and how the run ended."""

    def __init__(self, n):
        self.time = np.full(n, np.nan)
        self.signals = {name: np.full(n, np.nan) for name in SIGNALS}
        self.samples = 0
        self.diverged_at = None

    def push(self, t, values):
        i = self.samples
        self.time[i] = t
        for name, v in zip(SIGNALS, values):
            self.signals[name][i] = v
        self.samples += 1

    def __getitem__(self, name):
        return self.signals[name][: self.samples]


def exchange(plant, controller, plant_vrs, controller_vrs):
    """One Gauss-Seidel exchange at t_k: x_k into the controller, u_k into the plant."""
    x = plant.get_real(plant_vrs["x"])
    controller.set_real(controller_vrs["x"], x)
    outputs = controller.get_real(controller_vrs["outputs"])
    plant.set_real(plant_vrs["u"], outputs[:3])
    return x + outputs


def gauss_seidel(plant, controller, h, duration, on_step=None, first=0):
    """Runs the initialized pair to `duration` with communication step `h`, from
    communication point number `first` (the units' time) on.

    `on_step(k, t)` is called before the units step from t_k (the tests use it to
    save FMU states). A discarded step ends the run with `diverged_at` set to the
    unit's last successful time."""
    points = grid(duration, h)[first:]
    rec = Recording(len(points))
    plant_vrs = {"x": plant.vrs(PLANT_OUTPUTS), "u": plant.vrs(CONTROLS)}
    controller_vrs = {"x": controller.vrs(PLANT_OUTPUTS), "outputs": controller.vrs(CONTROLS + ESTIMATES)}
    for k, t in enumerate(points):
        rec.push(t, exchange(plant, controller, plant_vrs, controller_vrs))
        if k + 1 == len(points):
            break
        if on_step is not None:
            on_step(first + k, t)
        step = points[k + 1] - t
        for unit in (controller, plant):
            try:
                unit.step(t, step)
            except FMICallException:
                rec.diverged_at = unit.last_successful_time()
                return rec
    return rec


def jacobi(plant, controller, h, duration):
    """Runs the initialized pair the way libcosim's fixed-step algorithm does: both
    units step in parallel on the inputs transferred after the previous step, and
    outputs are read right after each step. The controller's step sees the current
    measurement, but the control the plant holds was computed one step earlier."""
    points = grid(duration, h)
    rec = Recording(len(points))
    x_vrs, u_vrs = plant.vrs(PLANT_OUTPUTS), plant.vrs(CONTROLS)
    measured, outputs = controller.vrs(PLANT_OUTPUTS), controller.vrs(CONTROLS + ESTIMATES)
    x, y = plant.get_real(x_vrs), controller.get_real(outputs)
    for k, t in enumerate(points):
        rec.push(t, x + y)
        if k + 1 == len(points):
            break
        controller.set_real(measured, x)
        plant.set_real(u_vrs, y[:3])
        for unit in (controller, plant):
            try:
                unit.step(t, points[k + 1] - t)
            except FMICallException:
                rec.diverged_at = unit.last_successful_time()
                return rec
        x, y = plant.get_real(x_vrs), controller.get_real(outputs)
    return rec


def rms(time, values):
    """The RMS of `values` over time as the core's metrics define it: the trapezoidal
    integral of their square divided by the length of the run."""
    return float(np.sqrt(np.trapezoid(np.square(values), time) / (time[-1] - time[0])))


def tracking_errors(rec):
    """RMS of e = x - x_m over the run (SI units, rad for angles)."""
    time = rec.time[: rec.samples]
    return {axis: rms(time, rec[axis] - rec[axis + "_m"]) for axis in PLANT_OUTPUTS}


def fly(h=0.001, duration=60.0, ftc=True, m_max=0.0, scenario=1, fmu_dir=FMU_DIR, master=gauss_seidel, design=0):
    """The paper's wire-up: both FMUs with `scenario`, one run of `master`; the
    controller's `design` 0 (the paper's) or 1 (robust)."""
    plant = Unit(pathlib.Path(fmu_dir) / "UavPlant.fmu", "plant")
    controller = Unit(pathlib.Path(fmu_dir) / "FtcController.fmu", "controller")
    try:
        plant.set(scenario=scenario)
        controller.set(scenario=scenario, ftc=ftc, m_max=m_max, design=design)
        initialize(plant, controller)
        return master(plant, controller, h, duration)
    finally:
        plant.free()
        controller.free()


#: The wiring the masters above implement, as (start element, connector, end element, connector).
WIRING = {("plant", n, "controller", n) for n in PLANT_OUTPUTS} | {("controller", n, "plant", n) for n in CONTROLS}


def ssp_parameters(parameter_set):
    """An SSP parameter set (fmpy.ssp.ssd.ParameterSet) as typed values by name."""
    typed = {"Real": float, "Integer": int, "Boolean": lambda v: v in ("true", "1")}
    return {p.name: typed[p.type](p.value) for p in parameter_set.parameters}


def fly_ssp(ssp_path, parameter_set=None, h=0.001, duration=60.0, master=gauss_seidel):
    """The system of an SSP (ClosedLoop.ssp) under `master`: the FMUs, the connections and the
    controller's parameter set are read from the archive with fmpy's SSP reader, which validates
    the SSD and every .ssv against the SSP 1.0 schemas. `parameter_set` names a set in the archive's
    resources (`paper`, `sampled-bounded`); None takes the one the SSD binds to the controller.

    fmpy's own `simulate_ssp` cannot run this loop: it sets every input connector to 0.0 before the
    first step, and the controller refuses the measured airspeed V = 0 (docs/fmus.md)."""
    ssd = read_ssd(str(ssp_path))
    components = {c.name: c for c in find_components(ssd.system)}
    wiring = {(a.parent.name, a.name, b.parent.name, b.name) for a, b in get_connections(ssd.system)}
    if wiring != WIRING:
        raise ValueError(f"{ssp_path}: the connections {sorted(wiring)} are not the closed loop {sorted(WIRING)}")
    if parameter_set is None:
        values = components["controller"].parameterBindings[0].parameterValues[0]
    else:
        values = read_ssv(str(ssp_path), resource=f"resources/{parameter_set}.ssv")
    unzip_dir = pathlib.Path(extract(str(ssp_path)))
    plant = Unit(unzip_dir / components["plant"].source, "plant")
    controller = Unit(unzip_dir / components["controller"].source, "controller")
    try:
        controller.set(**ssp_parameters(values))
        initialize(plant, controller)
        return master(plant, controller, h, duration)
    finally:
        plant.free()
        controller.free()
        shutil.rmtree(unzip_dir, ignore_errors=True)


def plot(rec, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(8, 8))
    for ax, (name, scale, unit) in zip(axes, [("V", 1.0, "m/s"), ("gamma", 180 / math.pi, "deg"), ("chi", 180 / math.pi, "deg")]):
        ax.plot(rec.time[: rec.samples], rec[name] * scale, label=name)
        ax.plot(rec.time[: rec.samples], rec[name + "_m"] * scale, "--", label=name + "_m (reference model)")
        ax.set_ylabel(f"{name} ({unit})")
        ax.legend(loc="best")
    axes[-1].set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(path)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--step", type=float, default=0.001, help="communication step (s)")
    parser.add_argument("--duration", type=float, default=60.0)
    parser.add_argument("--m-max", type=float, default=0.0, help="bound on the sliding gain m (0 = unbounded)")
    parser.add_argument("--baseline", action="store_true", help="the baseline controller without FTC")
    parser.add_argument("--robust", action="store_true", help="the controller's robust design (design = 1)")
    parser.add_argument("--jacobi", action="store_true", help="step both units in parallel as libcosim does (one step of delay)")
    parser.add_argument("--ssp", metavar="SSP", help="fly the system of an SSP (target/fmu/ClosedLoop.ssp) with its parameter set")
    parser.add_argument("--parameter-set", help="with --ssp: a parameter set of the archive (paper, sampled-bounded)")
    parser.add_argument("--fmi3", action="store_true", help="the FMI 3.0 archives of target/fmu/fmi3")
    parser.add_argument("--plot", metavar="PNG", help="plot V, gamma, chi against the reference models (needs matplotlib)")
    args = parser.parse_args(argv)
    master = jacobi if args.jacobi else gauss_seidel
    # The FMUs' log messages (fmpy prints them) are diagnostics: standard error, so that
    # standard output carries the run's summary alone.
    with contextlib.redirect_stdout(sys.stderr):
        if args.ssp:
            rec = fly_ssp(args.ssp, args.parameter_set, h=args.step, duration=args.duration, master=master)
        else:
            fmu_dir = FMU_DIR / "fmi3" if args.fmi3 else FMU_DIR
            rec = fly(h=args.step, duration=args.duration, ftc=not args.baseline, m_max=args.m_max, fmu_dir=fmu_dir, master=master, design=int(args.robust))
    errors = tracking_errors(rec)
    status = "completed" if rec.diverged_at is None else f"diverged at t = {rec.diverged_at:.3f} s"
    print(
        f"{status}: RMS e_V {errors['V']:.4g} m/s, e_gamma {math.degrees(errors['gamma']):.4g} deg, "
        f"e_chi {math.degrees(errors['chi']):.4g} deg; sigma_hat at the end "
        f"({rec['sigma_hat_T'][-1]:.3f}, {rec['sigma_hat_n'][-1]:.3f}, {rec['sigma_hat_mu'][-1]:.3f})"
    )
    if args.plot:
        plot(rec, args.plot)
        print(f"wrote {args.plot}")
    return 0 if rec.diverged_at is None else 1


if __name__ == "__main__":
    sys.exit(main())
