"""rcfsim from Python: run, check and sweep decks of the rcfsim solver.

    import rcfsim
    r = rcfsim.run("netlists/series_hybrid_bus.cir", params={"np": 5})
    r["veh.speed"], r.time, r.measures["km_per_l"], r.meta["accepted_steps"]
    table = rcfsim.sweep("netlists/series_hybrid_bus.cir",
                         grid={"np": [3, 4, 5], "k_soc": [250e3, 500e3]})

The work is done in Rust with the interpreter released, so threads run
cases side by side. See docs/python.md.
"""

from __future__ import annotations

import json
import os
import warnings as _warnings
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _rcfsim
from ._rcfsim import DeckError, RcfsimError, SimulationError

__all__ = [
    "run",
    "check",
    "components",
    "sweep",
    "Result",
    "RcfsimError",
    "DeckError",
    "SimulationError",
    "RcfsimWarning",
    "distributed",
]
__version__ = _rcfsim.__version__

PathLike = Union[str, "os.PathLike[str]"]


class RcfsimWarning(UserWarning):
    """What a run noted (a table looked up beyond its range, trapezoidal
    ringing, a derated load): the command line's `warning:` lines."""


def _deck(deck: PathLike, base_dir: Optional[PathLike]) -> Tuple[str, Optional[str]]:
    """(path, text): a deck given as a path, or as its text (it has a line
    break) named by a file in `base_dir` (default: the current directory),
    the base of its relative `.include`s and data files."""
    if isinstance(deck, str) and "\n" in deck:
        base = os.fspath(base_dir) if base_dir is not None else os.getcwd()
        return os.path.join(base, "<text>.cir"), deck
    if base_dir is not None:
        raise ValueError("base_dir is for a deck given as text; a deck file's base is its directory")
    return os.fspath(deck), None


def _params(params: Optional[Mapping[str, Any]]) -> List[Tuple[str, str]]:
    """`{name: value}` as `-p NAME=VALUE` pairs: numbers written exactly
    (repr round-trips a float), strings as expressions."""
    out = []
    for name, value in (params or {}).items():
        if isinstance(value, bool) or not isinstance(value, (int, float, str, np.integer, np.floating)):
            raise TypeError(f"parameter {name!r}: expected a number or an expression string, got {value!r}")
        out.append((str(name), value if isinstance(value, str) else repr(float(value))))
    return out


class Result:
    """The results of a run: every column as a NumPy array (read-only),
    the measures, the meta and the energy ledger."""

    def __init__(self, names: List[str], data: bytes, rows: int, meta: Dict[str, Any]):
        values = np.frombuffer(data, dtype=np.float64).reshape(len(names), rows) if rows else np.empty((len(names), 0))
        self._columns = dict(zip(names, values))
        self.names: List[str] = list(names)
        self.meta: Dict[str, Any] = meta

    @property
    def time(self) -> np.ndarray:
        """The output times (s)."""
        return self._columns["time"]

    @property
    def columns(self) -> List[str]:
        """The column names, `time` first, as in the CSV header."""
        return list(self.names)

    @property
    def measures(self) -> Dict[str, Optional[float]]:
        """The `.meas` values by name; a measure that could not be taken is
        None, its reason in `measure_errors`."""
        return dict(self.meta.get("measures", {}))

    @property
    def measure_errors(self) -> Dict[str, str]:
        return dict(self.meta.get("measure_errors", {}))

    @property
    def energy(self) -> Optional[Dict[str, Any]]:
        """The energy ledger (J), when the run was asked for it
        (`run(..., energy=True)` or `.options energy=1`)."""
        return self.meta.get("energy")

    @property
    def warnings(self) -> List[str]:
        return list(self.meta.get("warnings", []))

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self._columns[name.lower()]
        except KeyError:
            raise KeyError(f"no column {name!r}: the columns are {', '.join(self.names)}") from None

    def __contains__(self, name: str) -> bool:
        return name.lower() in self._columns

    def __len__(self) -> int:
        return len(self.time)

    def __repr__(self) -> str:
        return f"<rcfsim.Result {self.meta.get('title', '')!r}: {len(self)} rows × {len(self.names)} columns>"

    def to_polars(self):
        """The columns as a polars DataFrame (polars must be installed)."""
        import polars as pl

        return pl.DataFrame({n: self._columns[n] for n in self.names})

    def to_pandas(self):
        """The columns as a pandas DataFrame (pandas must be installed)."""
        import pandas as pd

        return pd.DataFrame({n: self._columns[n] for n in self.names})


