"""Sweeps on Dask and Ray: every case a task, the deck's files carried with
it, the table equal to rcfsim.sweep's (the same rows, each computed by the
same Rust code from the same files)."""

import os

import numpy as np
import pytest

import rcfsim
from rcfsim.distributed import Bundle

BUS = "netlists/series_hybrid_bus.cir"
# 20 cases of the flagship on CBD14: 5 battery sizes × 4 SOC gains.
GRID = {"np": [3, 4, 5, 6, 8], "k_soc": [250e3, 500e3, 750e3, 1e6]}


def test_a_bundle_carries_every_file_and_runs_elsewhere(root):
    b = Bundle(root / BUS)
    assert os.path.join(b.origin, b.deck) == str(root / BUS)
    # The deck, its include and every data file the two name (the engine,
    # motor and generator maps, the battery's tables, the cycle), each the
    # bytes on disk.
    assert any(n.endswith("powertrain.inc") for n in b.files)
    assert sum(n.endswith(".csv") for n in b.files) >= 5, sorted(b.files)
    for n, data in b.files.items():
        with open(os.path.join(b.origin, n), "rb") as f:
            assert f.read() == data, n
    # Unpacked in a temporary directory, the deck runs as the original.
    here = b.unpack()
    assert not os.path.abspath(here).startswith(str(root))
    a, o = rcfsim.run(here, stop=60), rcfsim.run(root / BUS, stop=60)
    assert a.columns == o.columns and all(np.array_equal(a[n], o[n]) for n in a.columns)


@pytest.fixture(scope="module")
def local(root):
    return rcfsim.sweep(root / BUS, grid=GRID, frame=None)


def test_dask_local_cluster_gives_the_local_table(root, local):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        with distributed.Client(c) as client:
            rows = rcfsim.distributed.sweep(root / BUS, grid=GRID, client=client, frame=None)
    assert len(rows) == 20 and rows == local


def test_ray_gives_the_local_table(root, local):
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        rows = rcfsim.distributed.sweep(root / BUS, grid=GRID, client="ray", frame=None)
    finally:
        ray.shutdown()
    assert len(rows) == 20 and rows == local


def test_a_failed_case_on_a_cluster_is_its_row(root):
    distributed = pytest.importorskip("distributed")
    grid = {"np": [0, 4]}
    with distributed.Client(processes=False, n_workers=1, threads_per_worker=2, dashboard_address=None) as client:
        rows = rcfsim.distributed.sweep(root / BUS, grid=grid, client=client, stop=30, frame=None)
    assert rows == rcfsim.sweep(root / BUS, grid=grid, stop=30, frame=None)
    assert [r["status"] for r in rows] == ["failed", "ok"]
