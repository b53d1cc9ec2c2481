"""A design sweep of the paper's robot on a local Dask cluster: 1,000 designs (middle
segment length × Ecoflex stiffness × MRM-1 magnet height), each run through the paper's
reprogramming sequence with the pcc model, judged by the tip angle range, whether the
modules stay attached in step 3 and the number of events; the best designs are plotted.

    python examples/python/dask_sweep.py [--designs 1000] [--workers 2] [--out DIR]
"""

import argparse
import pathlib
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from distributed import Client, LocalCluster  # noqa: E402

import rmcr  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--designs", type=int, default=1000, help="about this many (a cube of n³ designs)")
parser.add_argument("--workers", type=int, default=2, help="Dask worker processes")
parser.add_argument("--out", default="target/python-examples", type=pathlib.Path)
args = parser.parse_args()

n = max(1, round(args.designs ** (1 / 3)))
vary = {
    "Segment-2.length_mm": np.linspace(18.0, 34.0, n).tolist(),
    "ecoflex-00-30.youngs_modulus_mpa": np.linspace(0.06, 0.14, n).tolist(),
    "MRM-1.magnet_height_mm": np.linspace(2.0, 5.0, n).tolist(),
}
metrics = ["tip_angle_range_deg", "attached_in_step_3", "events", "min_module_gap_mm"]

if __name__ == "__main__":
    with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        t = time.perf_counter()
        results = rmcr.sweep(rmcr.Robot.builtin("paper-rmcr"), vary, scenario="paper-sequence",
                             metrics=metrics, model="pcc", executor=client.get_executor())
        seconds = time.perf_counter() - t
    print(f"{len(results)} designs on {args.workers} Dask worker(s): {seconds:.2f} s")
    a = results.to_numpy()
    print(f"failed designs: {int((~a['ok']).sum())}; attached in step 3: {int(a['attached_in_step_3'].sum())}")
    best = results.best("tip_angle_range_deg", n=5)
    for r in best:
        print("  " + ", ".join(f"{k} = {r[k]:.4g}" for k in results.params + ["tip_angle_range_deg"]))

    fig, ax = plt.subplots(figsize=(7, 5))
    ok = a[a["ok"]]
    sc = ax.scatter(ok["Segment-2.length_mm"], ok["ecoflex-00-30.youngs_modulus_mpa"],
                    c=ok["tip_angle_range_deg"], s=12 + 30 * ok["MRM-1.magnet_height_mm"] / 5, cmap="viridis")
    for r in best:
        ax.scatter(r["Segment-2.length_mm"], r["ecoflex-00-30.youngs_modulus_mpa"], s=160,
                   facecolors="none", edgecolors="red")
    fig.colorbar(sc, label="tip angle range over the sequence (deg)")
    ax.set_xlabel("Segment-2 length (mm)")
    ax.set_ylabel("Ecoflex 00-30 Young's modulus (MPa)")
    ax.set_title(f"{len(results)} designs (marker size: MRM-1 magnet height); red: best 5")
    fig.tight_layout()
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "dask-sweep.png"
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")
