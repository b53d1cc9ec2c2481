"""Speed figures of the Python module, in one run on this machine:

1. ``rmcr.field`` (B only, and B with ∇B) on N points against Magpylib's ``getB`` on the
   same points, for the paper's ring magnet (a cylinder ring, axial polarisation 1.3 T);
   the fields are checked equal first;
2. ``rmcr.solve``'s per-call overhead: the Python call's time minus the same solve timed
   inside Rust;
3. a pcc design sweep of the paper sequence on a local Dask cluster with 1 and 2 workers.

    python examples/python/speed.py [--points 1000000] [--designs 1000] [--skip-dask]
"""

import argparse
import time

import numpy as np

import rmcr

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--points", type=int, default=1_000_000)
parser.add_argument("--designs", type=int, default=1000)
parser.add_argument("--solves", type=int, default=2000)
parser.add_argument("--skip-dask", action="store_true")
args = parser.parse_args()

RING = """name = "ring"
[[sources]]
kind = "cylinder"
diameter_mm = 3.0
inner_diameter_mm = 1.0
height_mm = 3.3
polarization_t = [0.0, 0.0, 1.3]
"""


def best_of(f, n=3):
    times = []
    for _ in range(n):
        t = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t)
    return min(times), out


def field_figures():
    ring = rmcr.Sources.from_toml(RING)
    rng = np.random.default_rng(0)
    # points around the magnet, outside its material (2 to 20 mm from the centre)
    d = rng.normal(size=(args.points, 3))
    pts = d / np.linalg.norm(d, axis=1)[:, None] * rng.uniform(2.0, 20.0, size=(args.points, 1))
    t_b1, (b, _) = best_of(lambda: rmcr.field(ring, pts, gradient=False, threads=1))
    t_b, _ = best_of(lambda: rmcr.field(ring, pts, gradient=False))
    t_g, _ = best_of(lambda: rmcr.field(ring, pts))
    print(f"rmcr.field, {args.points} points: B {t_b1:.3f} s on 1 thread, {t_b:.3f} s on every core; "
          f"B and ∇B {t_g:.3f} s on every core")
    try:
        import magpylib as magpy
    except ImportError:
        print("magpylib is not installed: no comparison (pip install magpylib)")
        return
    magnet = magpy.magnet.CylinderSegment(polarization=(0, 0, 1.3), dimension=(0.5e-3, 1.5e-3, 3.3e-3, 0, 360))
    t_m, bm = best_of(lambda: magnet.getB(pts * 1e-3), n=1)
    err = np.max(np.abs(bm * 1e3 - b)) / np.max(np.abs(b))
    print(f"magpylib {magpy.__version__} getB, same points: {t_m:.3f} s; largest difference {err:.1e} of max |B|")
    print(f"  rmcr B is {t_m / t_b1:.1f}x magpylib on 1 thread, {t_m / t_b:.1f}x on every core")


def solve_figures():
    robot = rmcr.Robot.builtin("paper-rmcr")
    n = args.solves
    rust = min(rmcr._rmcr._rust_solve_seconds(robot, 4.0, 90.0, "pcc", n) for _ in range(3))

    def calls():
        for _ in range(n):
            rmcr.solve(robot, 4.0, 90.0, model="pcc")

    py, _ = best_of(calls)
    print(f"rmcr.solve (pcc, paper-rmcr, 4 mT): {py / n * 1e6:.1f} µs per call from Python, "
          f"{rust * 1e6:.1f} µs in Rust: overhead {(py / n - rust) * 1e6:.1f} µs")


def dask_figures():
    from distributed import Client, LocalCluster

    n = max(1, round(args.designs ** (1 / 3)))
    vary = {
        "Segment-2.length_mm": np.linspace(18.0, 34.0, n).tolist(),
        "ecoflex-00-30.youngs_modulus_mpa": np.linspace(0.06, 0.14, n).tolist(),
        "MRM-1.magnet_height_mm": np.linspace(2.0, 5.0, n).tolist(),
    }
    times = {}
    results = {}
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                          dashboard_address=None) as cluster, Client(cluster) as client:
            ex = client.get_executor()
            # warm the workers (imports) before timing
            ex.submit(sum, [1]).result()
            t = time.perf_counter()
            results[workers] = rmcr.sweep("paper-rmcr", vary, metrics=["tip_angle_range_deg", "events"],
                                          model="pcc", executor=ex)
            times[workers] = time.perf_counter() - t
    same = results[1] == results[2]
    print(f"pcc sweep of the paper sequence, {n ** 3} designs on a local Dask cluster: "
          f"1 worker {times[1]:.2f} s, 2 workers {times[2]:.2f} s: {times[1] / times[2]:.2f}x; "
          f"results identical: {same}")


if __name__ == "__main__":
    field_figures()
    solve_figures()
    if not args.skip_dask:
        dask_figures()
