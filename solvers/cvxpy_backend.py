"""cvxpy as a backend (``--solver cvxpy:NAME``): any installed cvxpy solver that takes
mixed-integer SOCP (SCIP, GUROBI, ...), or a conic solver such as CLARABEL for a relaxation."""
from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp

from ..errors import InputError
from .base import SOLVERS, Backend, SolveResult, Status
from ..tolerances import MIP_GAP, SOLVER_FEASTOL, SOLVER_INTFEASTOL, SOLVER_QCP_CONVERGE


def _matrix(exprs, n):
    rows, cols, vals = [], [], []
    for i, e in enumerate(exprs):
        for v, a in e.coef.items():
            rows.append(i)
            cols.append(v)
            vals.append(a)
    A = sp.csr_matrix((vals, (rows, cols)), shape=(len(exprs), n))
    return A, np.array([e.const for e in exprs])


def to_cvxpy(model, relax: bool = False):
    import cvxpy as cp

    n = model.n_vars
    ints = [i for i, t in enumerate(model.vtype) if t == "B"] if not relax else []
    conts = sorted(set(range(n)) - set(ints))
    # x = P_c x_c + P_b x_b: one continuous and one integer cvxpy variable, in model order, with
    # the variable bounds as bounds (solvers that take bounds get no extra rows for them)
    lb, ub = np.array(model.lb), np.array(model.ub)
    parts = []
    for idx, kw in ((conts, {}), (ints, {"integer": True})):
        if idx:
            P = sp.csr_matrix((np.ones(len(idx)), (idx, range(len(idx)))), shape=(n, len(idx)))
            parts.append(P @ cp.Variable(len(idx), bounds=[lb[idx], ub[idx]], **kw))
    x = parts[0] if len(parts) == 1 else parts[0] + parts[1]
    cons = []
    if model.rows:
        A, c = _matrix([r.expr for r in model.rows], n)
        lo = np.array([r.lo for r in model.rows]) - c
        hi = np.array([r.hi for r in model.rows]) - c
        eq = lo == hi
        if eq.any():
            cons.append(A[np.where(eq)[0]] @ x == lo[eq])
        m = (~eq) & np.isfinite(lo)
        if m.any():
            cons.append(A[np.where(m)[0]] @ x >= lo[m])
        m = (~eq) & np.isfinite(hi)
        if m.any():
            cons.append(A[np.where(m)[0]] @ x <= hi[m])
    for q in model.quad_rows:
        A, c = _matrix([np.sqrt(w) * e for w, e in q.terms], n)
        R, d = _matrix([q.rhs], n)
        cons.append(cp.sum_squares(A @ x + c) <= R @ x + d)
    for q in model.cone_rows:
        A, c = _matrix(q.terms, n)
        R, d = _matrix([q.rhs], n)
        cons.append(cp.norm(A @ x + c, 2) <= R @ x + d)
    C, d0 = _matrix([model.objective], n)
    prob = cp.Problem(cp.Minimize(C @ x + d0), cons)
    return prob, x


#: the error codes of the free licences' size refusals: CPLEX Community Edition's error 1016
#: (CPXERR_RESTRICTED_VERSION: over 1000 variables or 1000 rows) and Gurobi's error 10010
#: (GRB_ERROR_SIZE_LIMIT_EXCEEDED: the pip licence's limits, 200 variables once the model is
#: quadratic). cvxpy reports every solver failure as one SolverError without the code, so a
#: failed solve is classified by a probe: the same solver on an empty model of the same size,
#: whose error code (not its message) says whether the licence refused the size.
LICENCE_CODES = {"CPLEX": 1016, "GUROBI": 10010}

#: how each cvxpy solver takes a time limit (seconds); a time limit for any other is refused
TIME_LIMIT_OPTIONS = {"SCIP": ("scip_params", "limits/time"), "CPLEX": ("cplex_params", "timelimit"),
                      "GUROBI": (None, "TimeLimit"), "CLARABEL": (None, "time_limit"),
                      "HIGHS": (None, "time_limit")}
#: the relative MIP gap each solver is asked for (cvxpy exposes no dual bound: a reported
#: optimum is within this gap of the best bound, so the row's gap is this tolerance)


def _licence_probe(name: str, nvars: int, nrows: int) -> str:
    """A reason when the solver's licence refuses a model of this size, by its error code."""
    if name == "CPLEX":
        import cplex
        from cplex.exceptions import CplexError
        c = cplex.Cplex()
        for stream in (c.set_results_stream, c.set_log_stream, c.set_warning_stream, c.set_error_stream):
            stream(None)
        c.variables.add(lb=[0.0] * nvars, ub=[1.0] * nvars)
        c.linear_constraints.add(lin_expr=[cplex.SparsePair([0], [1.0])] * nrows, senses="L" * nrows,
                                 rhs=[1.0] * nrows)
        try:
            c.solve()
        except CplexError as exc:
            if len(exc.args) > 2 and exc.args[2] == LICENCE_CODES["CPLEX"]:
                return f"CPLEX error 1016 (restricted version) for {nvars} variables and {nrows} rows"
        return ""
    if name == "GUROBI":
        import gurobipy as gp
        with gp.Env(params={"OutputFlag": 0}) as env, gp.Model(env=env) as m:
            xs = m.addVars(nvars, ub=1.0)
            for _ in range(nrows):
                m.addConstr(xs[0] <= 1.0)
            m.addQConstr(xs[0] * xs[0] <= 1.0)
            try:
                m.optimize()
            except gp.GurobiError as exc:
                if exc.errno == LICENCE_CODES["GUROBI"]:
                    return f"Gurobi error 10010 (size limit) for {nvars} variables and {nrows} rows"
        return ""
    return ""


