"""Robust fault-tolerant control for non-affine plants (Zhou & Xu 2015), from Python.

The core of the `ftc` project as a package: the named scenarios and the scenario
documents (`presets`, `plants`, `scenario`), closed-loop runs (`simulate`: numpy arrays
of the computed columns, an Arrow table and a pandas frame of them), fault campaigns
on a Rust thread pool (`campaign`), the benchmark scorecard (`benchmark`, and the
console command `ftc-score`), and the project's FMUs, every platform's binary inside
(`fmu`). A scenario or campaign the core rejects raises `ScenarioError`, whose
`pointer` is the JSON Pointer of the field.

    >>> import ftc
    >>> result = ftc.simulate(ftc.scenario("paper", controller="baseline"))
    >>> result.status, result.metrics["rms_error"]["chi"]
"""

from __future__ import annotations

import json
import pathlib
import sys
from typing import Any, Callable, Dict, Iterable, Mapping, Optional, Union

from . import _ftc
from ._ftc import CampaignResult, Result, ScenarioError
from .score import benchmark

__all__ = [
    "CampaignResult",
    "Result",
    "ScenarioError",
    "benchmark",
    "campaign",
    "fmu",
    "fmus",
    "plants",
    "presets",
    "scenario",
    "simulate",
]

#: A scenario or campaign document: a mapping (JSON-like values), or its JSON text.
Document = Union[Mapping[str, Any], str]

_FMUS = pathlib.Path(__file__).resolve().parent / "fmus"
_FMI = {"2.0": "fmi2", "3.0": "fmi3"}


def _text(document: Optional[Document]) -> str:
    """The JSON text of a document (floats as their shortest round-trip form, NaN refused)."""
    if document is None:
        return "{}"
    if isinstance(document, str):
        return document
    return json.dumps(document, allow_nan=False)


def presets() -> Dict[str, str]:
    """The named scenarios the core knows: name to description (`ftc presets`)."""
    return dict(_ftc.presets())


def plants() -> Dict[str, str]:
    """The plants a scenario can fly: name to description."""
    return dict(_ftc.plants())


def scenario(preset: str = "paper", **overrides: Any) -> Dict[str, Any]:
    """The complete scenario document of `preset` with `overrides` merged over it.

    Merged as `ftc simulate --scenario` merges a document over its preset: a top-level
    key replaces the preset's, the sections (`plant`, `initial`, `gains`, `reference`,
    `faults`, `disturbance`, `noise`, `actuator_faults`, `sensor_faults`) merge key by
    key. The result is validated; a field the core rejects raises `ScenarioError`.

        >>> ftc.scenario("paper", controller="baseline", gains={"m_max": 0.3})["gains"]["m_max"]
        0.3
    """
    return json.loads(_ftc.complete(_text({"preset": preset, **overrides})))


def simulate(scenario: Optional[Document] = None) -> Result:
    """Runs one closed loop, as `ftc simulate` runs the same document.

    `scenario` is a scenario document (a dict such as `ftc.scenario(...)` returns, any
    part of one, or its JSON text; None is the paper's scenario), merged over its preset.
    The run releases the interpreter, so threads simulate in parallel. Returns a
    `Result`: `status`, `metrics`, `signals` (numpy arrays that own the computed columns),
    `to_arrow()`, `to_pandas()`; bit for bit the JSON result of `ftc simulate`.
    """
    return _ftc.simulate(_text(scenario))


def _reporter(
    progress: Union[bool, Callable[[int, int], Any]], unit: str = "cases"
) -> Optional[Callable[[int, int], Any]]:
    """What `campaign` calls with (done, total): tqdm's bar where installed, else one line on stderr."""
    if callable(progress):
        return progress
    if not progress:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        tqdm = None
    state: Dict[str, Any] = {}

    def report(done: int, total: int) -> None:
        if tqdm is not None:
            bar = state.get("bar") or state.setdefault("bar", tqdm(total=total, unit=unit[:-1]))
            bar.update(done - bar.n)
            if done == total:
                bar.close()
        else:
            end = "\n" if done == total else ""
            print(f"\r{done}/{total} {unit}", end=end, file=sys.stderr, flush=True)

    def close() -> None:
        if "bar" in state:
            state["bar"].close()
        elif tqdm is None:
            print(file=sys.stderr)

    report.close = close  # type: ignore[attr-defined]
    return report


def campaign(
    spec: Document,
    threads: Optional[int] = None,
    progress: Union[bool, Callable[[int, int], Any]] = True,
) -> CampaignResult:
    """Runs a fault campaign, as `ftc campaign --spec` runs the same document.

    `spec` is a campaign document (`scenario`, `variations`, `samples`, `seed`,
    `success`). The cases run on `threads` Rust threads (one per core when None) with
    the interpreter released; `progress` shows a bar (tqdm where installed, else a
    line on stderr), or is a callable given `(done, total)`. Ctrl-C stops new cases from
    starting within a second (those in flight finish) and returns what was flown, with
    `cancelled` set. The `CampaignResult` holds the cases and aggregates of
    `ftc campaign` (`to_dict()`, `to_csv()`, `table()`, `to_pandas()`).
    """
    report = _reporter(progress)
    result = _ftc.campaign(_text(spec), threads, report)
    if report is not None and result.cancelled and hasattr(report, "close"):
        report.close()  # type: ignore[attr-defined]
    return result


def fmus(fmi: str = "2.0") -> Iterable[str]:
    """The names of the FMUs packaged with this installation for FMI `fmi` ("2.0" or "3.0")."""
    return sorted(p.stem for p in (_FMUS / _fmi_folder(fmi)).glob("*.fmu"))


def _fmi_folder(fmi: str) -> str:
    if fmi not in _FMI:
        raise ValueError(f"fmi must be one of {', '.join(_FMI)}, not {fmi!r}")
    return _FMI[fmi]


def fmu(name: str, fmi: str = "2.0") -> pathlib.Path:
    """The path of the packaged FMU `name` (e.g. "FtcController", "UavPlant") for FMI `fmi`.

    The archives are inside the package, each with the Linux, Windows and macOS binaries,
    so that `fmpy.simulate_fmu(ftc.fmu("FtcController"))` works right after installing.
    """
    path = _FMUS / _fmi_folder(fmi) / f"{name}.fmu"
    if not path.is_file():
        known = ", ".join(fmus(fmi)) or "none: this build of the package carries no FMUs"
        raise ValueError(f"no packaged FMU {name!r} for FMI {fmi}; packaged: {known}")
    return path
