"""rmcr: reprogrammable magnetic continuum robots from Python.

Equilibria (``solve``), stateful followers (``Follower``), scenarios (``simulate``), field
sources (``field``) and design sweeps on any ``concurrent.futures`` executor, Dask's
included (``sweep``). Units are those of the robot files and the command line: mm, degrees
(CCW from +x), mT, A·m², mN, mJ. Every computation is the Rust library's.
"""

from ._errors import Error, InputError, SolveError
from ._rmcr import (
    Equilibrium,
    Follower,
    FollowerState,
    Robot,
    Scenario,
    Simulation,
    Sources,
    __version__,
    field,
    simulate,
    solve,
)
from ._sweep import SweepResults, sweep

__all__ = [
    "Equilibrium",
    "Error",
    "Follower",
    "FollowerState",
    "InputError",
    "Robot",
    "Scenario",
    "Simulation",
    "SolveError",
    "Sources",
    "SweepResults",
    "__version__",
    "field",
    "simulate",
    "solve",
    "sweep",
]
