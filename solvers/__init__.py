"""Solver backends, one file each: each turns the solver-neutral model description into a
solver model. Every module here is imported with the package, so each backend registers
itself in :data:`SOLVERS` (see ``base``)."""
from __future__ import annotations

from ..errors import InputError
from ..registry import discover
from .base import SOLVERS, Backend, SolveResult, Status, relative_gap

discover(__name__, __path__)

from ..status import DEFAULT_SOLVER  # noqa: E402


def usages() -> str:
    """How solver specs are written, for messages and help: "scip or cvxpy:NAME"."""
    names = [DEFAULT_SOLVER] + [n for n in SOLVERS if n != DEFAULT_SOLVER]
    usage = [SOLVERS[n].usage for n in names]
    return usage[0] if len(usage) == 1 else ", ".join(usage[:-1]) + " or " + usage[-1]


def backend_class(spec: str) -> type[Backend]:
    """The backend class of a solver spec (``scip``, ``cvxpy:NAME``, ...)."""
    name, sep, _ = spec.partition(":")
    cls = SOLVERS.get(name)
    if cls is None or bool(sep) != cls.takes_arg:
        raise InputError(f"unknown solver {spec!r} (use {usages()})", "solver")
    return cls


def parse_solver(spec: str) -> str:
    """Validate a solver spec; returns it in canonical form (``cvxpy:cplex`` -> ``cvxpy:CPLEX``)."""
    return backend_class(spec).canonical(spec.partition(":")[2])


def clock_of(spec: str, settings: dict | None = None) -> str:
    """The clock ("cpu" or "wall") of a run with solver ``spec`` and ``settings``: its time
    budget counts in it, and its backend reports times in it."""
    return backend_class(spec).clock(settings)


def defaults_of(spec: str) -> str:
    """The revision of the backend's own default settings (:attr:`Backend.defaults`)."""
    return backend_class(spec).defaults


def accepts_settings(spec: str, dialect: str) -> bool:
    """Does the backend of ``spec`` take settings in ``dialect`` (e.g. "scip")?"""
    return backend_class(spec).settings_dialect == dialect


def check_settings(spec: str, settings: dict) -> None:
    """Refuse settings the backend of ``spec`` does not know (InputError, ``param="settings"``)."""
    backend_class(spec).check_settings(settings)


def solve(model, solver: str = DEFAULT_SOLVER, time_limit: float | None = None, relax: bool = False,
          settings: dict | None = None, initial=None, seed: int | None = None) -> SolveResult:
    """Solve a model description with the backend of ``solver``; ``seed`` reaches the backend
    only when given (a backend written before seeds existed still runs unseeded)."""
    cls = backend_class(solver)
    extra = {} if seed is None else {"seed": seed}
    return cls(solver.partition(":")[2]).solve(model, time_limit=time_limit, relax=relax,
                                                settings=settings, initial=initial, **extra)


__all__ = ["SOLVERS", "Backend", "SolveResult", "Status", "relative_gap", "parse_solver", "usages",
           "accepts_settings", "check_settings", "clock_of", "defaults_of", "solve", "DEFAULT_SOLVER"]
