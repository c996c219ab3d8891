"""The benchmark scorecard (the published suite, benchmarks/suite-v2.json) of the core's
designs, or of any controller FMU: `ftc.benchmark` and the console command `ftc-score`.

    ftc-score CONTROLLER.fmu [--parameter NAME=VALUE ...] [--reduced] [--case NAME ...] -o DIR
    ftc-score --design robust [--reduced] -o DIR

writes DIR/report.json, DIR/report.md and DIR/report.html, the report `ftc benchmark`
writes for our designs. The controller (FMI 2.0 or 3.0, Co-Simulation) needs inputs
`V gamma chi` and outputs `T n mu`; it gets `r_V r_gamma r_chi` when it has them (else it
must carry the mission's reference itself), and its `sigma_hat_T sigma_hat_n sigma_hat_mu`
(Real) and fault flags `fault_T fault_n fault_mu` (Boolean) are scored when present. A
parameter `scenario` (ours: 1 = the paper's built-in references) is set to 0 unless given.

How: the core writes each flight's inputs on its communication grid (the true LOE
factors, the disturbance, the mission's reference, the measurement noise, the actuator
and sensor biases) and the actuators' stuck times, as `ftc benchmark --inputs` does.
This master flies the package's `UavPlant` FMU (of the controller's FMI version,
`scenario = 0`, `saturate` and `stuck_*`/`stuck_*_at` as the case says) with the
controller as `ftc benchmark` flies the two units (Gauss-Seidel: at t_k set sigma_k, w_k
and the biases `bias_*` into the plant, its `V_meas gamma_meas chi_meas` (the state plus
the sensor biases) plus the noise and r_k into the controller, u_k into the plant, then
step the controller and the plant over the step with their inputs held; both start from
the true initial state), writes each flight as an Arrow stream, and the core scores them
with its scorecard (`ftc benchmark --flights`). For our FtcController the report equals
the core's to rounding. A plant FMU without the fault kinds of suite version 2 (stuck
actuators, actuator and sensor biases) flies the other cases; a case that needs them is
refused, by name.

Flying an FMU needs fmpy and pyarrow (`pip install ftc[fmu]`).
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
import tempfile
from typing import Any, Dict, Iterable, List, Optional, Sequence, Union

from . import _ftc

MEASURED = ["V", "gamma", "chi"]
REFERENCES = ["r_V", "r_gamma", "r_chi"]
COMMANDS = ["T", "n", "mu"]
ESTIMATES = ["sigma_hat_T", "sigma_hat_n", "sigma_hat_mu"]
FLAGS = ["fault_T", "fault_n", "fault_mu"]
PLANT_INPUTS = ["sigma_T", "sigma_n", "sigma_mu", "w_V", "w_gamma", "w_chi"]
ACTUATOR_BIASES = ["bias_T", "bias_n", "bias_mu"]
SENSOR_BIASES = ["bias_V", "bias_gamma", "bias_chi"]
MEASURED_BY_PLANT = ["V_meas", "gamma_meas", "chi_meas"]


def stuck_parameters(flight):
    """The plant's `stuck_X`/`stuck_X_at` parameters for the flight's stuck times."""
    values = {}
    for actuator, at in flight.get("stuck_at", {}).items():
        if at is not None:
            values[f"stuck_{actuator}"] = True
            values[f"stuck_{actuator}_at"] = at
    return values


def plant_needs(flight, inputs):
    """The plant FMU variables the flight's fault kinds need (none for a case of suite version 1)."""
    import numpy as np

    needs = list(stuck_parameters(flight))
    if any(np.any(inputs[n] != 0.0) for n in ACTUATOR_BIASES):
        needs += ACTUATOR_BIASES
    if any(np.any(inputs[n] != 0.0) for n in SENSOR_BIASES):
        needs += SENSOR_BIASES + MEASURED_BY_PLANT
    return needs


def _designs(design: Union[str, Sequence[str]]) -> List[str]:
    if isinstance(design, str):
        return ["paper", "robust", "baseline"] if design == "all" else [design]
    return list(design)


