import pickle

import numpy as np
import pytest

import rmcr


@pytest.fixture(scope="module")
def sim():
    return rmcr.simulate("paper-sequence", model="pcc")


def test_per_frame_arrays(sim):
    f = sim.frames
    assert f > 100
    assert sim.tip_angle_deg.shape == (f,) and sim.tip_angle_deg.dtype == np.float64
    assert sim.tip_position_mm.shape == (f, 2)
    assert sim.field_deg.shape == (f,) and sim.field_mt.shape == (f,) and sim.t_s.shape == (f,)
    assert sim.module_names == ["MRM-2", "MRM-1"]
    assert sim.psi_deg.shape == (f, 2)
    assert sim.in_contact.dtype == np.bool_ and sim.converged_stable.all()
    assert len(sim.step) == f and sim.step[0] == "start"
    assert sim.centerline_mm(-1).shape[1] == 2
    assert np.allclose(sim.centerline_mm(-1)[-1], sim.tip_position_mm[-1])
    assert len(sim.centerlines_mm()) == f
    ends = sim.step_ends
    assert ends[0] == 0 and ends[-1] == f - 1 and len(ends) == len(sim.steps) + 1
    with pytest.raises(rmcr.InputError):
        sim.centerline_mm(f)


def test_events_are_dicts(sim):
    # pcc meets no event on the paper sequence; the rod model attaches the modules in step 3
    assert sim.events == [] and sim.summary["events"] == 0
    assert [s["name"] for s in sim.steps][:2] == ["Step-1", "Step-2"]
    text = 'robot = "paper-rmcr"\nmodel = "rod"\n[field]\nmagnitude_mt = 4.0\nangle_deg = 90.0\n' \
           '[[steps]]\nname = "down"\nreprogram = { module = "MRM-1", to_deg = -225.0 }\n'
    rod = rmcr.simulate(text)
    assert rod.events and rod.summary["events"] == len(rod.events)
    e = next(e for e in rod.events if e["kind"] == "attach")
    assert {"kind", "step", "control", "value", "unit", "frame", "tip_before", "tip_after", "modules"} <= set(e)
    assert e["step"] == "down" and e["control"] == "psi MRM-1" and e["unit"] == "deg"


def test_to_dict_equals_the_cli_json(cli, sim):
    assert sim.to_dict() == cli("simulate", "paper-sequence", "--model", "pcc", "--json")


def test_scenario_from_text_file_and_pickle(repo):
    path = repo / "examples/scenarios/paper-sequence.toml"
    a = rmcr.Scenario.from_file(path)
    b = rmcr.Scenario.from_toml(path.read_text(), file=str(path), dir=path.parent)
    c = rmcr.Scenario.builtin("paper-sequence")
    assert a.step_names == b.step_names == c.step_names
    assert a.robot == c.robot
    back = pickle.loads(pickle.dumps(a))
    assert back.step_names == a.step_names and back.robot == a.robot
    r = pickle.loads(pickle.dumps(c.robot.with_params({"Segment-2.length_mm": 28})))
    assert r.param("Segment-2.length_mm") == 28.0
    assert "paper-sequence" in rmcr.Scenario.builtins()


def test_scenario_errors_name_the_line_and_key():
    text = 'robot = "paper-rmcr"\nmodel = "pcc"\n[field]\nmagnitude_mt = 4.0\nangle_deg = 90.0\n' \
           '[[steps]]\nname = "a"\nreprogram = { module = "MRM-7", to_deg = -90.0 }\n'
    with pytest.raises(rmcr.InputError) as e:
        rmcr.simulate(text)
    assert e.value.file == "<string>" and e.value.line == 8 and "MRM-7" in str(e.value)
    with pytest.raises(rmcr.InputError) as e:
        rmcr.simulate("no-such-scenario")
    assert e.value.kind == "unknown_name" and "paper-sequence" in e.value.valid
