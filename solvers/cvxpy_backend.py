"""cvxpy as a backend (``--solver cvxpy:NAME``): any installed cvxpy solver that takes
mixed-integer SOCP (SCIP, GUROBI, ...), or a conic solver such as CLARABEL for a relaxation."""
from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp

from ..errors import InputError
from .base import SOLVERS, Backend, SolveResult, Status, relative_gap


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
    C, d0 = _matrix([model.objective], n)
    prob = cp.Problem(cp.Minimize(C @ x + d0), cons)
    return prob, x


#: size limits of the free licences: (variables, rows). CPLEX Community Edition: 1000
#: variables and 1000 constraints. Gurobi's pip licence: 2000 variables and 2000 linear rows,
#: but 200 variables once the model has a quadratic (here conic) part (Gurobi's error 10010 at
#: optimize); it also refused a 150-variable instance with about 250 rows here, so rows count too
FREE_LIMITS = {"CPLEX": (1000, 1000), "GUROBI": (200, 200)}


def _over_free_licence(prob, name: str) -> str:
    """A reason when the compiled problem exceeds the solver's free licence, else ''."""
    if name not in FREE_LIMITS:
        return ""
    import cvxpy as cp
    try:
        data, _, _ = prob.get_problem_data(getattr(cp, name))
    except Exception:
        return ""
    nvars, nrows = data["c"].shape[0], data["A"].shape[0]
    vmax, rmax = FREE_LIMITS[name]
    if nvars > vmax or (rmax is not None and nrows > rmax):
        return (f"{nvars} variables and {nrows} rows after cvxpy's reformulation exceed the free "
                f"{name} licence ({vmax} variables, {rmax} rows)")
    return ""


#: tolerances close to SCIP's settings here, so anchors and SCIP can be compared
CPLEX_PARAMS = {"mip.tolerances.mipgap": 1e-6, "simplex.tolerances.feasibility": 1e-8,
                "barrier.qcpconvergetol": 1e-9,
                # the direct encoding's small m / big M is 1e-6: integrality must be finer
                "mip.tolerances.integrality": 1e-9,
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
    prob, x = to_cvxpy(model, relax=relax)
    kwargs = {}
    if name == "CPLEX":
        kwargs["cplex_params"] = dict(CPLEX_PARAMS)
        if time_limit is not None:
            kwargs["cplex_params"]["timelimit"] = float(time_limit)
    if name == "GUROBI":
        kwargs.update(MIPGap=1e-6, FeasibilityTol=1e-8, IntFeasTol=1e-9, Threads=1)
    if time_limit is not None:
        if name == "SCIP":
            kwargs["scip_params"] = {"limits/time": float(time_limit)}
        elif name == "GUROBI":
            kwargs["TimeLimit"] = float(time_limit)
        elif name in ("CLARABEL", "ECOS", "SCS"):
            pass
    kwargs = _seeded(name, kwargs, seed)
    try:
        prob.solve(solver=name, **kwargs)
    except Exception as exc:  # solver errors surface as several exception types
        text = " ".join(str(exc).split())
        licence = any(w in text.lower() for w in ("size limit", "too large for size-limited",
                                                   "community edition", "license", "licence"))
        over = _over_free_licence(prob, name)
        if over:
            licence, text = True, over
        return SolveResult(status=Status.LICENCE_LIMIT if licence else Status.ERROR, solver=f"cvxpy:{name}",
                           solver_version=f"cvxpy {cp.__version__}",
                           solve_seconds=time.perf_counter() - t0,
                           message=("over licence limit: " if licence else "") + text[:300])
    st = prob.status
    stats = prob.solver_stats
    secs = stats.solve_time if stats and stats.solve_time is not None else time.perf_counter() - t0
    res = SolveResult(status=Status.ERROR, solver=f"cvxpy:{name}",
                      solver_version=f"cvxpy {cp.__version__}", solve_seconds=float(secs),
                      nodes=getattr(stats, "num_iters", None) if stats else None)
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
            # cvxpy exposes no dual bound for mixed-integer problems; a proven optimum is its own
            res.dual_bound = res.objective
            res.gap = relative_gap(res.objective, res.dual_bound)
    return res


@SOLVERS.register
class CvxpyBackend(Backend):
    """``cvxpy:NAME``: any installed cvxpy solver; takes no settings (its own tolerances above)."""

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

    def solve(self, model, time_limit=None, relax=False, settings=None, initial=None, seed=None) -> SolveResult:
        return solve(model, self.arg, time_limit=time_limit, relax=relax, seed=seed)
