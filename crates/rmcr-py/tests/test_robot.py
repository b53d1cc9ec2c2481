import pickle

import numpy as np
import pytest

import rmcr

BAD_ROBOT = """name = "bad"
[[parts]]
kind = "segment"
name = "S"
length_mm = -3.0
outer_diameter_mm = 3.0
material = "ecoflex-00-30"
"""


def test_builtin_robot_properties():
    r = rmcr.Robot.builtin("paper-rmcr")
    assert r.name == "paper-rmcr"
    assert r.module_names == ["MRM-2", "MRM-1"]
    assert r.reprogrammable == ["MRM-2", "MRM-1"]
    assert r.part_names[0] == "Segment-3"
    assert r.lengths_mm["Segment-2"] == 26.0
    assert abs(r.length_mm - 78.0) < 1e-12
    assert abs(r.moments_a_m2["MRM-1"] - 0.02145) < 1e-4
    assert r.parts[1]["kind"] == "module" and r.parts[1]["reprogrammable"] is True
    assert "Segment-2.length_mm" in r.param_names
    assert "paper-rmcr" in rmcr.Robot.builtins()


def test_with_psi_both_forms_and_immutability():
    r = rmcr.Robot.builtin("paper-rmcr")
    a = r.with_psi({"MRM-1": -90})
    b = r.with_psi(**{"MRM-1": -90})
    assert a == b
    assert abs(a.psi_deg["MRM-1"] + 90) < 1e-12
    assert r.psi_deg["MRM-1"] == 0.0
    assert a != r


def test_with_params_and_pickle_round_trip():
    r = rmcr.Robot.builtin("paper-rmcr").with_params({"Segment-2.length_mm": 30}).with_psi({"MRM-2": 45})
    assert r.param("Segment-2.length_mm") == 30.0
    back = pickle.loads(pickle.dumps(r))
    assert back == r and back.param("MRM-2.psi_deg") == pytest.approx(45.0)
    t = rmcr.Robot.from_toml(BAD_ROBOT.replace("-3.0", "3.0"))
    assert pickle.loads(pickle.dumps(t)) == t


def test_robot_from_file_equals_builtin(repo):
    assert rmcr.Robot.from_file(repo / "examples/robots/paper-rmcr.toml") == rmcr.Robot.builtin("paper-rmcr")
    assert rmcr.Robot._load(str(repo / "examples/robots/paper-rmcr.toml")) == rmcr.Robot.builtin("paper-rmcr")


def test_input_error_names_file_line_and_key():
    with pytest.raises(rmcr.InputError) as e:
        rmcr.Robot.from_toml(BAD_ROBOT, file="bad.toml")
    err = e.value
    assert isinstance(err, ValueError)
    assert err.file == "bad.toml" and err.line == 5 and err.key == "parts[1].length_mm", vars(err)
    assert "length" in str(err)
    # pickles whole (process pools, Dask)
    back = pickle.loads(pickle.dumps(err))
    assert (back.file, back.line, back.key, str(back)) == (err.file, err.line, err.key, str(err))


def test_unknown_names_list_the_valid_ones():
    with pytest.raises(rmcr.InputError) as e:
        rmcr.Robot.builtin("paper-xyz")
    assert e.value.kind == "unknown_name" and e.value.name == "paper-xyz" and "paper-rmcr" in e.value.valid
    with pytest.raises(rmcr.InputError) as e:
        rmcr.Robot.builtin("paper-rmcr").with_psi({"MRM-9": 1})
    assert e.value.name == "MRM-9" and e.value.valid == ["MRM-2", "MRM-1"]
    with pytest.raises(rmcr.InputError) as e:
        rmcr.Robot.builtin("paper-rmcr").with_psi({"MRM-1": "x"})
    assert e.value.key == 'psi["MRM-1"]'
    with pytest.raises(rmcr.InputError) as e:
        rmcr.Robot.builtin("paper-rmcr").with_params({"Segment-2.length_mm": float("nan")})
    assert e.value.kind == "out_of_range"
    with pytest.raises(FileNotFoundError):
        rmcr.Robot.from_file("/nonexistent/robot.toml")
