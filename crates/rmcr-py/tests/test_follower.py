import numpy as np
import pytest

import rmcr


def scenario(steps):
    text = 'robot = "paper-rmcr"\nmodel = "pcc"\n[field]\nmagnitude_mt = 4.0\nangle_deg = 90.0\n'
    for i, v in enumerate(steps):
        text += f'[[steps]]\nname = "s{i}"\nreprogram = {{ module = "MRM-1", to_deg = {v!r} }}\n'
    return text


def test_moves_equal_a_scenario_of_the_same_steps():
    values = [-30.0, -60.0, -90.0, -120.0]
    sim = rmcr.simulate(scenario(values))
    f = rmcr.Follower("paper-rmcr", model="pcc")
    f.ramp_to(field_mt=4.0, field_deg=90.0)
    events = []
    for v in values:
        eq = f.set(psi={"MRM-1": v})
        events += eq.events
        assert eq.increments in (30, 31) and eq.trace_mm.shape == (eq.increments, 2)
    assert np.array_equal(eq.tip_position_mm, sim.tip_position_mm[-1])
    assert eq.tip_angle_deg == sim.tip_angle_deg[-1]
    assert [(e["kind"], e["value"]) for e in events] == [(e["kind"], e["value"]) for e in sim.events]
    assert f.psi_deg["MRM-1"] == pytest.approx(-120.0)
    assert f.field_mt == pytest.approx(4.0) and f.field_deg == pytest.approx(90.0)


def test_state_saves_and_restores_and_errors_leave_it_unchanged():
    f = rmcr.Follower(rmcr.Robot.builtin("paper-rmcr"), model="pcc")
    f.ramp_to(4.0, 90.0)
    saved = f.state
    here = f.equilibrium.tip_position_mm
    f.set(field_deg=45.0)
    assert not np.array_equal(f.equilibrium.tip_position_mm, here)
    f.state = saved
    assert np.array_equal(f.equilibrium.tip_position_mm, here)
    with pytest.raises(rmcr.InputError):
        f.set(psi={"MRM-9": 3.0})
    with pytest.raises(rmcr.InputError):
        f.set(field_mt=-2.0)
    assert np.array_equal(f.equilibrium.tip_position_mm, here)
    g = rmcr.Follower("paper-rmcr", model="rod")
    with pytest.raises(rmcr.InputError):
        g.state = saved


def test_rod_follower_attaches_on_the_way_to_minus_225():
    f = rmcr.Follower("paper-rmcr", model="rod")
    f.ramp_to(4.0, 90.0)
    eq = f.set(psi={"MRM-1": -225.0})
    kinds = [e["kind"] for e in eq.events]
    assert "attach" in kinds, kinds
    assert eq.events[kinds.index("attach")]["control"] == "psi MRM-1"


@pytest.mark.parametrize("model", ["pcc", "rod"])
def test_state_pickles(model):
    import pickle

    f = rmcr.Follower("paper-rmcr", model=model)
    f.ramp_to(4.0, 90.0)
    f.set(psi={"MRM-1": -60.0})
    here = f.equilibrium
    data = pickle.dumps(f.state)
    f.set(field_deg=45.0)
    g = rmcr.Follower("paper-rmcr", model=model)
    g.state = pickle.loads(data)
    assert np.array_equal(g.equilibrium.tip_position_mm, here.tip_position_mm)
    assert g.psi_deg["MRM-1"] == pytest.approx(-60.0) and g.field_deg == pytest.approx(90.0)
    # the next move lands where the original follower's does
    f.state = pickle.loads(data)
    a, b = f.set(psi={"MRM-1": -150.0}), g.set(psi={"MRM-1": -150.0})
    assert np.allclose(a.tip_position_mm, b.tip_position_mm, atol=1e-6)
    with pytest.raises(rmcr.InputError):
        rmcr.FollowerState._rebuild(model, "not a state")
