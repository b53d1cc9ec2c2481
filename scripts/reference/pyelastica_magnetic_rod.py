"""Reference data for rmcr's rod3d model: a hard-magnetic rod under a field out of its
plane, simulated with PyElastica (Cosserat rod, explicit damped dynamics to rest).

Provenance: PyElastica 1.0.0 from PyPI (pip install "pyelastica==1.0.0" into a venv outside
the repository), numpy and numba as pip resolves them. Run from the repository root:

    python scripts/reference/pyelastica_magnetic_rod.py crates/rmcr/tests/data/pyelastica_magnetic_rod.json

The case (SI units): a solid rod, length 40 mm, diameter 2 mm, E = 1 MPa, nu = 0.5
(G = E/3), clamped at the
origin pointing along +y. It is magnetised uniformly, M = 20 kA/m, in the body frame at 30
degrees from the tangent toward the body axis d2 (rmcr's convention: for the base along +y,
d2 = -x), and loaded by a uniform field B = (4, 0, 6) mT, so it bends and twists out of its
plane. Each element carries the body torque (M A l) m_body x B_body.

Kirchhoff approximation: PyElastica's rod shears and stretches; its shear/stretch matrix
(alpha G A, alpha G A, E A) is multiplied by SHEAR_SCALE = 100 after construction, leaving
bending (E I) and torsion (G J) as they are, so shear and extension strains are 1 % of their
natural values (which are themselves of order (r/L)^2 of the bending strains here). The
density (1e6 kg/m^3, gravity off) only sets the time scale of the damped dynamics, not the
rest state; it is chosen so that the element inertias clear PyElastica's tolerance. Damping
(AnalyticalLinearDamper) takes the rod to rest; the run stops after FINAL_TIME and reports
the largest node speed left, which bounds the dynamic error.
"""

import json
import sys

import numpy as np
import elastica as ea

N_ELEMENTS = 80
LENGTH = 0.04
RADIUS = 1e-3
E = 1e6
NU = 0.5
DENSITY = 1e6
M = 20e3
BETA = np.deg2rad(30.0)
B = np.array([4e-3, 0.0, 6e-3])
SHEAR_SCALE = 1e2
FINAL_TIME = 40.0
DT = 3e-5
DAMPING = 2.0


class Simulator(ea.BaseSystemCollection, ea.Constraints, ea.Forcing, ea.Damping):
    pass


class MagneticTorque(ea.NoForces):
    """Body torque (M A l) m x B on every element, in the material frame."""

    def __init__(self, moment_body, field):
        super().__init__()
        self.moment_body = np.asarray(moment_body, dtype=float)
        self.field = np.asarray(field, dtype=float)

    def apply_torques(self, system, time=0.0):
        q = system.director_collection  # (3, 3, n): rows d1, d2, d3; q @ v_world = v_body
        b_body = np.einsum("ijk,j->ik", q, self.field)
        m = self.moment_body[:, None] * (M * np.pi * RADIUS**2 * system.rest_lengths)[None, :]
        system.external_torques += np.cross(m, b_body, axis=0)


def main(out):
    sim = Simulator()
    # PyElastica's tangent is d3; its d1 is the given normal. rmcr's body frame is
    # (tangent, d2, d3) with d3 = +z for a planar robot: take PyElastica's d1 = +z, so its
    # d2 = d3 x d1 = +x = -(rmcr's d2).
    rod = ea.CosseratRod.straight_rod(
        N_ELEMENTS,
        np.zeros(3),
        np.array([0.0, 1.0, 0.0]),
        np.array([0.0, 0.0, 1.0]),
        LENGTH,
        RADIUS,
        DENSITY,
        youngs_modulus=E,
        shear_modulus=E / (2.0 * (1.0 + NU)),
    )
    rod.shear_matrix *= SHEAR_SCALE
    sim.append(rod)
    sim.constrain(rod).using(ea.OneEndFixedBC, constrained_position_idx=(0,), constrained_director_idx=(0,))
    # rmcr's magnetisation cos(beta) t + sin(beta) d2_rmcr, in PyElastica's body frame (d1, d2, d3)
    moment_body = [0.0, -np.sin(BETA), np.cos(BETA)]
    sim.add_forcing_to(rod).using(MagneticTorque, moment_body=moment_body, field=B)
    sim.dampen(rod).using(ea.AnalyticalLinearDamper, uniform_damping_constant=DAMPING, time_step=DT)
    sim.finalize()
    steps = int(round(FINAL_TIME / DT))
    ea.integrate(ea.PositionVerlet(), sim, FINAL_TIME, steps, progress_bar=False)
    speed = float(np.max(np.linalg.norm(rod.velocity_collection, axis=0)))
    data = {
        "source": "PyElastica 1.0.0, scripts/reference/pyelastica_magnetic_rod.py",
        "case": {
            "length_mm": LENGTH * 1e3,
            "diameter_mm": 2 * RADIUS * 1e3,
            "youngs_modulus_mpa": E * 1e-6,
            "poisson_ratio": NU,
            "magnetization_ka_per_m": M * 1e-3,
            "magnetization_angle_deg": 30.0,
            "field_mt": (B * 1e3).tolist(),
        },
        "n_elements": N_ELEMENTS,
        "shear_scale": SHEAR_SCALE,
        "final_time_s": FINAL_TIME,
        "time_step_s": DT,
        "max_node_speed_m_per_s": speed,
        "centerline_mm": (rod.position_collection.T * 1e3).tolist(),
        "tip_mm": (rod.position_collection[:, -1] * 1e3).tolist(),
        "tip_tangent": (rod.director_collection[2, :, -1]).tolist(),
    }
    with open(out, "w") as f:
        json.dump(data, f, indent=1)
    print("tip (mm):", data["tip_mm"], "max speed:", speed)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "pyelastica_magnetic_rod.json")