def benchmark(
    controller: Union[str, os.PathLike, None] = None,
    reduced: bool = False,
    design: Union[str, Sequence[str]] = "all",
    cases: Iterable[str] = (),
    output: Union[str, os.PathLike, None] = None,
    parameters: Optional[Dict[str, Any]] = None,
    plant: Union[str, os.PathLike, None] = None,
    name: Optional[str] = None,
    threads: Optional[int] = None,
    progress: bool = True,
) -> Dict[str, Any]:
    """The scorecard of the benchmark suite, as a dict (the `report.json` of `ftc benchmark`).

    Without `controller`: the core's designs (`design`: "paper", "robust", "baseline", a
    list of them, or "all") flown in process on `threads` threads. With `controller` (the
    path of a controller FMU): that FMU flown with the plant FMU (default the package's
    `UavPlant` of the controller's FMI version), `parameters` set on the controller, and
    named `name` in the report (default its model name). `reduced` flies the first flights
    of each case only, `cases` picks cases by name (default all). With `output`, the
    report is also written there as report.json, report.md and report.html.
    """
    cases = list(cases)
    out = None if output is None else str(pathlib.Path(output))
    if controller is None:
        from . import _reporter

        report = _reporter(progress, "flights")
        return json.loads(_ftc.fly_designs(_designs(design), reduced, cases, threads, out, report))
    return _score_fmu(pathlib.Path(controller), reduced, cases, out, dict(parameters or {}), plant, name, progress)


def typed(unit, name, text):
    """The value of parameter `name` of `unit` from its text, by the variable's type."""
    if name not in unit.variables:
        raise ValueError(f"the controller has no variable `{name}`")
    kind = unit.variables[name].type
    if kind in ("Real", "Float64"):
        return float(text)
    if kind in ("Integer", "Int32"):
        return int(text)
    if kind == "Boolean":
        if text.lower() not in ("true", "false", "1", "0"):
            raise ValueError(f"`{name}` is Boolean: give true or false, not `{text}`")
        return text.lower() in ("true", "1")
    raise ValueError(f"`{name}` is of type {kind}, which --parameter does not set")


def read_inputs(path):
    import pyarrow as pa

    with pa.OSFile(str(path), "rb") as f:
        table = pa.ipc.open_stream(f).read_all()
    return {name: table.column(name).to_numpy() for name in table.column_names}


