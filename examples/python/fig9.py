"""The paper's Fig. 9 from Python: the reprogramming sequence, its tip angle per frame and
the shape at the end of every step, drawn with matplotlib.

    python examples/python/fig9.py [--model pcc|rod] [--out DIR]
"""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import rmcr  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--model", default="pcc", choices=["pcc", "rod"])
parser.add_argument("--out", default="target/python-examples", type=pathlib.Path)
args = parser.parse_args()

sim = rmcr.simulate("paper-sequence", model=args.model)
print(sim)
for e in sim.events:
    print(f"  {e['kind']:7} in {e['step']:8} at {e['control']} = {e['value']:.1f} {e['unit']}")

fig, (shapes, angle) = plt.subplots(1, 2, figsize=(11, 5))
for k, frame in enumerate(sim.step_ends):
    c = sim.centerline_mm(int(frame))
    shapes.plot(c[:, 0] + 60.0 * k, c[:, 1], lw=2)
    shapes.text(60.0 * k, -12, sim.step[int(frame)], ha="center", fontsize=8)
shapes.set_aspect("equal")
shapes.set_title(f"paper-sequence ({args.model}): shape at every step's end")
shapes.set_xlabel("x (mm), steps side by side")
shapes.set_ylabel("y (mm)")
angle.plot(sim.tip_angle_deg)
for frame in sim.step_ends:
    angle.axvline(int(frame), color="0.85", lw=0.8)
angle.set_xlabel("frame")
angle.set_ylabel("tip angle (deg)")
angle.set_title("tip angle along the sequence")
fig.tight_layout()
args.out.mkdir(parents=True, exist_ok=True)
path = args.out / f"fig9-{args.model}.png"
fig.savefig(path, dpi=110)
print(f"wrote {path}")
