"""The backend interface: a solver-neutral :class:`~footstep_ltl.encodings.model.Model` in, a
:class:`SolveResult` out. Backends know solvers; encodings do not know backends.

A backend is a subclass of :class:`Backend` in its own module of this package, registered
with ``@SOLVERS.register``; the package imports every module in it, so a new file is all it
takes for ``--solver NAME`` (or ``NAME:ARG``), the suites and the harness to use it.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
import math

from ..errors import InputError
from ..registry import Registry


class Status(StrEnum):
    """What a solve ended with. A ``str``: tables and JSON write its value ("optimal", ...)."""

    OPTIMAL = "optimal"
    INFEASIBLE = "infeasible"
    TIME_LIMIT = "time_limit"
    #: a free solver licence refused the instance's size: no answer at all
    LICENCE_LIMIT = "licence_limit"
    #: the solver failed, or a plan failed verification
    ERROR = "error"

    @property
    def proven(self) -> bool:
        """The solver proved its answer: optimality or infeasibility."""
        return self in (Status.OPTIMAL, Status.INFEASIBLE)

    @property
    def has_plan(self) -> bool:
        """A plan is promised: an optimal status without one is an error. (A time-limited
        result may carry its incumbent too, but need not.)"""
        return self is Status.OPTIMAL

    @property
    def limited(self) -> bool:
        """A limit stopped the solve without a proof (time, or a licence's size)."""
        return self in (Status.TIME_LIMIT, Status.LICENCE_LIMIT)

    @property
    def answered(self) -> bool:
        """The solver looked at the instance (a licence refusal says nothing about it)."""
        return self is not Status.LICENCE_LIMIT


@dataclass
class SolveResult:
    status: Status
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

    def __post_init__(self):
        self.status = Status(self.status)


def relative_gap(primal: float | None, dual: float | None) -> float | None:
    """(primal - dual) / max(1, |primal|), the gap convention of every table here."""
    if primal is None or dual is None or not math.isfinite(primal) or not math.isfinite(dual):
        return None
    return max(0.0, primal - dual) / max(1.0, abs(primal))


#: name -> backend class, in registration order
SOLVERS = Registry("solver")


class Backend:
    """A solver backend. A solver spec is ``name`` or ``name:arg`` (``scip``, ``cvxpy:CPLEX``)."""

    name = ""
    #: how a spec names this backend, for messages ("scip", "cvxpy:NAME")
    usage = ""
    #: True when the spec is ``name:arg`` (``arg`` then goes to :meth:`canonical`)
    takes_arg = False
    #: the dialect of solver settings this backend accepts (suites' ``settings`` are in the
    #: "scip" dialect: SCIP parameter names), or None: it gets no settings
    settings_dialect: str | None = None

    def __init__(self, arg: str = ""):
        self.arg = arg

    @classmethod
    def canonical(cls, arg: str) -> str:
        """The spec in its canonical form; an InputError (``param="solver"``) when ``arg``
        names nothing this backend can run."""
        return cls.name

    @classmethod
    def check_settings(cls, settings: dict) -> None:
        """An InputError (``param="settings"``) for settings this backend cannot apply."""
        if settings and cls.settings_dialect is None:
            raise InputError(f"{cls.name} takes no solver settings, got {sorted(settings)}", "settings")

    def solve(self, model, time_limit: float | None = None, relax: bool = False,
              settings: dict | None = None, initial: list[float] | None = None) -> SolveResult:
        raise NotImplementedError  # pragma: no cover - interface
