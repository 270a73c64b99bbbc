"""Sweeps on a cluster: every case of a sweep a task of a Dask `Client` or
of Ray, the deck and every file it reads sent with it (workers need not
share a file system), the results table gathered in case order and equal
to `rcfsim.sweep`'s.

    from dask.distributed import Client
    table = rcfsim.distributed.sweep(deck, grid={"np": [3, 4, 5]}, client=Client())
    import ray; ray.init()
    table = rcfsim.distributed.sweep(deck, grid={"np": [3, 4, 5]}, client="ray")

Dask and Ray are optional: each is imported only when used.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

from . import _deck, _frame, _grid, _params, _rcfsim

__all__ = ["Bundle", "sweep", "run_case"]


class Bundle:
    """A deck and the files it reads (its `.include`s and data files), as
    bytes under their paths relative to the nearest directory holding them
    all, so that relative references (`../data/cycle.csv`) still resolve
    where the bundle is unpacked. A file named by an absolute path is
    carried too but read on the worker where the deck names it."""

    def __init__(self, deck, params: Optional[Mapping[str, Any]] = None, base_dir=None):
        path, text = _deck(deck, base_dir)
        read = [os.path.abspath(p) for p in _rcfsim.files(path, text, _params(params))]
        anchor = os.path.abspath(path)
        root = os.path.commonpath([os.path.dirname(p) for p in read + [anchor]])
        self.files: Dict[str, bytes] = {}
        for p in read:
            with open(p, "rb") as f:
                self.files[os.path.relpath(p, root)] = f.read()
        self.deck = os.path.relpath(anchor, root)
        #: The directory the names are relative to, on the machine that made it.
        self.origin = root
        self.text: Optional[str] = text
        h = hashlib.sha256((text or "").encode())
        for name in sorted(self.files):
            h.update(name.encode() + b"\0" + self.files[name] + b"\0")
        self.key = h.hexdigest()[:16]

    def __repr__(self) -> str:
        size = sum(map(len, self.files.values()))
        return f"<rcfsim Bundle {self.deck!r}: {len(self.files)} files, {size} bytes>"

    def unpack(self) -> str:
        """Write the files into this process's temporary directory (once per
        bundle and process) and return the deck's path there."""
        root = _unpacked.get(self.key)
        if root is None:
            root = tempfile.mkdtemp(prefix=f"rcfsim-{self.key}-")
            for name, data in self.files.items():
                target = os.path.join(root, name)
                os.makedirs(os.path.dirname(target), exist_ok=True)
                with open(target, "wb") as f:
                    f.write(data)
            _unpacked[self.key] = root
        return os.path.join(root, self.deck)


_unpacked: Dict[str, str] = {}


def run_case(bundle: Bundle, case: int, values: Sequence[Tuple[str, float]], options: Dict[str, Any]) -> Dict[str, Any]:
    """Run case number `case` (its parameters `values`) of a sweep of
    `bundle` here: `{"measures": [...], "row": {...}}`, the row as the whole
    sweep's results table has it."""
    import json

    path = bundle.unpack()
    table = json.loads(
        _rcfsim.case(
            path,
            bundle.text,
            options["params"],
            list(values),
            options["step"],
            options["stop"],
            options["tmax"],
            options["method"],
        )
    )
    row = table["cases"][0]
    row["case"] = case
    if row["error"]:
        # Messages name the files as the user knows them, not their copies.
        row["error"] = row["error"].replace(_unpacked[bundle.key], bundle.origin)
    return {"measures": table["measures"], "row": row}


def _gather(results: List[Dict[str, Any]], names: List[str]) -> List[Dict[str, Any]]:
    """The rows in the table's column order: case, parameters, status,
    stop_time, the measures (of the first case that ran; None in a failed
    case's row), error."""
    measures = next((r["measures"] for r in results if r["measures"]), [])
    rows = []
    for r in results:
        row = r["row"]
        ordered = {"case": row["case"]}
        for n in names:
            ordered[n] = row[n]
        ordered["status"] = row["status"]
        ordered["stop_time"] = row["stop_time"]
        for m in measures:
            ordered[m] = row.get(m)
        ordered["error"] = row["error"]
        rows.append(ordered)
    return rows


def sweep(
    deck,
    grid: Optional[Mapping[str, Sequence[float]]] = None,
    client: Any = None,
    params: Optional[Mapping[str, Any]] = None,
    step: Optional[float] = None,
    stop: Optional[float] = None,
    tmax: Optional[float] = None,
    method: Optional[str] = None,
    base_dir=None,
    frame: Optional[str] = "auto",
):
    """`rcfsim.sweep` with each case a task of `client`: a Dask
    `distributed.Client`, or `"ray"` (Ray, initialised already or here
    with its defaults). The cases are those `rcfsim.sweep` runs (the deck's
    `.step`s with `grid` nested inside), each on one worker thread; the
    table, in case order, equals `rcfsim.sweep`'s."""
    path, text = _deck(deck, base_dir)
    p = _params(params)
    cases = _rcfsim.plan(path, text, p, _grid(grid))
    names = [n for n, _ in cases[0]]
    bundle = Bundle(deck, params, base_dir)
    options = {"params": p, "step": step, "stop": stop, "tmax": tmax, "method": method}
    if client == "ray" or _is_ray(client):
        results = _on_ray(bundle, cases, options)
    elif client is not None and hasattr(client, "submit") and hasattr(client, "gather"):
        results = _on_dask(client, bundle, cases, options)
    else:
        raise TypeError(f"client={client!r}: expected a dask.distributed.Client or 'ray'")
    return _frame(_gather(results, names), frame)


def _is_ray(client) -> bool:
    return getattr(client, "__module__", "").startswith("ray")


def _on_dask(client, bundle: Bundle, cases, options) -> List[Dict[str, Any]]:
    # The bundle once to every worker, then a task per case.
    [shared] = client.scatter([bundle], broadcast=True)
    futures = [
        client.submit(run_case, shared, k + 1, values, options, pure=False) for k, values in enumerate(cases)
    ]
    return client.gather(futures)


def _on_ray(bundle: Bundle, cases, options) -> List[Dict[str, Any]]:
    import ray

    if not ray.is_initialized():
        ray.init()
    shared = ray.put(bundle)
    task = ray.remote(num_cpus=1)(run_case)
    return ray.get([task.remote(shared, k + 1, values, options) for k, values in enumerate(cases)])
