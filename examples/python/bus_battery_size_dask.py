"""The series hybrid bus's fuel economy on CBD14 against its battery size
(parallel strings np) and the EMS's SOC gain, each case a task on a Dask
cluster (here a LocalCluster; pass a scheduler's address to use a real
one). Writes bus_battery_size_dask.png.

    python examples/python/bus_battery_size_dask.py [SCHEDULER_ADDRESS]
"""

import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from dask.distributed import Client, LocalCluster

import rcfsim

HERE = os.path.dirname(os.path.abspath(__file__))
BUS = os.path.join(HERE, "..", "..", "netlists", "series_hybrid_bus.cir")
GRID = {"np": [3, 4, 5, 6, 8, 10], "k_soc": [250e3, 500e3, 1e6]}


def main():
    if len(sys.argv) > 1:
        client = Client(sys.argv[1])
    else:
        client = Client(LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None))
    with client:
        table = rcfsim.distributed.sweep(BUS, grid=GRID, client=client, frame="pandas")
    print(table[["np", "k_soc", "status", "km_per_l", "kwh_per_km_bat"]].to_string(index=False))
    fig, ax = plt.subplots(figsize=(6, 4))
    for k_soc, group in table.groupby("k_soc"):
        ax.plot(group["np"], group["km_per_l"], marker="o", label=f"k_soc = {k_soc:g}")
    ax.axhline(1.91, color="grey", linestyle="--", label="measured, 1.91 km/L")
    ax.set_xlabel("parallel battery strings np")
    ax.set_ylabel("fuel economy (km/L)")
    ax.set_title("Series hybrid bus on CBD14 (Dask)")
    ax.legend()
    fig.tight_layout()
    out = os.path.join(HERE, "bus_battery_size_dask.png")
    fig.savefig(out, dpi=120)
    print("wrote", out)


if __name__ == "__main__":
    main()
