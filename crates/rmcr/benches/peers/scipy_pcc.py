"""The peer a MATLAB-minded user would write: the PCC energy minimised with scipy's SLSQP at
every increment of a scenario, warm-started from the previous increment, against `rmcr
simulate` of the same scenario as a whole process, in one run on one machine.

The energy in the node angles θ_k (θ_0 the clamped base angle, module j rigid on node a(j)):

    E(θ) = Σ_i EI_i / (2 L_i) (θ_i − θ_{i−1})²  −  Σ_j m_j · B(θ_{a(j)} + ψ_j)

with its exact gradient given to SLSQP. The controls of every frame (field magnitude and
direction, each module's psi) are read from `rmcr simulate --json`, the robot from `rmcr
check --json`; the peer's tip angle is compared with rmcr's frame by frame (mod 360°).

    pip install numpy==2.4.6 scipy==1.17.1
    python crates/rmcr/benches/peers/scipy_pcc.py --rmcr target/release/rmcr SCENARIO.toml

Prints the peer's time per frame, rmcr's whole-process time per frame (median of --repeat
runs, with and without --json), the ratio, and how many frames agree within 0.01°.
"""

import argparse
import json
import math
import statistics
import subprocess
import time

import numpy as np
from scipy.optimize import minimize


def chain(robot):
    """(EI N·m², L m) per arc, and (node, moment A·m²) per module, base to tip."""
    arcs, modules = [], []
    for p in robot["parts"]:
        if p["kind"] == "segment":
            arcs.append((p["bending_stiffness_n_mm2"] * 1e-6, p["length_mm"] * 1e-3))
        else:
            modules.append((len(arcs), p["moment_a_m2"]))
    return np.array(arcs), modules


def energy_and_gradient(theta, base, k, modules, psi, b):
    t = np.concatenate(([base], theta))
    d = np.diff(t)
    e = 0.5 * np.sum(k * d * d)
    g = np.zeros_like(t)
    g[1:] += k * d
    g[:-1] -= k * d
    for (node, m), p in zip(modules, psi):
        a = t[node] + p
        e -= m * (math.cos(a) * b[0] + math.sin(a) * b[1])
        g[node] -= m * (-math.sin(a) * b[0] + math.cos(a) * b[1])
    return e, g[1:]


def run_rmcr(rmcr, scenario, json_out):
    args = [rmcr, "simulate", scenario, "--model", "pcc"] + (["--json"] if json_out else [])
    t0 = time.perf_counter()
    out = subprocess.run(args, check=True, capture_output=True).stdout
    return time.perf_counter() - t0, out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scenario")
    ap.add_argument("--rmcr", default="target/release/rmcr")
    ap.add_argument("--robot", default="paper-rmcr")
    ap.add_argument("--repeat", type=int, default=10)
    a = ap.parse_args()

    robot = json.loads(subprocess.run([a.rmcr, "check", a.robot, "--json"], check=True, capture_output=True).stdout)
    _, out = run_rmcr(a.rmcr, a.scenario, True)
    frames = json.loads(out)["frames"]
    arcs, modules = chain(robot)
    k = arcs[:, 0] / arcs[:, 1]
    base = math.pi / 2

    theta = np.full(len(arcs), base)
    agree, tips = 0, []
    t0 = time.perf_counter()
    for f in frames:
        b = f["field_mt"] * 1e-3 * np.array([math.cos(math.radians(f["field_deg"])), math.sin(math.radians(f["field_deg"]))])
        psi = [math.radians(m["psi_deg"]) for m in f["modules"]]
        r = minimize(energy_and_gradient, theta, args=(base, k, modules, psi, b), jac=True, method="SLSQP",
                     options={"ftol": 1e-15, "maxiter": 200})
        theta = r.x
        tips.append(math.degrees(theta[-1]))
    peer = (time.perf_counter() - t0) / len(frames)
    for tip, f in zip(tips, frames):
        agree += abs((tip - f["tip"]["angle_deg"] + 180.0) % 360.0 - 180.0) < 0.01

    text = statistics.median(run_rmcr(a.rmcr, a.scenario, False)[0] for _ in range(a.repeat)) / len(frames)
    js = statistics.median(run_rmcr(a.rmcr, a.scenario, True)[0] for _ in range(a.repeat)) / len(frames)
    print(f"{len(frames)} frames; tip angles agree within 0.01° on {agree} of {len(frames)}")
    print(f"scipy SLSQP peer: {peer * 1e6:.1f} µs per frame")
    print(f"rmcr simulate (whole process): {text * 1e6:.2f} µs per frame, {js * 1e6:.2f} µs with --json")
    print(f"rmcr is {peer / text:.0f}× the peer per frame ({peer / js:.0f}× with --json)")


if __name__ == "__main__":
    main()
