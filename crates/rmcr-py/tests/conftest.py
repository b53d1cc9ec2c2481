import json
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]


def _cli_path():
    env = os.environ.get("RMCR_CLI")
    if env:
        return pathlib.Path(env)
    for profile in ("debug", "release"):
        p = REPO / "target" / profile / "rmcr"
        if p.exists():
            return p
    return None


@pytest.fixture(scope="session")
def cli():
    """Runs the `rmcr` command line (RMCR_CLI, else target/debug/rmcr) and parses its JSON."""
    path = _cli_path()
    if path is None or not path.exists():
        pytest.fail("the rmcr binary is needed to compare with the CLI's JSON: build it "
                    "(cargo build -p rmcr-cli) or set RMCR_CLI")

    def run(*args):
        out = subprocess.run([str(path), *args], check=True, capture_output=True, text=True)
        return json.loads(out.stdout)

    return run


@pytest.fixture(scope="session")
def repo():
    return REPO
