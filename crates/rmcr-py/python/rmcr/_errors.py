"""The exceptions rmcr raises. The native module builds them from the library's errors."""

from __future__ import annotations

from typing import Optional, Sequence

__all__ = ["Error", "InputError", "SolveError"]


class Error(Exception):
    """Base of every error rmcr raises itself.

    ``kind`` names the library's error variant (``input``, ``unknown_name``,
    ``not_reprogrammable``, ``out_of_range``, ``invalid``, ``current_limit``,
    ``no_convergence``). When the error happened in a step of a scenario, ``step`` is that
    step's name, ``control`` the control being ramped (``psi MRM-1``, ``field direction``,
    ...), ``control_from``/``control_to`` the failing increment's ends in ``unit``
    (``deg``, ``mT``, ``mm``, ``s``); otherwise all four are None.
    """

    kind: str
    step: Optional[str]
    control: Optional[str]
    control_from: Optional[float]
    control_to: Optional[float]
    unit: Optional[str]

    def __init__(self, message: str, *, kind: str = "error", step: Optional[str] = None,
                 control: Optional[str] = None, control_from: Optional[float] = None,
                 control_to: Optional[float] = None, unit: Optional[str] = None) -> None:
        super().__init__(message)
        self.message = message
        self.kind = kind
        self.step = step
        self.control = control
        self.control_from = control_from
        self.control_to = control_to
        self.unit = unit

    def __reduce__(self):
        # Keyword-only fields: rebuild from the message and the attributes, so that errors
        # raised in a worker process (Dask, ProcessPoolExecutor) arrive whole.
        return (_rebuild, (type(self), self.message, dict(self.__dict__)))


def _rebuild(cls, message, state):
    err = cls.__new__(cls)
    Exception.__init__(err, message)
    err.__dict__.update(state)
    return err


class InputError(Error, ValueError):
    """A robot, scenario or sources description, or an argument, that is wrong.

    ``file`` is the file (``<built-in NAME>``, ``<string>`` for TOML text) or None for an
    argument; ``line`` the one-based line when known; ``key`` the dotted key
    (``parts[2].length_mm``) or the argument (``psi``, ``points``), or None. For an unknown
    name (a module, robot, scenario, model), ``name`` is the name given and ``valid`` the
    names that exist; otherwise both are None.
    """

    file: Optional[str]
    line: Optional[int]
    key: Optional[str]
    name: Optional[str]
    valid: Optional[Sequence[str]]

    def __init__(self, message: str, *, file: Optional[str] = None, line: Optional[int] = None,
                 key: Optional[str] = None, name: Optional[str] = None,
                 valid: Optional[Sequence[str]] = None, **kw) -> None:
        kw.setdefault("kind", "input")
        super().__init__(message, **kw)
        self.file = file
        self.line = line
        self.key = key
        self.name = name
        self.valid = list(valid) if valid is not None else None


class SolveError(Error, RuntimeError):
    """A solver that did not converge; no state is returned.

    ``solver`` names it, ``residual`` is its final residual (in the solver's stated norm,
    dimensionless for the equilibrium solvers) and ``iterations`` the iterations used.
    """

    solver: str
    residual: float
    iterations: int

    def __init__(self, message: str, *, solver: str, residual: float, iterations: int, **kw) -> None:
        kw.setdefault("kind", "no_convergence")
        super().__init__(message, **kw)
        self.solver = solver
        self.residual = residual
        self.iterations = iterations
