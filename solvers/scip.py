"""SCIP through pyscipopt: the default backend."""
from __future__ import annotations

import contextlib
import functools
import math
import os
import re
import sys
import tempfile

import pyscipopt
from pyscipopt import SCIP_EVENTTYPE, Eventhdlr
from pyscipopt.scip import ExprCons

from .. import anytime
from ..errors import InputError
from .base import SOLVERS, Backend, SolveResult, Status, relative_gap
from ..tolerances import MIP_GAP, SOLVER_FEASTOL

#: settings measured on this model: the mpec heuristic and the aggregation separator cost more
#: than they give (with both off, the paper's until scenario, N = 13, tight formulation, went
#: from 70 s to 34 s); the wall clock (timing/clocktype 2, SCIP's own default): SCIP's CPU
#: clock reads times() through a system call, and on a 2-core virtual machine that cost 1.3x
#: to 1.6x on the same search (results/clock.csv, footstep-ltl bench clock: until 15.7 s
#: against 9.6 s, timed 30.2 s against 22.7 s, direct-tight, the same nodes); a suite that
#: wants CPU time names timing/clocktype 1; one thread (SCIP's default). Revision r2 adds
#: two, measured side by side (footstep-ltl bench perf-rens, results/perf-rens.csv): fewer
#: strong-branching candidates at a node (branching/relpscost/initcand 10, SCIP's default 100)
#: and no RENS (at the root it solves a sub-MIP; with the warm start's plan it changed no
#: search on the larger instances, and on small ones it was most of the time).
DEFAULT_SETTINGS = {
    "heuristics/mpec/freq": -1,
    "separating/aggregation/freq": -1,
    "branching/relpscost/initcand": 10,
    "heuristics/rens/freq": -1,
    "timing/clocktype": 2,
    "limits/gap": MIP_GAP,
    # SCIP's default 1e-6 lets plans lean on the reachability circles (see tolerances)
    "numerics/feastol": SOLVER_FEASTOL,
}

_STATUS = {"optimal": Status.OPTIMAL, "infeasible": Status.INFEASIBLE, "timelimit": Status.TIME_LIMIT,
           "gaplimit": Status.GAP_LIMIT}
#: a gap limit reached at or below this relative gap (the default ``limits/gap``) is optimal;
#: above it (a suite's looser ``limits/gap``) the status stays ``gap_limit``: no proof
OPTIMAL_GAP = MIP_GAP


#: SCIP's nonlinear handler lowers the LP feasibility tolerance below 1e-10 now and then when
#: numerics/feastol is 1e-8, and each time prints this line on the C stderr (hideOutput does
#: not cover it); it is harmless (SCIP clamps to 1e-10) and can repeat hundreds of times.
_NOISE = re.compile(rb"^Cannot set (feasibility|optimality) tolerance to small value .* without GMP - using 1e-10\.$")


@contextlib.contextmanager
def _filtered_stderr():
    """Run with the process's stderr (fd 2) captured; re-emit every line but SCIP's clamp notice."""
    try:
        fd = sys.stderr.fileno()
    except (AttributeError, ValueError, OSError):  # no real stderr (e.g. captured by a framework)
        yield
        return
    sys.stderr.flush()
    saved = os.dup(fd)
    with tempfile.TemporaryFile() as tmp:
        os.dup2(tmp.fileno(), fd)
        try:
            yield
        finally:
            os.dup2(saved, fd)
            os.close(saved)
            tmp.seek(0)
            kept = [ln for ln in tmp.read().splitlines() if not _NOISE.match(ln.strip())]
            if kept:
                os.write(fd, b"\n".join(kept) + b"\n")


def seed_settings(seed: int | None) -> dict:
    """SCIP's parameters for a run with seed ``seed``: 0 (or None) is SCIP's default path; a
    seed s >= 1 shifts every random seed by s (``randomization/randomseedshift``) and permutes
    the constraints and the variables with permutation seed s."""
    if not seed:
        return {}
    return {"randomization/randomseedshift": int(seed), "randomization/permutationseed": int(seed),
            "randomization/permuteconss": True, "randomization/permutevars": True}


class _Trace(Eventhdlr):
    """Records, on SCIP's clock: every improving solution (time, objective, values), the dual
    bound whenever a solved node changes it, and the end of the root node."""

    def __init__(self, xs):
        self.xs = xs
        self.incumbents: list[tuple[float, float, list[float]]] = []
        self.dual: list[list[float]] = []
        self.root: tuple[float, int] | None = None  # (time, LP iterations) when the root was solved
        self.root_bound: float | None = None  # the dual bound then (SCIP forgets it on a restart)

    def eventinit(self):
        for ev in (SCIP_EVENTTYPE.BESTSOLFOUND, SCIP_EVENTTYPE.NODESOLVED):
            self.model.catchEvent(ev, self)

    def eventexit(self):
        for ev in (SCIP_EVENTTYPE.BESTSOLFOUND, SCIP_EVENTTYPE.NODESOLVED):
            self.model.dropEvent(ev, self)

    def eventexec(self, event):
        m = self.model
        t = m.getSolvingTime()
        if event.getType() == SCIP_EVENTTYPE.BESTSOLFOUND:
            sol = m.getBestSol()
            self.incumbents.append((t, m.getSolObjVal(sol), [m.getSolVal(sol, v) for v in self.xs]))
            return
        db = m.getDualbound()
        if self.root is None:
            self.root = (t, m.getNLPIterations())
            self.root_bound = None if m.isInfinity(abs(db)) else db
        if not m.isInfinity(abs(db)) and (not self.dual or db != self.dual[-1][1]):
            self.dual.append([t, db])


