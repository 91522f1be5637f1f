"""Polishing a plan: with its discrete choices fixed, the convex QCQP that remains, solved to
high accuracy by an interior-point conic solver, and the result verified at a strict tolerance.

Why: a MIP solver's plan satisfies its rows within the solver's feasibility tolerance (SCIP's
``numerics/feastol``, 1e-8 here). The plans lean on the reachability circles, and with the
goal weight of 300 the circles' multipliers are large, so a 1e-8 slack moves the objective by
about 1e-5: two encodings that found the same plan report objectives that differ in the sixth
digit. The polished objective removes that noise: it is the cost of a plan that satisfies
every row to the interior-point solver's accuracy (about 1e-9), recomputed from the footsteps.

What is fixed: every binary of the *footstep model* (regions H, sin/cos segments S and C, the
feet under contact ordering), read from the solver's solution. The encoding's own variables
are left out: they constrain only H (and the feet), and the plan's trace is checked against
the formula separately. So two encodings that chose the same discrete plan polish the very
same QCQP, and get the same polished objective.
"""
from __future__ import annotations

from collections import OrderedDict
import copy
import hashlib
import json
import time

import numpy as np
import scipy.sparse as sp

from .encodings.footstep import build_cached, scenario_key
from .solvers.clarabel import to_conic
from .verify import check_geometry, objective, residual
from .tolerances import (POLISH_KTRATIO, POLISH_OBJ_RTOL, POLISH_REGULARISATION, POLISH_SCIP_FEASTOL,
                         POLISH_SCIP_GAP, POLISH_SOLVER_TOL, POLISH_TOL)

#: the conic solver that polishes (Clarabel, an interior-point solver; cvxpy depends on it
#: too) and its settings
POLISH_SOLVER = "CLARABEL"
POLISH_SETTINGS = {"tol_gap_abs": POLISH_SOLVER_TOL, "tol_gap_rel": POLISH_SOLVER_TOL,
                   "tol_feas": POLISH_SOLVER_TOL, "tol_ktratio": POLISH_KTRATIO, "max_iter": 500}
#: the second route, when Clarabel's point does not verify: SCIP on the same fixed QCQP (a
#: convex problem, solved by outer approximation) at a feasibility tolerance ten times below
#: the MIP's, so that its point verifies at POLISH_TOL
SECOND_SOLVER = "scip"
SECOND_SETTINGS = {"numerics/feastol": POLISH_SCIP_FEASTOL, "limits/gap": POLISH_SCIP_GAP}
#: seconds of SCIP's second route; a point it holds at the limit is taken only when its gap is
#: within POLISH_SCIP_GAP (then verified like any other)
SECOND_TIME_LIMIT = 1.0
#: between the two: Clarabel again with a smaller static regularisation (its default is 1e-8),
#: which often turns an "almost solved" point into a solved one at a few milliseconds
REGULARISED_SETTINGS = {"static_regularization_constant": POLISH_REGULARISATION}
#: the conic solver's statuses whose point is taken (and then verified): Clarabel calls a
#: point "inaccurate" when it misses the tolerances above by a little; the strict
#: verification below, not the status, decides whether the plan is good
POLISH_STATUSES = ("optimal", "optimal_inaccurate")


def discrete_plan(fm, values) -> dict[int, float]:
    """The footstep model's binaries at the solution, rounded: {variable index: 0 or 1}."""
    m = fm.model
    return {i: float(round(values[i])) for i, t in enumerate(m.vtype) if t == "B"}


def plan_digest(plan: dict[int, float], model_key: str = "") -> str:
    """A short fingerprint of a discrete plan of one footstep model (``model_key``: the
    scenario without its formula, and the formulation): the same digest means the same
    binaries of the same model, hence the same fixed QCQP."""
    bits = "".join("1" if plan[i] > 0.5 else "0" for i in sorted(plan))
    return hashlib.sha1((model_key + "|" + bits).encode()).hexdigest()[:16]


