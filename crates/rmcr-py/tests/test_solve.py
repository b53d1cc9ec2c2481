import math
import pickle

import numpy as np
import pytest

import rmcr

# Closed-form case: a massless cantilever with a point magnet at its tip, field at 90° to
# the base tangent; with k = mBL/EI = 1 the tip angle θ solves θ = sin(π/2 − θ).
TIP_MAGNET = """name = "tip-magnet"
[[parts]]
kind = "segment"
name = "rod"
length_mm = 50.0
outer_diameter_mm = 2.0
youngs_modulus_mpa = 1.0
density_kg_m3 = 1000.0
[[parts]]
kind = "module"
name = "tip"
length_mm = 0.01
diameter_mm = 0.01
mass_g = 0.0
reprogrammable = true
moment_a_m2 = 0.01
"""


def test_solve_arrays_shapes_and_dtypes():
    eq = rmcr.solve("paper-rmcr", field_mt=4.0, field_deg=90.0, psi={"MRM-1": -90}, model="pcc")
    assert isinstance(eq, rmcr.Equilibrium)
    assert eq.tip_position_mm.shape == (2,) and eq.tip_position_mm.dtype == np.float64
    c = eq.centerline_mm
    assert c.ndim == 2 and c.shape[1] == 2 and c.shape[0] > 10 and c.dtype == np.float64
    assert np.allclose(c[0], [0.0, 0.0])
    assert np.allclose(c[-1], eq.tip_position_mm)
    assert [m["name"] for m in eq.modules] == ["MRM-2", "MRM-1"]
    assert eq.converged and eq.stable and eq.model == "pcc"
    assert eq.contacts == [] and eq.energy_mj is None
    assert isinstance(eq.tip_angle_deg, float)


@pytest.mark.parametrize("model", ["pcc", "rod"])
def test_closed_form_tip_magnet(model):
    robot = rmcr.Robot.from_toml(TIP_MAGNET)
    ei_n_mm2 = robot.parts[0]["bending_stiffness_n_mm2"]
    b_t = ei_n_mm2 * 1e-6 / (0.01 * 0.05)  # k = mBL/EI = 1
    eq = rmcr.solve(robot, field_mt=b_t * 1e3, field_deg=180.0, model=model)
    theta = math.radians(eq.tip_angle_deg - 90.0)
    tol = 1e-6 if model == "pcc" else 1e-3
    assert theta == pytest.approx(0.7390851, abs=tol)
    # along the base tangent (+y) and toward the field (−x); the 0.01 mm module adds 2e-4 L
    assert eq.tip_position_mm[1] / 50.0 == pytest.approx(0.91141, abs=5e-4)
    assert -eq.tip_position_mm[0] / 50.0 == pytest.approx(0.35302, abs=5e-4)


def test_pcc_and_rod_agree_for_a_chain_without_interaction_or_gravity():
    # Closed-form case 3 needs the rod without interaction: only the tip magnet robot has
    # one magnet, so the two models solve the same problem.
    robot = rmcr.Robot.from_toml(TIP_MAGNET)
    a = rmcr.solve(robot, field_mt=1.0, field_deg=0.0, model="pcc")
    b = rmcr.solve(robot, field_mt=1.0, field_deg=0.0, model="rod")
    assert a.tip_angle_deg == pytest.approx(b.tip_angle_deg, abs=0.05)


@pytest.mark.parametrize("model", ["pcc", "rod"])
def test_to_dict_equals_the_cli_json(cli, model):
    eq = rmcr.solve("paper-rmcr", field_mt=4.0, field_deg=90.0, psi={"MRM-1": -90.0}, model=model)
    want = cli("solve", "--robot", "paper-rmcr", "--model", model, "--field-mt", "4", "--field-deg", "90",
               "--psi", "MRM-1=-90", "--json")
    assert eq.to_dict() == want


def test_rod_reports_contacts_energy_and_eigenvalue():
    eq = rmcr.solve("paper-rmcr", psi={"MRM-1": -90})
    assert eq.model == "rod"
    assert set(eq.energy_mj) == {"elastic", "field", "interaction", "gravity", "loads", "contact"}
    assert eq.min_eigenvalue is not None and eq.min_eigenvalue > 0


def test_bad_arguments_are_input_errors():
    with pytest.raises(rmcr.InputError) as e:
        rmcr.solve("paper-rmcr", field_mt=-1.0)
    assert e.value.key == "field_mt" and e.value.kind == "out_of_range"
    with pytest.raises(rmcr.InputError) as e:
        rmcr.solve("paper-rmcr", field_deg=float("inf"))
    assert e.value.key == "field_deg"
    with pytest.raises(rmcr.InputError) as e:
        rmcr.solve("paper-rmcr", model="fem")
    assert e.value.kind == "unknown_name" and e.value.valid == ["pcc", "rod", "rod3d"]
    with pytest.raises(rmcr.InputError) as e:
        rmcr.solve("paper-mcr", psi={"MRM-1": 10.0})
    assert e.value.kind == "not_reprogrammable"
    with pytest.raises(rmcr.InputError) as e:
        rmcr.solve(42)
    assert e.value.key == "robot"
    with pytest.raises(TypeError):
        rmcr.solve("paper-rmcr", field_mt="strong")


def test_solve_error_carries_residual_and_iterations_and_pickles():
    e = rmcr.SolveError("rod: no convergence", solver="rod", residual=1e-3, iterations=200)
    assert isinstance(e, RuntimeError) and isinstance(e, rmcr.Error)
    back = pickle.loads(pickle.dumps(e))
    assert (back.solver, back.residual, back.iterations, back.kind) == ("rod", 1e-3, 200, "no_convergence")


@pytest.mark.parametrize("model", ["pcc", "rod"])
def test_sensitivities_equal_the_cli(cli, model):
    eq = rmcr.solve("paper-rmcr", field_mt=4.0, field_deg=60.0, psi={"MRM-1": -90.0}, model=model,
                    sensitivities=True)
    want = cli("solve", "--robot", "paper-rmcr", "--model", model, "--field-mt", "4", "--field-deg", "60",
               "--psi", "MRM-1=-90", "--sensitivities", "--json")
    assert eq.to_dict() == want
    s = eq.sensitivities
    assert s == want["sensitivities"]
    direction = next(i for i in s["inputs"] if i["input"] == "field_direction")
    assert direction["unit"] == "deg" and direction["tip_angle_deg_per_deg"] > 0.0
    assert not s["conditioning"]["near_fold"]
    assert rmcr.solve("paper-rmcr", model=model).sensitivities is None
