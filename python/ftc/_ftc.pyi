"""The native module of `ftc` (PyO3, abi3): documents cross as JSON text."""

from typing import Any, Callable, Dict, List, Optional, Tuple

import numpy as np
import numpy.typing as npt

class ScenarioError(ValueError):
    """A rejected scenario or campaign: `pointer` is the JSON Pointer of the offending
    field ("" for the whole document), `message` says why; str() is the CLI's message."""

    pointer: str
    message: str

class Result:
    """The outcome of one closed-loop run, as `ftc simulate` writes it."""

    @property
    def status(self) -> str:
        """"completed" or "diverged"."""
    @property
    def diverged_at(self) -> Optional[float]:
        """Time at which the run stopped when it diverged (s), else None."""
    @property
    def message(self) -> Optional[str]:
        """Why it diverged, else None."""
    @property
    def time(self) -> npt.NDArray[np.float64]:
        """The sample times (s), a read-only float64 array."""
    @property
    def signals(self) -> Dict[str, npt.NDArray[np.float64]]:
        """Every signal by name, in the core's column order: read-only float64 arrays
        that own the computed columns (no copy)."""
    @property
    def units(self) -> Dict[str, str]:
        """The unit of `time` and of every signal."""
    @property
    def metrics(self) -> Dict[str, Any]:
        """The metrics of the run (the JSON result's `metrics`)."""
    @property
    def solver_stats(self) -> Dict[str, Any]:
        """The integration's step counts (the JSON result's `solver_stats`)."""
    def __arrow_c_stream__(self, requested_schema: Optional[object] = None) -> object:
        """The Arrow PyCapsule interface: `time` and every signal, one record batch, no copy."""
    def to_arrow(self) -> Any:
        """The columns as a `pyarrow.Table` (no copy); the schema's metadata carries the
        units and the run's summary. Needs pyarrow."""
    def to_pandas(self) -> Any:
        """`time` and every signal as a `pandas.DataFrame`; `attrs` hold the units and
        the metrics. Needs pandas."""

class CampaignResult:
    """The cases of a campaign and their aggregates, as `ftc campaign` writes them."""

    @property
    def total(self) -> int:
        """Cases in the campaign (all of them, flown or not)."""
    @property
    def cancelled(self) -> bool:
        """Whether Ctrl-C stopped the campaign before every case had flown."""
    @property
    def aggregates(self) -> Dict[str, Any]:
        """The aggregates over the flown cases."""
    @property
    def cases(self) -> List[Dict[str, Any]]:
        """The flown cases by index: parameters, status, success and metrics."""
    def to_dict(self) -> Dict[str, Any]:
        """The JSON document of `ftc campaign`: `total`, `aggregates`, `cases`."""
    def to_csv(self) -> str:
        """The per-case table of `ftc campaign --format csv`, as CSV text."""
    def table(self) -> Dict[str, List[Any]]:
        """The per-case table as columns: name to one entry per case (None where none)."""
    def to_pandas(self) -> Any:
        """The per-case table as a `pandas.DataFrame`. Needs pandas."""
    def __len__(self) -> int: ...

def presets() -> List[Tuple[str, str]]: ...
def plants() -> List[Tuple[str, str]]: ...
def complete(text: str) -> str: ...
def simulate(text: str) -> Result: ...
def campaign(
    text: str, threads: Optional[int] = None, progress: Optional[Callable[[int, int], Any]] = None
) -> CampaignResult: ...
def fly_designs(
    designs: List[str],
    reduced: bool,
    cases: List[str],
    threads: Optional[int] = None,
    output: Optional[str] = None,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> str: ...
def write_inputs(reduced: bool, cases: List[str], dir: str) -> str: ...
def score_flights(dir: str, name: str, reduced: bool, cases: List[str], output: Optional[str] = None) -> str: ...
