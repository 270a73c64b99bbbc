"""The series hybrid bus's fuel economy on CBD14 against its battery size
(parallel strings np) and the EMS's SOC gain, each case a Ray task (a local
Ray here; set RAY_ADDRESS or pass an address to join a cluster). Writes
bus_battery_size_ray.png.

    python examples/python/bus_battery_size_ray.py [RAY_ADDRESS]
"""

import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import ray

import rcfsim

HERE = os.path.dirname(os.path.abspath(__file__))
BUS = os.path.join(HERE, "..", "..", "netlists", "series_hybrid_bus.cir")
GRID = {"np": [3, 4, 5, 6, 8, 10], "k_soc": [250e3, 500e3, 1e6]}


def main():
    ray.init(address=sys.argv[1] if len(sys.argv) > 1 else None, include_dashboard=False)
    try:
        rows = rcfsim.distributed.sweep(BUS, grid=GRID, client="ray", frame=None)
    finally:
        ray.shutdown()
    fig, ax = plt.subplots(figsize=(6, 4))
    for k_soc in GRID["k_soc"]:
        pts = [(r["np"], r["km_per_l"]) for r in rows if r["k_soc"] == k_soc and r["status"] != "failed"]
        ax.plot(*zip(*pts), marker="s", label=f"k_soc = {k_soc:g}")
        for n, v in pts:
            print(f"np = {n:g}, k_soc = {k_soc:g}: {v:.3f} km/L")
    ax.axhline(1.91, color="grey", linestyle="--", label="measured, 1.91 km/L")
    ax.set_xlabel("parallel battery strings np")
    ax.set_ylabel("fuel economy (km/L)")
    ax.set_title("Series hybrid bus on CBD14 (Ray)")
    ax.legend()
    fig.tight_layout()
    out = os.path.join(HERE, "bus_battery_size_ray.png")
    fig.savefig(out, dpi=120)
    print("wrote", out)


if __name__ == "__main__":
    main()
