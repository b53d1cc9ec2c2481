import math
import threading
import time

import numpy as np
import pytest

import rmcr

MU0 = 4e-7 * math.pi

LOOP = """name = "loop"
[[sources]]
kind = "loop"
radius_mm = 40.0
turns = 1
current_a = 10.0
"""


def test_loop_on_axis_closed_form_and_shapes():
    s = rmcr.Sources.from_toml(LOOP)
    z = np.linspace(-100, 100, 41)
    pts = np.stack([np.zeros_like(z), np.zeros_like(z), z], axis=1)
    b, g = rmcr.field(s, pts)
    assert b.shape == (41, 3) and g.shape == (41, 3, 3) and b.dtype == np.float64
    r, i = 0.04, 10.0
    want = MU0 * i * r**2 / (2 * (r**2 + (z * 1e-3) ** 2) ** 1.5) * 1e3  # mT
    assert np.allclose(b[:, 2], want, rtol=1e-9, atol=1e-12)
    assert np.allclose(b[:, :2], 0.0, atol=1e-12)
    # ∇·B = 0 and the on-axis gradient ∂Bz/∂z by finite differences (mT/mm)
    assert np.allclose(np.trace(g, axis1=1, axis2=2), 0.0, atol=1e-9)
    h = 1e-3
    bp, _ = rmcr.field(s, [0.0, 0.0, 10.0 + h], gradient=False)
    bm, _ = rmcr.field(s, [0.0, 0.0, 10.0 - h], gradient=False)
    _, g1 = rmcr.field(s, [0.0, 0.0, 10.0])
    assert g1.shape == (3, 3)
    assert g1[2, 2] == pytest.approx((bp[2] - bm[2]) / (2 * h), rel=1e-6)


def test_coil_system_and_thread_count_do_not_change_the_bits():
    s = rmcr.Sources.builtin("paper-hcs").with_coil_field(4.0, 90.0)
    rng = np.random.default_rng(1)
    pts = rng.uniform(-40, 40, size=(5000, 3))
    b1, g1 = rmcr.field(s, pts, threads=1)
    b2, g2 = rmcr.field(s, pts, threads=2)
    assert np.array_equal(b1, b2) and np.array_equal(g1, g2)
    b0, _ = rmcr.field(s, [0.0, 0.0, 0.0])
    assert b0 == pytest.approx([0.0, 4.0, 0.0], abs=1e-9)


def test_bad_points_are_input_errors():
    s = rmcr.Sources.from_toml(LOOP)
    for bad, key in [(np.zeros((4, 2)), "points"), ([[0, 0, float("nan")]], "points"), ("x", "points")]:
        with pytest.raises(rmcr.InputError) as e:
            rmcr.field(s, bad)
        assert e.value.key == key
    with pytest.raises(rmcr.InputError) as e:
        rmcr.field(s, np.zeros((2, 3)), threads=0)
    assert e.value.key == "threads"
    with pytest.raises(rmcr.InputError) as e:
        rmcr.Sources.builtin("paper-hcs").with_coil_field(1e6)
    assert e.value.kind in ("current_limit", "out_of_range", "invalid")
    b, g = rmcr.field(s, np.zeros((0, 3)))
    assert b.shape == (0, 3) and g.shape == (0, 3, 3)


def test_the_gil_is_released_while_field_runs():
    # While one thread is inside rmcr.field, this thread keeps running: the longest pause
    # between its loop iterations is far shorter than the call (with the GIL held it would
    # be the whole call). Not a timing ratio: a held GIL shows as one gap of the call's length.
    s = rmcr.Sources.builtin("paper-hcs").with_coil_field(4.0, 90.0)
    pts = np.random.default_rng(2).uniform(-40, 40, size=(100000, 3))
    span = {}

    def work():
        span["start"] = time.perf_counter()
        rmcr.field(s, pts, threads=1)
        span["end"] = time.perf_counter()

    t = threading.Thread(target=work)
    stamps = []
    t.start()
    while t.is_alive():
        stamps.append(time.perf_counter())
    t.join()
    call = span["end"] - span["start"]
    inside = [x for x in stamps if span["start"] <= x <= span["end"]]
    assert call > 0.02, f"the call took {call:.3f} s: too short to tell"
    gaps = np.diff([span["start"], *inside, span["end"]])
    assert gaps.max() < 0.5 * call, f"this thread stalled {gaps.max():.3f} s of a {call:.3f} s call"


def test_the_ring_magnet_agrees_with_magpylib():
    magpy = pytest.importorskip("magpylib")
    ring = rmcr.Sources.from_toml("""name = "ring"
[[sources]]
kind = "cylinder"
diameter_mm = 3.0
inner_diameter_mm = 1.0
height_mm = 3.3
polarization_t = [1.3, 0.0, 0.5]
""")
    rng = np.random.default_rng(3)
    d = rng.normal(size=(2000, 3))
    pts = d / np.linalg.norm(d, axis=1)[:, None] * rng.uniform(3.0, 30.0, size=(2000, 1))
    b, _ = rmcr.field(ring, pts, gradient=False)
    m = magpy.magnet.CylinderSegment(polarization=(1.3, 0.0, 0.5), dimension=(0.5e-3, 1.5e-3, 3.3e-3, 0, 360))
    want = m.getB(pts * 1e-3) * 1e3
    assert np.allclose(b, want, rtol=1e-6, atol=1e-9 * np.abs(want).max())