def _effort(s, trace: _Trace, sizes: dict) -> dict:
    """What the clock cannot blur: nodes, LP iterations, the presolved problem's size, and
    the time in presolve, at the root and in the tree (SCIP's clock)."""
    total, pre = s.getSolvingTime(), s.getPresolvingTime()
    root_end, root_iters = trace.root if trace.root else (total, s.getNLPIterations())
    db = s.getDualbound()
    if not s.isInfinity(abs(db)) and (not trace.dual or trace.dual[-1][1] != db):
        trace.dual.append([total, db])  # the bound at the end (a root that closes fires no change)
    return {**sizes, "lp_iterations": s.getNLPIterations(), "root_lp_iterations": root_iters,
            "presolve_seconds": pre, "root_seconds": max(0.0, root_end - pre),
            "tree_seconds": max(0.0, total - root_end),
            "scip_primal_dual_integral": s.getPrimalDualIntegral(),
            "dual_trace": anytime.thin(anytime.rounded(trace.dual))}


@functools.lru_cache(maxsize=1)
def version() -> str:
    """SCIP's and pyscipopt's versions (asked once per process: it makes a SCIP model)."""
    return f"SCIP {pyscipopt.Model().version()} (pyscipopt {pyscipopt.__version__})"


def to_scip(model, relax: bool = False):
    """Build a pyscipopt model from the description; returns (scip model, variable list)."""
    s = pyscipopt.Model()
    s.hideOutput()
    xs = []
    for name, t, lb, ub in zip(model.names, model.vtype, model.lb, model.ub):
        vtype = "B" if (t == "B" and not relax) else "C"
        xs.append(s.addVar(name=name, vtype=vtype,
                           lb=None if lb == -math.inf else lb,
                           ub=None if ub == math.inf else ub))

    def lin(e):
        return pyscipopt.quicksum(a * xs[v] for v, a in e.coef.items() if a != 0.0)

    for i, row in enumerate(model.rows):
        lo = None if row.lo == -math.inf else row.lo - row.expr.const
        hi = None if row.hi == math.inf else row.hi - row.expr.const
        s.addCons(ExprCons(lin(row.expr), lhs=lo, rhs=hi), name=row.name or f"r{i}")
    for i, q in enumerate(model.quad_rows):
        expr = pyscipopt.quicksum(w * (lin(e) + e.const) * (lin(e) + e.const) for w, e in q.terms)
        s.addCons(ExprCons(expr - lin(q.rhs), rhs=q.rhs.const), name=q.name or f"q{i}")
    for i, q in enumerate(model.cone_rows):
        if q.relaxation_only and not relax:
            # in the branch and bound SCIP's outer approximation of thousands of such cones
            # stalls at the root (product-gcs on the test map quad: no second node in 60 s,
            # against 6.6 s to the optimum without them); they cut off no plan
            continue
        # ||e|| <= rhs as sqrt(sum e_i^2) <= rhs, which SCIP's second-order cone handler
        # (nlhdlr_soc) recognises; the squared form sum e_i^2 <= rhs^2 would hold only to the
        # square root of the feasibility tolerance where rhs is 0 (|e| up to 1e-4 at 1e-8)
        norm = pyscipopt.sqrt(pyscipopt.quicksum((lin(e) + e.const) * (lin(e) + e.const) for e in q.terms))
        s.addCons(norm - lin(q.rhs) <= q.rhs.const, name=q.name or f"c{i}")
    s.setObjective(lin(model.objective), "minimize")
    if model.objective.const:
        s.addObjoffset(model.objective.const)
    return s, xs


