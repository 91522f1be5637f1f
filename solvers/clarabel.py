"""Clarabel as a backend (``--solver clarabel``): an interior-point conic solver for the
continuous problems here (a model's relaxation, a plan's fixed QCQP, the graph of convex sets'
relaxation), called on its own matrices, without cvxpy's compilation.

P. J. Goulart, Y. Chen, "Clarabel: An interior-point solver for conic programs with quadratic
objectives" (2024). The model becomes ``min q.x  s.t.  A x + s = b, s in K`` with K a product of
the zero cone (equalities), the nonnegative orthant (inequalities) and second-order cones (one
per quadratic row, one per cone row). A mixed-integer model is refused unless ``relax``: Clarabel
has no branch-and-bound. The result's dual bound is Clarabel's dual objective, a bound on the
optimum up to Clarabel's feasibility tolerance (its ``tol_feas``).
"""
from __future__ import annotations

import math
import time

import numpy as np
import scipy.sparse as sp

from .base import SOLVERS, Backend, SolveResult, Status

#: Clarabel's statuses, as the tables' statuses
STATUSES = {"Solved": Status.OPTIMAL, "AlmostSolved": Status.OPTIMAL,
            "PrimalInfeasible": Status.INFEASIBLE, "AlmostPrimalInfeasible": Status.INFEASIBLE,
            "MaxTime": Status.TIME_LIMIT, "MaxIterations": Status.TIME_LIMIT}


def to_conic(model):
    """The model as Clarabel's A x + s = b, s in cones: equalities (rows and fixed variables),
    then inequalities (rows, then bounds), then one second-order cone per quadratic row
    (sum_i w_i e_i^2 <= t as ||(2 sqrt(w_i) e_i, t - 1)|| <= t + 1) and one per cone row
    (||e|| <= t as (t, e) in the cone). ``kinds`` marks the entries whose multipliers count in
    a plan's sensitivity ("row", "quad" at a quadratic cone's head). Returns
    (A, b, cones, kinds, q, objective constant)."""
    n = model.n_vars
    eq, ineq = [], []  # (coef dict, rhs, kind)
    for r in model.rows:
        lo, hi = r.lo - r.expr.const, r.hi - r.expr.const
        if lo == hi:
            eq.append((r.expr.coef, hi, "row"))
            continue
        if math.isfinite(hi):
            ineq.append((r.expr.coef, hi, "row"))
        if math.isfinite(lo):
            ineq.append(({v: -a for v, a in r.expr.coef.items()}, -lo, "row"))
    for i, (lo, hi) in enumerate(zip(model.lb, model.ub)):
        if lo == hi:
            eq.append(({i: 1.0}, hi, "bound"))
            continue
        if math.isfinite(hi):
            ineq.append(({i: 1.0}, hi, "bound"))
        if math.isfinite(lo):
            ineq.append(({i: -1.0}, -lo, "bound"))
    entries, b, kinds = [], [], []
    for coef, rhs, kind in eq + ineq:
        entries.append(coef)
        b.append(rhs)
        kinds.append(kind)
    cones = [clarabel_cone("zero", len(eq)), clarabel_cone("nonneg", len(ineq))]
    for qr in model.quad_rows:
        t = qr.rhs
        neg_t = {v: -a for v, a in t.coef.items()}
        entries += [neg_t, neg_t]
        b += [t.const + 1.0, t.const - 1.0]
        kinds += ["quad", "quad-tail"]
        for w, e in qr.terms:
            k = 2.0 * math.sqrt(w)
            entries.append({v: -k * a for v, a in e.coef.items()})
            b.append(k * e.const)
            kinds.append("tail")
        cones.append(clarabel_cone("soc", 2 + len(qr.terms)))
    for cr in model.cone_rows:
        for e, kind in [(cr.rhs, "cone")] + [(e, "tail") for e in cr.terms]:
            entries.append({v: -a for v, a in e.coef.items()})
            b.append(e.const)
            kinds.append(kind)
        cones.append(clarabel_cone("soc", 1 + len(cr.terms)))
    rows, cols, vals = [], [], []
    for i, coef in enumerate(entries):
        for v, a in coef.items():
            rows.append(i)
            cols.append(v)
            vals.append(a)
    A = sp.csc_matrix((vals, (rows, cols)), shape=(len(entries), n))
    q = np.zeros(n)
    for v, a in model.objective.coef.items():
        q[v] += a
    return A, np.array(b, dtype=float), [c for c in cones if c is not None], kinds, q, model.objective.const


def clarabel_cone(kind: str, dim: int):
    import clarabel
    if dim == 0:
        return None
    return {"zero": clarabel.ZeroConeT, "nonneg": clarabel.NonnegativeConeT,
            "soc": clarabel.SecondOrderConeT}[kind](dim)


def solve(model, time_limit: float | None = None, relax: bool = False, settings: dict | None = None):
    """Solve a continuous model (or a model's relaxation, ``relax``) with Clarabel; the
    result's ``dual_bound`` is the dual objective and ``extra["conic_seconds"]`` the time spent
    building the matrices. ``settings`` are Clarabel's ``DefaultSettings`` fields."""
    import clarabel
    t0 = time.perf_counter()
    base = dict(solver="clarabel", solver_version=f"clarabel {clarabel.__version__}")
    if model.binaries and not relax:
        return SolveResult(status=Status.ERROR, message="clarabel solves continuous models only "
                           "(a mixed-integer model needs relax)", **base)
    A, b, cones, _, q, c0 = to_conic(model)
    built = time.perf_counter() - t0
    st = clarabel.DefaultSettings()
    st.verbose = False
    for key, val in (settings or {}).items():
        setattr(st, key, val)
    if time_limit is not None:
        st.time_limit = float(max(time_limit, 0.01))
    n = model.n_vars
    sol = clarabel.DefaultSolver(sp.csc_matrix((n, n)), q, A, b, cones, st).solve()
    name = str(sol.status).rsplit(".", 1)[-1]
    status = STATUSES.get(name, Status.ERROR)
    res = SolveResult(status=status, solve_seconds=time.perf_counter() - t0, nodes=0,
                      message="" if name in STATUSES else f"clarabel status {name}",
                      extra={"solver_iterations": sol.iterations, "conic_seconds": built,
                             "clarabel_status": name}, **base)
    if status is Status.OPTIMAL:
        res.values = [float(v) for v in sol.x]
        res.objective = float(sol.obj_val) + c0
        res.dual_bound = min(float(sol.obj_val_dual) + c0, res.objective)
        res.gap = 0.0
    return res


@SOLVERS.register
class ClarabelBackend(Backend):
    """``clarabel``: continuous models and relaxations only; settings are Clarabel's own
    (``DefaultSettings`` field names), not SCIP's."""

    name = "clarabel"
    usage = "clarabel"

    def solve(self, model, time_limit=None, relax=False, settings=None, initial=None,
              seed=None) -> SolveResult:
        self.check_settings(settings or {})
        return solve(model, time_limit=time_limit, relax=relax)
