import concurrent.futures as cf

import numpy as np
import pytest

import rmcr

VARY = {"Segment-2.length_mm": [22.0, 26.0, 30.0], "ecoflex-00-30.youngs_modulus_mpa": [0.08, 0.1]}
METRICS = ["tip_angle_range_deg", "attached_in_step_3", "events", "min_module_gap_mm"]


@pytest.fixture(scope="module")
def serial():
    return rmcr.sweep(rmcr.Robot.builtin("paper-rmcr"), VARY, scenario="paper-sequence", metrics=METRICS,
                      model="pcc", threads=1)


def test_grid_order_rows_and_structured_array(serial):
    assert len(serial) == 6
    assert [r["Segment-2.length_mm"] for r in serial] == [22, 22, 26, 26, 30, 30]
    assert all(r["error"] is None for r in serial)
    assert isinstance(serial[0]["attached_in_step_3"], bool)
    a = serial.to_numpy()
    assert a.dtype.names == tuple(VARY) + tuple(METRICS) + ("ok",)
    assert a.shape == (6,) and a["ok"].all()
    # The unchanged design is the scenario itself.
    base = rmcr.simulate("paper-sequence", model="pcc").summary["tip_angle_range_deg"]
    assert serial[3]["tip_angle_range_deg"] == base  # (26 mm, 0.1 MPa)
    assert len({r["tip_angle_range_deg"] for r in serial}) == 6
    best = serial.best("tip_angle_range_deg", n=2)
    assert len(best) == 2 and best[0]["tip_angle_range_deg"] >= best[1]["tip_angle_range_deg"]


def test_threads_and_parallel_native_equal_serial(serial):
    robot = rmcr.Robot.builtin("paper-rmcr")
    with cf.ThreadPoolExecutor(2) as ex:
        assert rmcr.sweep(robot, VARY, metrics=METRICS, executor=ex, chunk_size=1) == serial
    assert rmcr.sweep(robot, VARY, metrics=METRICS) == serial


def test_a_dask_local_cluster_equals_serial(serial):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        got = rmcr.sweep("paper-rmcr", VARY, metrics=METRICS, executor=client.get_executor(), chunk_size=2)
    assert got == serial


def test_bad_designs_stay_in_their_row_and_bad_names_fail_at_once():
    rows = rmcr.sweep("paper-rmcr", {"Segment-2.length_mm": [26.0, -1.0]}, metrics=["events"], threads=1)
    assert rows[0]["error"] is None and "Segment-2" in rows[1]["error"] and np.isnan(rows[1]["events"])
    assert list(rows.to_numpy()["ok"]) == [True, False]
    with pytest.raises(rmcr.InputError) as e:
        rmcr.sweep("paper-rmcr", {"Segment-9.length_mm": [1.0]})
    assert "Segment-9" in str(e.value)
    with pytest.raises(rmcr.InputError) as e:
        rmcr.sweep("paper-rmcr", {"Segment-2.length_mm": [1.0]}, metrics=["tip_range"])
    assert e.value.kind == "unknown_name" and "attached_in_step_N" in e.value.valid
    with pytest.raises(rmcr.InputError):
        rmcr.sweep("paper-rmcr", {"Segment-2.length_mm": []})
    with pytest.raises(rmcr.InputError):
        rmcr.sweep("paper-rmcr", {"Segment-2.length_mm": ["a"]})