def _options(name: str, time_limit: float | None) -> dict:
    """The solver's keyword arguments: its tolerances, one thread, the time limit."""
    kwargs = {}
    if name == "CPLEX":
        kwargs["cplex_params"] = dict(CPLEX_PARAMS)
    if name == "GUROBI":
        kwargs.update(MIPGap=MIP_GAP, FeasibilityTol=SOLVER_FEASTOL, IntFeasTol=SOLVER_INTFEASTOL, Threads=1)
    if name == "SCIP":
        kwargs["scip_params"] = {"limits/gap": MIP_GAP, "numerics/feastol": SOLVER_FEASTOL}
    if time_limit is not None:
        if name not in TIME_LIMIT_OPTIONS:
            raise InputError(f"cvxpy:{name} takes no time limit here (solvers with one: "
                             f"{', '.join(TIME_LIMIT_OPTIONS)})", "time_limit")
        group, key = TIME_LIMIT_OPTIONS[name]
        (kwargs.setdefault(group, {}) if group else kwargs)[key] = float(time_limit)
    return kwargs


#: tolerances close to SCIP's settings here, so anchors and SCIP can be compared
CPLEX_PARAMS = {"mip.tolerances.mipgap": MIP_GAP, "simplex.tolerances.feasibility": SOLVER_FEASTOL,
                "barrier.qcpconvergetol": SOLVER_QCP_CONVERGE,
                # the direct encoding's small m / big M is 1e-6: integrality must be finer
                "mip.tolerances.integrality": SOLVER_INTFEASTOL,
                # one thread, like SCIP, so times compare
                "threads": 1}


def _seeded(name: str, kwargs: dict, seed: int | None) -> dict:
    """The solver's own seed parameter where it has one: CPLEX ``randomseed``, Gurobi
    ``Seed``, SCIP ``randomization/randomseedshift``; seed 0 (or None) keeps the default."""
    if not seed:
        return kwargs
    if name == "CPLEX":
        kwargs["cplex_params"]["randomseed"] = int(seed)
    elif name == "GUROBI":
        kwargs["Seed"] = int(seed)
    elif name == "SCIP":
        kwargs.setdefault("scip_params", {})["randomization/randomseedshift"] = int(seed)
    return kwargs


def solve(model, solver: str = "SCIP", time_limit: float | None = None, relax: bool = False,
          seed: int | None = None) -> SolveResult:
    import cvxpy as cp

    name = solver.upper()
    t0 = time.perf_counter()
    kwargs = _options(name, time_limit)
    prob, x = to_cvxpy(model, relax=relax)
    kwargs = _seeded(name, kwargs, seed)
    base = dict(solver=f"cvxpy:{name}", solver_version=f"cvxpy {cp.__version__}")
    try:
        prob.solve(solver=name, **kwargs)
    except cp.error.SolverError as exc:
        try:  # the sizes the licence probe needs; a solver that is not installed has none
            data, _, _ = prob.get_problem_data(getattr(cp, name, name))
            over = _licence_probe(name, data["c"].shape[0], data["A"].shape[0])
        except cp.error.SolverError:
            over = None
        text = over or " ".join(str(exc).split())[:300]
        return SolveResult(status=Status.LICENCE_LIMIT if over else Status.ERROR,
                           solve_seconds=time.perf_counter() - t0,
                           message=("over licence limit: " if over else "solver error: ") + text, **base)
    st = prob.status
    stats = prob.solver_stats
    secs = stats.solve_time if stats and stats.solve_time is not None else time.perf_counter() - t0
    iters = getattr(stats, "num_iters", None) if stats else None
    # cvxpy reports iterations (LP or interior-point), not branch-and-bound nodes
    res = SolveResult(status=Status.ERROR, solve_seconds=float(secs), nodes=None,
                      extra={"solver_iterations": iters}, **base)
    if st in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        res.status = Status.OPTIMAL
    elif st in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
        res.status = Status.INFEASIBLE
    elif st == cp.USER_LIMIT:
        res.status = Status.TIME_LIMIT
    else:
        res.message = f"cvxpy status {st}"
    if x.value is not None and res.status in (Status.OPTIMAL, Status.TIME_LIMIT):
        res.values = [float(v) for v in x.value]
        res.objective = float(prob.value) if prob.value is not None else None
        if res.status == Status.OPTIMAL:
            # no dual bound from cvxpy for a MIP: a proven optimum is within the MIP gap asked
            # for; a continuous problem's optimum is its own bound
            res.gap = 0.0 if (relax or model.binaries == 0) else MIP_GAP
    return res


@SOLVERS.register
class CvxpyBackend(Backend):
    """``cvxpy:NAME``: any installed cvxpy solver; takes no settings (its own tolerances above:
    :meth:`check_settings` refuses them, and the harness records that it dropped a suite's)."""

    name = "cvxpy"
    usage = "cvxpy:NAME"
    takes_arg = True

    @classmethod
    def canonical(cls, arg: str) -> str:
        import cvxpy as cp
        name = arg.upper()
        if name not in cp.installed_solvers():
            raise InputError(f"cvxpy solver {name} is not installed "
                             f"(installed: {', '.join(cp.installed_solvers())})", "solver")
        return f"cvxpy:{name}"

    def solve(self, model, time_limit=None, relax=False, settings=None, initial=None,
              seed=None) -> SolveResult:
        self.check_settings(settings or {})
        return solve(model, self.arg, time_limit=time_limit, relax=relax, seed=seed)
