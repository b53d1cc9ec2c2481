"""Quick start: one equilibrium of the paper's robot, then a few moves of a follower.

    python examples/python/quickstart.py
"""

import rmcr

robot = rmcr.Robot.builtin("paper-rmcr")
print(robot)

eq = rmcr.solve(robot, field_mt=4.0, field_deg=90.0, psi={"MRM-1": -90.0}, model="rod")
print(f"tip at {eq.tip_position_mm} mm, angle {eq.tip_angle_deg:.2f}°, stable: {eq.stable}")
print(f"centreline: {eq.centerline_mm.shape[0]} points; contacts: {eq.contacts}")

# Path-dependent work: a follower moves from where it is, like the physical robot.
f = rmcr.Follower(robot, model="pcc")
f.ramp_to(field_mt=4.0, field_deg=90.0)
for psi in (-45.0, -90.0, -135.0):
    eq = f.set(psi={"MRM-1": psi})
    events = ", ".join(f"{e['kind']} at {e['value']:.1f} {e['unit']}" for e in eq.events) or "none"
    print(f"MRM-1 psi {psi:7.1f}°: tip angle {eq.tip_angle_deg:8.2f}°, events: {events}")