def fly(flight, inputs, controller_path, plant_path, parameters):
    """Flies one flight; returns the recorded columns and where a step failed (or None)."""
    import numpy as np
    from fmpy.fmi1 import FMICallException

    from .fmi import Unit

    plant = Unit(plant_path, "plant")
    controller = Unit(controller_path, "controller")
    try:
        missing = [n for n in MEASURED + COMMANDS if n not in controller.variables]
        if missing:
            raise ValueError(f"{controller_path} lacks the variables {missing}")
        initial = flight["initial"]
        plant.set(scenario=0, saturate=flight["saturate"], step=flight["step"],
                  V0=initial["V"], gamma0=initial["gamma"], chi0=initial["chi"], **stuck_parameters(flight))
        # The fault kinds of suite version 2, when the plant has them (else the case needs none: see `plant_needs`).
        biased = all(n in plant.variables for n in ACTUATOR_BIASES + SENSOR_BIASES + MEASURED_BY_PLANT)
        given = dict(parameters)
        if "scenario" in controller.variables and "scenario" not in given:
            given["scenario"] = 0
        controller.set(**{name: typed(controller, name, str(value)) for name, value in given.items()})
        has_r = all(n in controller.variables for n in REFERENCES)
        has_estimates = all(n in controller.variables for n in ESTIMATES)
        has_flags = all(n in controller.variables for n in FLAGS)
        for unit in (plant, controller):
            unit.start(0.0)
        controller.set_real(controller.vrs(MEASURED), plant.get(MEASURED))
        if has_r:
            controller.set_real(controller.vrs(REFERENCES), [inputs[n][0] for n in ("r_V", "r_gamma", "r_chi")])
        plant.fmu.exitInitializationMode()
        controller.fmu.exitInitializationMode()

        time = inputs["time"]
        rows = len(time)
        driven = PLANT_INPUTS + (ACTUATOR_BIASES + SENSOR_BIASES if biased else [])
        exogenous = np.column_stack([inputs[n] for n in driven])
        noise = np.column_stack([inputs[n] for n in ("noise_V", "noise_gamma", "noise_chi")])
        reference = np.column_stack([inputs[n] for n in ("r_V", "r_gamma", "r_chi")])
        outputs = COMMANDS + (ESTIMATES if has_estimates else [])
        flags = FLAGS if has_flags else []
        columns = {name: np.full(rows, np.nan) for name in ["time"] + MEASURED + outputs + PLANT_INPUTS[:3] + flags}
        vr = {
            "plant_in": plant.vrs(driven), "plant_x": plant.vrs(MEASURED), "plant_u": plant.vrs(COMMANDS),
            "plant_meas": plant.vrs(MEASURED_BY_PLANT if biased else MEASURED),
            "measured": controller.vrs(MEASURED), "r": controller.vrs(REFERENCES) if has_r else None,
            "outputs": controller.vrs(outputs), "flags": controller.vrs(flags),
        }
        done, diverged_at = 0, None
        for k in range(rows):
            t = float(time[k])
            plant.set_real(vr["plant_in"], exogenous[k].tolist())
            x = plant.get_real(vr["plant_x"])
            measured = plant.get_real(vr["plant_meas"])
            controller.set_real(vr["measured"], [measured[i] + noise[k, i] for i in range(3)])
            if has_r:
                controller.set_real(vr["r"], reference[k].tolist())
            try:
                y = controller.get_real(vr["outputs"])
                raised = controller.fmu.getBoolean(vr["flags"]) if has_flags else []
            except FMICallException:
                # The controller cannot give finite commands for this measurement (an
                # Error, after which the instance answers nothing more): the flight ends at t.
                diverged_at = t
                break
            plant.set_real(vr["plant_u"], y[:3])
            columns["time"][k] = t
            for name, v in zip(MEASURED, x):
                columns[name][k] = v
            for name, v in zip(outputs, y):
                columns[name][k] = v
            for name, v in zip(flags, raised):
                columns[name][k] = 1.0 if v else 0.0
            for i, name in enumerate(PLANT_INPUTS[:3]):
                columns[name][k] = exogenous[k, i]
            done = k + 1
            if k + 1 == rows:
                break
            h = float(time[k + 1]) - t
            try:
                controller.step(t, h)
            except FMICallException:
                diverged_at = controller.last_successful_time()
                break
            try:
                plant.step(t, h)
            except FMICallException:
                diverged_at = plant.last_successful_time()
                break
        return {name: values[:done] for name, values in columns.items()}, diverged_at
    finally:
        plant.free()
        controller.free()


def write_flight(path, columns, diverged_at):
    import pyarrow as pa

    metadata = {} if diverged_at is None else {"diverged_at": repr(float(diverged_at))}
    table = pa.table({name: pa.array(values, type=pa.float64()) for name, values in columns.items()})
    table = table.replace_schema_metadata(metadata)
    with pa.OSFile(str(path), "wb") as f, pa.ipc.new_stream(f, table.schema) as writer:
        writer.write_table(table)


