"""The backend interface: a solver-neutral :class:`~footstep_ltl.encodings.model.Model` in, a
:class:`SolveResult` out. Backends know solvers; encodings do not know backends.

A backend is a subclass of :class:`Backend` in its own module of this package, registered
with ``@SOLVERS.register``; the package imports every module in it, so a new file is all it
takes for ``--solver NAME`` (or ``NAME:ARG``), the suites and the harness to use it.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math

from ..errors import InputError
from ..registry import Registry
from ..status import Status  # noqa: F401  (re-exported: the solvers' outcome)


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
    #: solver-specific figures that become table columns (effort, presolved sizes, traces)
    extra: dict = field(default_factory=dict)
    #: the improving solutions in the order found: (time in seconds, objective, values), on
    #: the solver's clock from the start of the solve; empty where the backend cannot see them
    incumbents: list = field(default_factory=list)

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
    #: the revision of the settings this backend applies on top of the solver's own defaults
    #: ("" the first); every row records it (``solver_defaults``) and it is part of a run's
    #: key, so a table never holds runs made under two revisions as one configuration
    defaults = ""

    def __init__(self, arg: str = ""):
        self.arg = arg

    @classmethod
    def canonical(cls, arg: str) -> str:
        """The spec in its canonical form; an InputError (``param="solver"``) when ``arg``
        names nothing this backend can run."""
        return cls.name

    @classmethod
    def clock(cls, settings: dict | None = None) -> str:
        """The clock of a run's time budget and times with this backend under ``settings``:
        "cpu" (the process's CPU time) or "wall"."""
        return "cpu"

    @classmethod
    def check_settings(cls, settings: dict) -> None:
        """An InputError (``param="settings"``) for settings this backend cannot apply."""
        if settings and cls.settings_dialect is None:
            raise InputError(f"{cls.name} takes no solver settings, got {sorted(settings)}", "settings")

    def solve(self, model, time_limit: float | None = None, relax: bool = False,
              settings: dict | None = None, initial: list[float] | None = None,
              seed: int | None = None) -> SolveResult:
        """Solve ``model``. ``seed`` (passed only when a run sets one) selects the solver's
        random seeds: 0 is the solver's default path; a backend without seeds may ignore it."""
        raise NotImplementedError  # pragma: no cover - interface
