"""Design sweeps: one scenario run on every design of a grid, each judged by metrics.

The grid and the executor plumbing live here; every design is evaluated by the native
module (the Rust library), with the GIL released, independently of the others, so the
results are the same serially, on threads, on processes and on a Dask cluster.
"""

from __future__ import annotations

import itertools
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence

import numpy as np

from . import _rmcr
from ._errors import InputError

__all__ = ["SweepResults", "sweep"]


class SweepResults(list):
    """The designs of a sweep in grid order, one dict each: the varied parameters (file
    units), the metrics, and ``error`` (None, or the message of the error that stopped that
    design; its metrics are then NaN)."""

    def __init__(self, rows: Iterable[Dict[str, Any]], params: Sequence[str],
                 metrics: Sequence[str], booleans: Sequence[bool]) -> None:
        super().__init__(rows)
        self.params = list(params)
        self.metrics = list(metrics)
        self._booleans = list(booleans)

    def to_numpy(self) -> np.ndarray:
        """The results as a numpy structured array: one float64 field per parameter and
        metric (yes/no metrics as 1.0/0.0, NaN for failed designs), and ``ok`` (bool)."""
        names = self.params + self.metrics
        dtype = [(n, np.float64) for n in names] + [("ok", np.bool_)]
        out = np.empty(len(self), dtype=dtype)
        for k, row in enumerate(self):
            out[k] = tuple(float(row[n]) for n in names) + (row["error"] is None,)
        return out

    def best(self, metric: str, n: int = 10, largest: bool = True) -> "SweepResults":
        """The ``n`` designs with the largest (or smallest) ``metric``, failed ones left out."""
        if metric not in self.metrics:
            raise InputError(f"metric: {metric!r} is not one of this sweep's metrics {self.metrics}",
                             key="metric", kind="argument")
        ok = [r for r in self if r["error"] is None and not np.isnan(r[metric])]
        ok.sort(key=lambda r: r[metric], reverse=largest)
        return SweepResults(ok[:n], self.params, self.metrics, self._booleans)


def _evaluate_chunk(scenario, robot, model, params, designs, metrics):
    # Runs in a worker (thread, process, Dask); module level so that it pickles by name.
    return _rmcr._sweep_evaluate(scenario, robot, model, params, designs, metrics, threads=1)


def _grid(vary: Mapping[str, Sequence[float]]) -> List[List[float]]:
    for name, values in vary.items():
        if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
            raise InputError(f"vary[{name!r}]: expected a sequence of numbers, got {type(values).__name__}",
                             key=f"vary[{name!r}]", kind="argument")
    lists = []
    for name, values in vary.items():
        try:
            vs = [float(v) for v in values]
        except (TypeError, ValueError) as e:
            raise InputError(f"vary[{name!r}]: expected numbers ({e})", key=f"vary[{name!r}]",
                             kind="argument") from None
        if not vs:
            raise InputError(f"vary[{name!r}]: no values", key=f"vary[{name!r}]", kind="argument")
        lists.append(vs)
    return [list(d) for d in itertools.product(*lists)]


def sweep(base_robot, vary: Mapping[str, Sequence[float]], scenario="paper-sequence",
          metrics: Sequence[str] = ("tip_angle_range_deg",), model: str = "pcc",
          executor=None, chunk_size: Optional[int] = None, threads: Optional[int] = None
          ) -> SweepResults:
    """Runs ``scenario`` on every design of the grid ``vary`` and reads ``metrics`` off each.

    ``base_robot`` is an ``rmcr.Robot`` (or built-in name / robot file path); ``vary`` maps
    design parameters (``"Segment-2.length_mm"``, ``"ecoflex-00-30.youngs_modulus_mpa"``,
    ``"MRM-1.magnet_height_mm"``; see ``Robot.param_names``) to their values in file units;
    the grid is their Cartesian product, first parameter slowest. ``scenario`` is an
    ``rmcr.Scenario``, a built-in name, a file path or TOML text; its steps run unchanged on
    each design. ``metrics`` are summary names (``tip_angle_range_deg``,
    ``min_module_gap_mm``, ...), event counts (``events``, ``snaps``, ``attaches``,
    ``detaches``) or per-step forms (``attached_in_step_3``, ``attached_in:STEP``,
    ``attached_at_end:STEP``, ``tip_angle_deg_at_end:STEP``).

    ``executor`` is any ``concurrent.futures.Executor`` (threads, processes, or a Dask
    cluster's ``distributed.Client(...).get_executor()``): the grid is cut into chunks of
    ``chunk_size`` designs (default: about four chunks per worker, at most 64 designs),
    each submitted as one task. With ``executor=None`` the designs run in this process on
    ``threads`` threads (None: every core). The results are identical either way.

    A design whose parameter values break the robot, or whose simulation fails, keeps its
    row with ``error`` set and NaN metrics; parameters or metrics that do not exist fail
    the whole sweep at once (``rmcr.InputError``).
    """
    robot = base_robot if isinstance(base_robot, _rmcr.Robot) else _rmcr.Robot._load(base_robot)
    if not isinstance(scenario, _rmcr.Scenario):
        scenario = _rmcr.Scenario._load(scenario)
    if isinstance(metrics, str):
        metrics = [metrics]
    params = list(vary.keys())
    metrics = list(metrics)
    if not metrics:
        raise InputError("metrics: no metrics asked for", key="metrics", kind="argument")
    booleans = _rmcr._sweep_check(scenario, robot, model, params, metrics)
    designs = _grid(vary)
    if threads is not None and threads < 1:
        raise InputError("threads: expected at least 1 (None: every core)", key="threads", kind="argument")

    if executor is None:
        answers = _rmcr._sweep_evaluate(scenario, robot, model, params, designs, metrics, threads=threads)
    else:
        if chunk_size is None:
            workers = getattr(executor, "_max_workers", None) or 4
            chunk_size = max(1, min(64, -(-len(designs) // (4 * workers))))
        if not isinstance(chunk_size, int) or chunk_size < 1:
            raise InputError("chunk_size: expected a whole number ≥ 1", key="chunk_size", kind="argument")
        chunks = [designs[k:k + chunk_size] for k in range(0, len(designs), chunk_size)]
        futures = [executor.submit(_evaluate_chunk, scenario, robot, model, params, c, metrics)
                   for c in chunks]
        answers = [a for f in futures for a in f.result()]

    rows = []
    for d, (values, error) in zip(designs, answers):
        row: Dict[str, Any] = dict(zip(params, d))
        if values is None:
            row.update({m: float("nan") for m in metrics})
        else:
            for m, v, is_bool in zip(metrics, values, booleans):
                row[m] = bool(v) if is_bool and not np.isnan(v) else v
        row["error"] = error
        rows.append(row)
    return SweepResults(rows, params, metrics, booleans)