def polish(scenario, formulation: str, model, values, trace, feet) -> dict:
    """Polish the solution ``values`` of ``model`` (the footstep model of ``scenario`` in
    ``formulation`` with an encoding's variables after it): the fixed QCQP solved by Clarabel
    and, while the point does not verify at POLISH_TOL, is only "almost solved", or is too
    inexact for the agreement criterion to judge by (:func:`_exact_enough`), by Clarabel with
    a smaller regularisation, then by SCIP; of the points that verify, the one of least
    residual is taken. The fixed QCQP depends on the footstep model and the discrete plan
    only, not on the encoding, so a plan polished before in this process (another encoding's
    row of the same instance, the same binaries, trace and feet) is not solved again: the same
    input, the same deterministic answer. Returns the row's polish columns: objective_polished (None when
    no route verified), polish_ok, polish_route, polish_status, polish_residual (the polished
    point's largest row violation), polish_sensitivity, polish_seconds, polish_message,
    discrete_plan, footsteps_polished, polish_reused (the plan was polished before here). A
    polish that fails says nothing against the solver's plan, which is verified on its own."""
    t0 = time.perf_counter()
    fm = footstep_model(scenario, formulation)
    n = fm.model.n_vars
    out = {"objective_polished": None, "polish_ok": False, "polish_route": None, "polish_status": None,
           "polish_residual": None, "polish_sensitivity": None, "polish_message": "",
           "discrete_plan": None, "footsteps_polished": None}
    if model.names[:n] != fm.model.names:
        out["polish_message"] = "the model does not start with the footstep model"
        return _timed(out, t0)
    plan = discrete_plan(fm, values)
    out["discrete_plan"] = plan_digest(plan, scenario_key(scenario, formulation))
    key = (out["discrete_plan"], json.dumps([trace, feet]))
    if key in _POLISHED:
        _POLISHED.move_to_end(key)
        return _timed({**copy.deepcopy(_POLISHED[key]), "polish_reused": True}, t0)
    _polish_plan(scenario, fm, plan, trace, feet, out)
    out["polish_reused"] = False
    _POLISHED[key] = copy.deepcopy(out)
    while len(_POLISHED) > POLISHED_CACHE_SIZE:
        _POLISHED.popitem(last=False)
    return _timed(out, t0)


#: polish columns by (discrete plan digest, trace and feet): see :func:`polish`
_POLISHED: OrderedDict = OrderedDict()
POLISHED_CACHE_SIZE = 256


def _polish_plan(scenario, fm, plan, trace, feet, out: dict) -> None:
    """The routes of :func:`polish` on one discrete plan, into ``out``."""
    fixed = fm.model.fixed(plan)
    messages, statuses = [], []
    best = None
    for route in ("clarabel", "clarabel-regularised", SECOND_SOLVER):
        if route == "clarabel":
            x, status, value, sigma = solve_fixed(fixed)
            out["polish_sensitivity"] = sigma
        elif route == "clarabel-regularised":
            x, status, value, sigma = solve_fixed(fixed, REGULARISED_SETTINGS)
            if out["polish_sensitivity"] is None:
                out["polish_sensitivity"] = sigma
        else:
            x, status, value = _solve_second(fixed)
        statuses.append(f"{route}:{status}")
        if x is None:
            messages.append(f"{route}: status {status} on the plan's QCQP")
            continue
        res = _judge(scenario, fm, x, value, trace, feet)
        if not res["ok"]:
            messages.append(f"{route}: {res['message']}")
            continue
        if best is None or res["residual"] < best[1]["residual"]:
            best = (route, res)
        if status == "optimal" and _exact_enough(res, out["polish_sensitivity"]):
            break  # the next route is tried for a failed, inaccurate or too inexact point only
    if best is not None:
        route, res = best
        out.update(objective_polished=res["cost"], polish_ok=True, polish_route=route,
                   polish_residual=res["residual"], footsteps_polished=res["poses"])
    out["polish_status"] = "; ".join(statuses)
    out["polish_message"] = "; ".join(messages)


#: a polished point is exact enough when its residual times the sensitivity (what the
#: agreement criterion allows a bound above it) is within this share of the cap on that
#: allowance (footstep_ltl.agreement.ALLOWANCE_CAP, relative to the cost)
EXACT_SHARE = 0.5


