"""Every script in examples/python/ runs (small sizes)."""

import pathlib
import subprocess
import sys

import pytest

EXAMPLES = pathlib.Path(__file__).resolve().parents[3] / "examples" / "python"
SMALL = {
    "quickstart.py": [],
    "fig9.py": ["--model", "pcc"],
    "dask_sweep.py": ["--designs", "8", "--workers", "2"],
    "speed.py": ["--points", "2000", "--designs", "8", "--solves", "20"],
}


def test_every_example_is_listed():
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == sorted(SMALL)


@pytest.mark.parametrize("name", sorted(SMALL))
def test_example_runs(name, tmp_path):
    args = SMALL[name]
    if "--out" not in args and name in ("fig9.py", "dask_sweep.py"):
        args = [*args, "--out", str(tmp_path)]
    out = subprocess.run([sys.executable, str(EXAMPLES / name), *args], capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stdout.strip()
    if name in ("fig9.py", "dask_sweep.py"):
        assert list(tmp_path.glob("*.png")), out.stdout