def solve(model, time_limit: float | None = None, settings: dict | None = None,
          relax: bool = False, initial: list[float] | None = None, seed: int | None = None) -> SolveResult:
    """Solve with SCIP. ``settings`` are SCIP parameters, plus ``branch_priority``: a dict
    {variable group: priority} (e.g. {"H": 10}) passed to chgVarBranchPriority. ``seed``: see
    :func:`seed_settings`. The result's ``incumbents`` are SCIP's improving solutions and its
    ``extra`` the effort (:func:`_effort`)."""
    s, xs = to_scip(model, relax=relax)
    settings = dict(settings or {})
    prio = settings.pop("branch_priority", None)
    for key, val in {**DEFAULT_SETTINGS, **seed_settings(seed), **settings}.items():
        s.setParam(key, val)
    if prio and not relax:
        for v, g, t in zip(xs, model.group, model.vtype):
            if t == "B" and g in prio:
                s.chgVarBranchPriority(v, int(prio[g]))
    if time_limit is not None:
        s.setParam("limits/time", float(time_limit))
    if initial is not None:
        sol = s.createSol()
        for v, val in zip(xs, initial):
            s.setSolVal(sol, v, val)
        s.addSol(sol, free=True)
    sizes = {"solver_vars": s.getNVars(), "solver_constraints": s.getNConss()}
    trace = _Trace(xs)
    s.includeEventhdlr(trace, "incumbents", "improving solutions and dual bounds over time")
    with _filtered_stderr():
        s.presolve()  # the same path as optimize() alone; the presolved sizes are read here
        if s.getStatus() != "userinterrupt":  # optimize() would forget a Ctrl-C in the presolve
            sizes.update(presolved_vars=s.getNVars(), presolved_binaries=s.getNBinVars(),
                         presolved_integers=s.getNIntVars(), presolved_constraints=s.getNConss())
            s.optimize()
    raw = s.getStatus()
    if raw == "userinterrupt":
        # SCIP caught the user's Ctrl-C (SIGINT) and stopped: no answer, and not a row; the
        # interrupt goes on to the caller, as it would have without SCIP's handler
        raise KeyboardInterrupt("SCIP was interrupted (SIGINT)")
    status = _STATUS.get(raw, Status.ERROR)
    res = SolveResult(status=status, solver="scip", solver_version=version(),
                      solve_seconds=s.getSolvingTime(), nodes=s.getNNodes(),
                      message="" if status != Status.ERROR else f"SCIP status {raw}",
                      extra=_effort(s, trace, sizes), incumbents=trace.incumbents)
    if s.getNSols() > 0 and status != Status.INFEASIBLE:
        best = s.getBestSol()
        res.values = [s.getSolVal(best, v) for v in xs]
        res.objective = s.getObjVal()
    if status in (Status.OPTIMAL, Status.TIME_LIMIT, Status.GAP_LIMIT):
        db = s.getDualbound()
        res.dual_bound = None if s.isInfinity(abs(db)) else db
        res.gap = relative_gap(res.objective, res.dual_bound)
        try:
            rb = s.getDualboundRoot()
            res.root_bound = None if s.isInfinity(abs(rb)) else rb  # SCIP's infinity is 1e20
        except Exception:  # pragma: no cover - older pyscipopt
            res.root_bound = None
        if res.root_bound is None:  # after a restart SCIP no longer holds it: the bound at the root's end
            res.root_bound = trace.root_bound
    if status == Status.GAP_LIMIT and res.gap is not None and res.gap <= OPTIMAL_GAP:
        status = res.status = Status.OPTIMAL
    if status == Status.TIME_LIMIT and res.values is None:
        res.message = "time limit before any feasible plan"
    return res


@SOLVERS.register
class ScipBackend(Backend):
    """``scip``: SCIP through pyscipopt, the default; takes SCIP parameters as settings."""

    name = "scip"
    usage = "scip"
    settings_dialect = "scip"
    #: the revision of :data:`DEFAULT_SETTINGS`: "" (r1) until December 2026; r2 adds
    #: branching/relpscost/initcand 10 and heuristics/rens/freq -1
    defaults = "r2"

    @classmethod
    def clock(cls, settings: dict | None = None) -> str:
        """SCIP's clock under ``settings`` (``timing/clocktype``: 1 CPU, 2 wall, the default)."""
        ct = {**DEFAULT_SETTINGS, **(settings or {})}.get("timing/clocktype", 2)
        return "cpu" if int(ct) == 1 else "wall"

    @classmethod
    def check_settings(cls, settings: dict) -> None:
        """Every key a SCIP parameter (or ``branch_priority``), every value of its type."""
        s = pyscipopt.Model()
        s.hideOutput()
        known = s.getParams()
        for key, val in settings.items():
            if key == "branch_priority":
                if not (isinstance(val, dict) and all(isinstance(v, int) and not isinstance(v, bool)
                                                      for v in val.values())):
                    raise InputError("branch_priority must be a table of integer priorities", "settings")
                continue
            if key not in known:
                raise InputError(f"{key!r} is not a SCIP parameter", "settings")
            if isinstance(val, float) and not math.isfinite(val):
                raise InputError(f"{key} = {val}: not a finite number", "settings")
            try:
                s.setParam(key, val)
            except (Exception, SystemError) as exc:  # pyscipopt raises several types here
                raise InputError(f"{key} = {val!r}: SCIP refuses it ({' '.join(str(exc).split())[:100]})",
                                 "settings") from None

    def solve(self, model, time_limit=None, relax=False, settings=None, initial=None, seed=None) -> SolveResult:
        return solve(model, time_limit=time_limit, settings=settings, relax=relax, initial=initial, seed=seed)