def _exact_enough(res, sigma) -> bool:
    from .agreement import ALLOWANCE_CAP
    if sigma is None:
        return res["residual"] == 0.0
    return sigma * res["residual"] <= EXACT_SHARE * ALLOWANCE_CAP * max(1.0, abs(res["cost"]))


def _judge(scenario, fm, x, value, trace, feet) -> dict:
    """A polished point checked: verified at POLISH_TOL and its cost recomputed."""
    poses = [(fm.x[k].value(x), fm.y[k].value(x), fm.theta[k].value(x)) for k in range(fm.N)]
    errors = check_geometry(scenario, poses, trace, feet, tol=POLISH_TOL)
    cost = objective(scenario, poses)
    # the solver's value sums the epigraph variables t >= each cost term: an inaccurate point
    # may leave slack in them (value above the cost), which says nothing against the verified
    # plan, whose recomputed cost is what is reported; a cost above the value would mean the
    # model and the recomputation disagree
    if cost > value + POLISH_OBJ_RTOL * max(1.0, abs(cost)):
        errors.append(f"recomputed cost {cost:.10g} is above the solver's {value:.10g}")
    return {"ok": not errors, "cost": cost, "residual": residual(scenario, poses, trace, feet),
            "poses": [list(p) for p in poses], "message": "; ".join(errors)}


def _solve_second(model):
    """(values, status, objective) of the fixed QCQP by SCIP at SECOND_SETTINGS. A point is
    taken only with SCIP's proof that it is optimal within POLISH_SCIP_GAP: at the time limit
    SCIP may hold a feasible point far above the optimum (a heuristic's, with no row violated),
    whose cost is not the plan's optimum, so such a point is refused with its gap."""
    from . import solvers
    res = solvers.solve(model, SECOND_SOLVER, time_limit=SECOND_TIME_LIMIT, settings=SECOND_SETTINGS,
                        relax=True)
    status = str(res.status)
    if res.values is None or status not in ("optimal", "time_limit", "gap_limit"):
        return None, status, None
    if status != "optimal" and not (res.gap is not None and res.gap <= POLISH_SCIP_GAP):
        gap = "unknown" if res.gap is None else f"{res.gap:.2g}"
        return None, f"{status} (gap {gap}: not proved optimal)", None
    return list(res.values), status, res.objective


_MODELS: dict = {}


def footstep_model(scenario, formulation: str):
    """The footstep model (rows only, no result) of a scenario, kept per process (read, never
    changed); from the build the run's own model began with (:func:`build_cached`)."""
    key = scenario_key(scenario, formulation)
    if key not in _MODELS:
        if len(_MODELS) > 16:
            _MODELS.clear()
        _MODELS[key] = build_cached(scenario, formulation)
    return _MODELS[key]


def _timed(out: dict, t0: float) -> dict:
    out["polish_seconds"] = time.perf_counter() - t0
    return out


def solve_fixed(model, extra: dict | None = None):
    """(values, status, objective, sensitivity) of the fixed model by Clarabel; values None
    when it found no optimum. The sensitivity is the sum of the magnitudes of the rows'
    multipliers (bounds excluded: solvers keep them exactly): to first order, a plan that
    satisfies every row within eps can be cheaper than the optimum by at most
    sensitivity * eps."""
    import clarabel
    A, b, cones, kinds, q, c0 = to_conic(model)
    st = clarabel.DefaultSettings()
    st.verbose = False
    for key, val in {**POLISH_SETTINGS, **(extra or {})}.items():
        setattr(st, key, val)
    n = model.n_vars
    sol = clarabel.DefaultSolver(sp.csc_matrix((n, n)), q, A, b, cones, st).solve()
    status = {clarabel.SolverStatus.Solved: "optimal",
              clarabel.SolverStatus.AlmostSolved: "optimal_inaccurate"}.get(sol.status, str(sol.status))
    if status not in POLISH_STATUSES:
        return None, status, None, None
    x, z = np.array(sol.x), np.array(sol.z)
    sigma = float(sum(abs(z[i]) for i, k in enumerate(kinds) if k == "row")
                  + sum(abs(z[i] + z[i + 1]) for i, k in enumerate(kinds) if k == "quad"))
    return [float(v) for v in x], status, float(q @ x + c0), sigma
