"""Cases per second of a 16-case bus sweep (4 battery sizes × 4 SOC gains,
CBD14 at the deck's 10 ms step) through each layer (docs/performance.md):
the command line (`--step-param`, -j 2), rcfsim.sweep (2 Rust threads),
Dask (a LocalCluster of 2 single-threaded worker processes) and Ray
(num_cpus=2). Each timed twice after a warm-up; the best is printed.

    target/venv/bin/python benches/python/layers.py   # from the repository root, after tools/test.sh
"""

import os
import subprocess
import sys
import tempfile
import time
import warnings

import rcfsim

warnings.simplefilter("ignore", rcfsim.RcfsimWarning)
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUS = os.path.join(ROOT, "netlists", "series_hybrid_bus.cir")
GRID = {"np": [3, 4, 5, 8], "k_soc": [250e3, 500e3, 750e3, 1e6]}
N = 16


def best(fn, tries=2):
    fn()  # warm-up: caches, worker start, the bundle unpacked
    times = []
    for _ in range(tries):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def cli():
    exe = os.path.join(ROOT, "target", "release", "rcfsim")
    with tempfile.TemporaryDirectory() as d:
        subprocess.run(
            [exe, "run", BUS, "--step-param", "np=3,4,5,8", "--step-param", "k_soc=250e3,500e3,750e3,1e6",
             "-j", "2", "--quiet", "--results", os.path.join(d, "r.csv")],
            check=True,
        )


def local():
    rcfsim.sweep(BUS, grid=GRID, jobs=2, frame=None)


def main():
    rows = [("command line, -j 2", best(cli)), ("rcfsim.sweep, jobs=2", best(local))]
    import distributed

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        with distributed.Client(c) as client:
            rows.append(("Dask LocalCluster, 2 workers", best(lambda: rcfsim.distributed.sweep(BUS, GRID, client, frame=None))))
    import ray

    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        rows.append(("Ray, num_cpus=2", best(lambda: rcfsim.distributed.sweep(BUS, GRID, "ray", frame=None))))
    finally:
        ray.shutdown()
    print(f"{N}-case bus sweep (CBD14, 10 ms), best of 2 after a warm-up; {os.cpu_count()} CPUs")
    print("| layer | wall time | cases/s |")
    print("| --- | --- | --- |")
    for name, t in rows:
        print(f"| {name} | {t:.2f} s | {N / t:.2f} |")


if __name__ == "__main__":
    sys.exit(main())
