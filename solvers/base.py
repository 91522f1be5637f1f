"""The backend interface: a solver-neutral :class:`~footstep_ltl.encodings.model.Model` in, a
:class:`SolveResult` out. Backends know solvers; encodings do not know backends."""
from __future__ import annotations

from dataclasses import dataclass, field
import math

#: statuses a backend may report; licence_limit: a free licence refused the instance's size
STATUSES = ("optimal", "infeasible", "time_limit", "licence_limit", "error")


@dataclass
class SolveResult:
    status: str
    objective: float | None = None
    dual_bound: float | None = None
    gap: float | None = None
    solve_seconds: float = 0.0
    nodes: int | None = None
    values: list[float] | None = None
    solver: str = ""
    solver_version: str = ""
    root_bound: float | None = None
    message: str = ""
    extra: dict = field(default_factory=dict)

    @property
    def proven(self) -> bool:
        """True when the solver proved its answer (optimality or infeasibility)."""
        return self.status in ("optimal", "infeasible")


def relative_gap(primal: float | None, dual: float | None) -> float | None:
    """(primal - dual) / max(1, |primal|), the gap convention of every table here."""
    if primal is None or dual is None or not math.isfinite(primal) or not math.isfinite(dual):
        return None
    return max(0.0, primal - dual) / max(1.0, abs(primal))