def _score_fmu(controller, reduced, cases, output, parameters, plant_path, name, progress):
    """Flies the controller FMU on the suite's flights and scores it (see the module)."""
    from . import fmu
    from .fmi import Unit

    probe = Unit(controller, "probe")
    try:
        name = name or probe.description.modelName
        fmi3 = probe.fmi3
        given = [(pname, typed(probe, pname, str(value))) for pname, value in parameters.items()]
    finally:
        probe.free()
    plant_path = pathlib.Path(plant_path) if plant_path else fmu("UavPlant", "3.0" if fmi3 else "2.0")
    with tempfile.TemporaryDirectory(prefix="ftc-score-") as work:
        work = pathlib.Path(work)
        manifest = json.loads(_ftc.write_inputs(reduced, cases, str(work)))
        inputs = [read_inputs(work / flight["inputs"]) for flight in manifest["flights"]]
        plant = Unit(plant_path, "probe")
        try:
            refused = {}
            for flight, flown in zip(manifest["flights"], inputs):
                missing = [n for n in plant_needs(flight, flown) if n not in plant.variables]
                if missing:
                    refused.setdefault(flight["case"], missing)
        finally:
            plant.free()
        if refused:
            listed = "; ".join(f"case `{case}` needs {missing}" for case, missing in refused.items())
            raise ValueError(f"the plant FMU {plant_path} lacks the fault kinds of suite {manifest['suite']}: "
                             f"{listed}. Use a plant FMU that has them, or leave these cases out with --case")
        flights_dir = work / "flights"
        flights_dir.mkdir()
        for i, flight in enumerate(manifest["flights"]):
            columns, diverged_at = fly(flight, inputs[i], controller, plant_path, given)
            write_flight(flights_dir / flight["flight"], columns, diverged_at)
            if progress:
                status = "completed" if diverged_at is None else f"diverged at {diverged_at:.3f} s"
                print(f"[{i + 1}/{len(manifest['flights'])}] {flight['case']} #{flight['index']}: {status}", file=sys.stderr)
        return json.loads(_ftc.score_flights(str(flights_dir), name, reduced, cases, output))


def main(argv: Optional[Sequence[str]] = None) -> int:
    """The console command `ftc-score`."""
    parser = argparse.ArgumentParser(prog="ftc-score", description=__doc__.split("\n\n")[0])
    parser.add_argument("controller", type=pathlib.Path, nargs="?",
                        help="the controller FMU (FMI 2.0 or 3.0, Co-Simulation); without it, the core's designs")
    parser.add_argument("--design", choices=["paper", "robust", "baseline", "all"], default="all",
                        help="without a controller: the core's design(s) to fly")
    parser.add_argument("--parameter", action="append", default=[], metavar="NAME=VALUE",
                        help="set a parameter of the controller (repeatable)")
    parser.add_argument("--reduced", action="store_true", help="the reduced suite (the first flights of each case)")
    parser.add_argument("--case", action="append", default=[], metavar="NAME", help="only this case (repeatable)")
    parser.add_argument("--plant", type=pathlib.Path,
                        help="the UavPlant FMU (default the package's, of the controller's FMI version)")
    parser.add_argument("--name", help="the controller's name in the report (default the FMU's model name)")
    parser.add_argument("--threads", type=int, help="without a controller: worker threads (default one per core)")
    parser.add_argument("--quiet", action="store_true", help="no progress")
    parser.add_argument("-o", "--output", type=pathlib.Path, required=True, help="the directory to write the report to")
    args = parser.parse_args(argv)

    parameters = {}
    for item in args.parameter:
        pname, sep, value = item.partition("=")
        if not sep or not pname:
            parser.error(f"--parameter takes NAME=VALUE, not `{item}`")
        parameters[pname] = value
    if args.controller is None and parameters:
        parser.error("--parameter needs a controller FMU")
    try:
        report = benchmark(args.controller, reduced=args.reduced, design=args.design, cases=args.case,
                           output=args.output, parameters=parameters, plant=args.plant, name=args.name,
                           threads=args.threads, progress=not args.quiet)
    except ValueError as e:
        raise SystemExit(f"ftc-score: {e}")
    for design, scored in report["designs"].items():
        print(f"{design}: {100 * scored['success_rate']:.1f} % of {scored['flights']} flights successful, "
              f"{scored['cases_passed']} of {len(scored['cases'])} cases passed", file=sys.stderr)
    print(f"wrote {args.output}/report.{{json,md,html}}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
