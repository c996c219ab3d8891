#!/usr/bin/env python3
"""The paper's figures (Zhou & Xu 2015, Section 4) from `ftc.simulate`, and a small fault
campaign summarised with pandas.

    pip install ftc matplotlib pandas     # or: pip install -r python/examples/requirements.txt
    python python/examples/paper.py [-o DIR]

writes DIR/simulation-1.png (the UAV under the paper's faults without FTC, the baseline:
V, gamma, chi against the reference models' outputs V_m, gamma_m, chi_m), DIR/simulation-2.png
(the same with the reconfigurable controller, eq. 21), DIR/loe-estimates.png (the
auxiliary system's estimates sigma^ against the true LOE factors, eq. 8-11), and prints
how FTC and the baseline fare over a sweep of the thrust's final LOE factor.
"""

import argparse
import math
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import ftc  # noqa: E402

STATES = [("V", "m/s", 1.0), ("gamma", "deg", 180 / math.pi), ("chi", "deg", 180 / math.pi)]
ACTUATORS = ["T", "n", "mu"]


def tracking(result, title, path):
    """x and x_m of the three states against time."""
    figure, axes = plt.subplots(3, 1, sharex=True, figsize=(7, 7))
    for axis, (name, unit, scale) in zip(axes, STATES):
        axis.plot(result.time, result.signals[name] * scale, label=name)
        axis.plot(result.time, result.signals[f"{name}_m"] * scale, "--", label=f"{name}_m")
        axis.set_ylabel(f"{name} ({unit})")
        axis.legend(loc="best")
    axes[-1].set_xlabel("t (s)")
    figure.suptitle(title)
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)


def estimates(result, path):
    """sigma^ against the true sigma of each actuator."""
    figure, axes = plt.subplots(3, 1, sharex=True, figsize=(7, 7))
    for axis, actuator in zip(axes, ACTUATORS):
        axis.plot(result.time, result.signals[f"sigma_{actuator}"], label=f"sigma_{actuator}")
        axis.plot(result.time, result.signals[f"sigma_hat_{actuator}"], "--", label=f"sigma^_{actuator}")
        axis.set_ylabel(actuator)
        axis.set_ylim(0, 1.1)
        axis.legend(loc="best")
    axes[-1].set_xlabel("t (s)")
    figure.suptitle("Estimates of the actuators' LOE factors (Section 4.2)")
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)


def sweep():
    """FTC and the baseline over the thrust's final LOE factor: a campaign, summarised."""
    spec = {
        "scenario": {"output_interval": 1.0},
        "variations": [
            {"path": "/controller", "values": ["ftc", "baseline"]},
            {"path": "/faults/T/points/2/1", "uniform": [0.3, 0.9]},
        ],
        "samples": 8,
        "seed": 1,
        "success": {"max_rms_error": {"chi": 0.002}},
    }
    frame = ftc.campaign(spec).to_pandas()
    frame["rms_error_chi_deg"] = frame["rms_error_chi"] * 180 / math.pi
    summary = frame.groupby("/controller").agg(
        cases=("index", "size"),
        success_rate=("success", "mean"),
        median_rms_chi_deg=("rms_error_chi_deg", "median"),
        worst_rms_chi_deg=("rms_error_chi_deg", "max"),
    )
    return summary


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("-o", "--output", type=pathlib.Path, default=pathlib.Path("."), help="where the figures go")
    args = parser.parse_args()
    args.output.mkdir(parents=True, exist_ok=True)

    without = ftc.simulate(ftc.scenario("paper", controller="baseline"))
    with_ftc = ftc.simulate(ftc.scenario("paper"))
    tracking(without, "Simulation 1: without FTC (Section 4.1)", args.output / "simulation-1.png")
    tracking(with_ftc, "Simulation 2: with FTC (Section 4.2)", args.output / "simulation-2.png")
    estimates(with_ftc, args.output / "loe-estimates.png")
    for name, result in [("without FTC", without), ("with FTC", with_ftc)]:
        rms = result.metrics["rms_error"]
        print(f"{name}: RMS e_V {rms['V']:.3g} m/s, e_gamma {math.degrees(rms['gamma']):.3g} deg, "
              f"e_chi {math.degrees(rms['chi']):.3g} deg")
    print(sweep().to_string())
    print(f"wrote {args.output}/simulation-1.png, simulation-2.png, loe-estimates.png")


if __name__ == "__main__":
    main()