def run(
    deck: PathLike,
    params: Optional[Mapping[str, Any]] = None,
    step: Optional[float] = None,
    stop: Optional[float] = None,
    tmax: Optional[float] = None,
    method: Optional[str] = None,
    energy: bool = False,
    base_dir: Optional[PathLike] = None,
) -> Result:
    """Run a deck (a path, or the deck's text) as `rcfsim run` does, with
    `-p` overrides `params`, `--step`, `--stop`, `--tmax`, `--method` and
    `--energy`. Raises DeckError for bad input, SimulationError for a failed
    simulation; what the run noted comes as RcfsimWarning."""
    path, text = _deck(deck, base_dir)
    names, data, rows, meta = _rcfsim.run(path, text, _params(params), step, stop, tmax, method, energy)
    result = Result(names, data, rows, json.loads(meta))
    for w in result.warnings:
        _warnings.warn(w, RcfsimWarning, stacklevel=2)
    return result


def check(deck: PathLike, params: Optional[Mapping[str, Any]] = None, base_dir: Optional[PathLike] = None) -> str:
    """Parse, elaborate and check a deck: `rcfsim check`'s summary."""
    path, text = _deck(deck, base_dir)
    return _rcfsim.check(path, text, _params(params))


def components() -> List[Dict[str, Any]]:
    """The component catalogue: every type with its terminals, parameters
    and quantities (`rcfsim components`)."""
    return json.loads(_rcfsim.components())


def _grid(grid: Optional[Mapping[str, Iterable[float]]]) -> List[Tuple[str, List[float]]]:
    out = []
    for name, values in (grid or {}).items():
        vs = [float(v) for v in values]
        if not vs:
            raise ValueError(f"grid {name!r}: expected at least one value")
        out.append((str(name), vs))
    return out


def sweep_table(
    deck: PathLike,
    grid: Optional[Mapping[str, Sequence[float]]] = None,
    params: Optional[Mapping[str, Any]] = None,
    jobs: Optional[int] = None,
    step: Optional[float] = None,
    stop: Optional[float] = None,
    tmax: Optional[float] = None,
    method: Optional[str] = None,
    base_dir: Optional[PathLike] = None,
) -> Dict[str, Any]:
    """The results table of a sweep as the JSON document `rcfsim run
    --format json` writes for `.step`: `parameters`, `measures`, `cases`."""
    path, text = _deck(deck, base_dir)
    return json.loads(_rcfsim.sweep(path, text, _params(params), _grid(grid), jobs, step, stop, tmax, method))


def sweep(
    deck: PathLike,
    grid: Optional[Mapping[str, Sequence[float]]] = None,
    params: Optional[Mapping[str, Any]] = None,
    jobs: Optional[int] = None,
    step: Optional[float] = None,
    stop: Optional[float] = None,
    tmax: Optional[float] = None,
    method: Optional[str] = None,
    base_dir: Optional[PathLike] = None,
    frame: Optional[str] = "auto",
):
    """Run every case of the deck's `.step`s and of `grid` (each entry a
    `.step param NAME LIST …` nested inside them, the last the innermost)
    on `jobs` Rust threads (default every core): the results table, one
    row per case (`case`, the parameters, `status`, `stop_time`, the
    measures, `error`). `frame`: "polars", "pandas", None for a list of
    dicts, or "auto" (polars, else pandas, else the list)."""
    rows = sweep_table(deck, grid, params, jobs, step, stop, tmax, method, base_dir)["cases"]
    return _frame(rows, frame)


def _frame(rows: List[Dict[str, Any]], frame: Optional[str]):
    if frame is None:
        return rows
    if frame in ("auto", "polars"):
        try:
            import polars as pl

            return pl.DataFrame(rows, infer_schema_length=None)
        except ImportError:
            if frame == "polars":
                raise
    if frame in ("auto", "pandas"):
        try:
            import pandas as pd

            return pd.DataFrame(rows)
        except ImportError:
            if frame == "pandas":
                raise
    if frame == "auto":
        return rows
    raise ValueError(f"frame={frame!r}: expected 'auto', 'polars', 'pandas' or None")


from . import distributed  # noqa: E402  (imports neither Dask nor Ray)
