"""Solver backends: each turns the solver-neutral model description into a solver model."""
from __future__ import annotations

from ..errors import InputError
from .base import SolveResult, relative_gap


def parse_solver(spec: str) -> str:
    """Validate ``scip`` or ``cvxpy:NAME`` (NAME an installed cvxpy solver)."""
    if spec == "scip":
        return spec
    if spec.startswith("cvxpy:"):
        name = spec.split(":", 1)[1].upper()
        import cvxpy as cp
        if name not in cp.installed_solvers():
            raise InputError(f"--solver: cvxpy solver {name} is not installed "
                             f"(installed: {', '.join(cp.installed_solvers())})")
        return f"cvxpy:{name}"
    raise InputError(f"--solver: unknown solver {spec!r} (use scip or cvxpy:NAME)")


def solve(model, solver: str = "scip", time_limit: float | None = None, relax: bool = False,
          settings: dict | None = None, initial=None) -> SolveResult:
    if solver == "scip":
        from . import scip
        return scip.solve(model, time_limit=time_limit, settings=settings, relax=relax, initial=initial)
    if solver.startswith("cvxpy:"):
        from . import cvxpy_backend
        return cvxpy_backend.solve(model, solver.split(":", 1)[1], time_limit=time_limit, relax=relax)
    raise InputError(f"--solver: unknown solver {solver!r}")


__all__ = ["SolveResult", "relative_gap", "parse_solver", "solve"]
