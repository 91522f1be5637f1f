"""The agreement criterion: polished objectives, the same discrete plan polished to the same
cost, lower bounds never above a verified plan; and the solver backends' failures kept apart
from licence refusals."""
import pytest

from footstep_ltl import api, load, solvers
from footstep_ltl.bench.generators.stones import family, stones
from footstep_ltl.scenario import from_dict
from footstep_ltl.solvers import Status
from footstep_ltl.solvers import cvxpy_backend as cb

ALL = ("direct", "direct-tight", "product", "product-relaxed")


def test_the_false_alarm_of_large_multipliers_is_gone():
    """Map A, goal (2, 1.5, pi/2), R1 U (R2 & X R2) at N = 10: the solvers' objectives spread by
    1.25e-6 relative (the plans lean on the circles within SCIP's feasibility tolerance, with
    multipliers of about 2000); polished, the same discrete plan costs the same to 1e-9. The
    spread shows in the formulation without the sector lever (with it, SCIP lands on the same
    values here)."""
    sc = load("paper-until").with_(formula="R1 U (R2 & X R2)", horizon=10)
    out = api.compare(sc, ALL, formulation="tight+theta+prune+adj+mc")
    assert out["agree"], out["problems"]
    rows = out["rows"]
    assert {r["status"] for r in rows} == {"optimal"}
    objs = [r["objective"] for r in rows]
    assert max(objs) - min(objs) > 1e-6 * max(objs) * 0.1  # the solvers' own values do differ
    by_plan = {}
    for r in rows:
        assert r["polish_ok"] and r["polish_sensitivity"] > 100  # large multipliers
        by_plan.setdefault(r["discrete_plan"], []).append(r["objective_polished"])
    for costs in by_plan.values():
        assert max(costs) - min(costs) <= 1e-9 * max(costs)
    assert all(abs(r["objective_polished"] - 15.1537) < 1e-4 for r in rows)  # the independent model's value


def test_the_same_discrete_plan_polishes_to_the_same_cost(quad):
    rows = api.compare(quad.with_(formula="F R4", horizon=5), ALL)["rows"]
    assert len({r["discrete_plan"] for r in rows}) == 1
    costs = [r["objective_polished"] for r in rows]
    assert max(costs) - min(costs) <= 1e-9 * max(costs)
    assert [r["polish_cached"] for r in rows] == [False, True, True, True]


def test_a_degenerate_plan_with_huge_multipliers_still_agrees():
    """Three stones, F R3 at N = 5: the plan sits where a region edge and a circle meet, Clarabel
    ends 'inaccurate' and its polished cost is below SCIP's bound by 2e-6 relative; the
    criterion allows what a 1e-8 violation can move the cost by (sensitivity ~6000)."""
    sc = from_dict(stones(3, 5, family("eventually-sequence", 3, 1, 5)), "stones")
    out = api.compare(sc, ("direct", "product"))
    assert out["agree"], out["problems"]
    assert all(r["polish_sensitivity"] > 1000 for r in out["rows"])


def _row(enc, status="optimal", obj=10.0, dual=10.0, polished=10.0, plan="a", sens=100.0, gap=0.0):
    return {"encoding": enc, "status": status, "objective": obj, "dual_bound": dual, "gap": gap,
            "objective_polished": polished, "discrete_plan": plan, "polish_sensitivity": sens,
            "trace_ok": True, "polish_ok": True}


def test_agree_catches_what_it_must_and_only_that():
    # the numbers: solver values apart, same plan, same polished cost: agree
    rows = [_row("direct", obj=15.153692, dual=15.153692, polished=15.15371215),
            _row("direct-tight", obj=15.153711, dual=15.1537108, polished=15.15371215),
            _row("product", obj=15.153708, dual=15.1537075, polished=15.15371215)]
    assert api.agree(rows) == (True, [])
    # an encoding that cuts off the optimum: its bound is above another's verified plan
    bad = [_row("direct", dual=10.5, obj=10.5, polished=10.5, plan="b"), _row("product")]
    ok, problems = api.agree(bad)
    assert not ok and "bounds the optimum below" in problems[0]
    # the same discrete plan polished to two costs
    ok, problems = api.agree([_row("direct"), _row("product", polished=10.0 + 1e-7)])
    assert not ok and "same discrete plan" in problems[0]
    # a plan where another encoding proved infeasibility; different statuses
    ok, problems = api.agree([_row("direct"), _row("product", status="infeasible", polished=None, dual=None)])
    assert not ok and any("proved infeasibility" in p for p in problems)
    # a time-limited incumbent below the proven optimum
    ok, problems = api.agree([_row("direct", plan="b"),
                              _row("product", status="time_limit", polished=9.0, dual=5.0, plan="c")])
    assert not ok and "bounds the optimum below by 10" in problems[0]
    # a licence refusal says nothing; an error says something
    assert api.agree([_row("direct"), {"encoding": "product", "status": "licence_limit"}])[0]
    assert not api.agree([_row("direct"), {"encoding": "product", "status": "error", "message": "x"}])[0]


# ---- the cvxpy backend: explicit about what it does ----------------------------------------
def _tiny(quad):
    return api.build(quad.with_(horizon=5), "direct").model


def test_cvxpy_failures_are_errors_whatever_their_message(quad, monkeypatch):
    import cvxpy as cp

    def fail(self, *a, **k):
        raise cp.error.SolverError("Solver 'SCIP' failed: license problem, community edition")
    monkeypatch.setattr(cp.Problem, "solve", fail)
    res = solvers.solve(_tiny(quad), "cvxpy:SCIP")
    assert res.status == Status.ERROR and "solver error" in res.message  # not licence_limit


def test_licence_refusals_are_identified_by_error_code():
    model = api.build(load("paper-timed"), "direct").model  # 611 variables, over both licences
    for name in ("CPLEX", "GUROBI"):
        if name not in __import__("cvxpy").installed_solvers():
            pytest.skip(f"{name} not installed")
        res = solvers.solve(model, f"cvxpy:{name}")
        assert res.status == Status.LICENCE_LIMIT, res.message
        assert str(cb.LICENCE_CODES[name]) in res.message
    assert cb._licence_probe("CPLEX", 10, 10) == ""  # small models are not refused


def test_cvxpy_time_limits_settings_and_nodes_are_explicit(quad, monkeypatch):
    import cvxpy as cp
    model = _tiny(quad)
    seen = {}
    real = cp.Problem.solve

    def spy(self, *a, **k):
        seen.update(k)
        return real(self, *a, **k)
    monkeypatch.setattr(cp.Problem, "solve", spy)
    res = solvers.solve(model, "cvxpy:SCIP", time_limit=12.5)
    assert seen["scip_params"]["limits/time"] == 12.5
    assert res.nodes is None and "solver_iterations" in res.extra  # iterations are not nodes
    assert res.status == Status.OPTIMAL and res.gap == cb.MIP_GAP and res.dual_bound is None
    with pytest.raises(api.InputError, match="no time limit"):
        solvers.solve(model, "cvxpy:SCS", time_limit=5)
    with pytest.raises(api.InputError, match="takes no solver settings"):
        solvers.solve(model, "cvxpy:SCIP", settings={"limits/gap": 1e-6})


def test_the_harness_records_settings_it_could_not_apply(quad):
    from footstep_ltl.bench.harness import execute
    from footstep_ltl.bench.runs import Run
    run = Run(suite="s", case="c", encoding="direct", formulation="tight", repeat=0, solver="cvxpy:SCIP",
              scenario_data=quad.with_(horizon=5).to_dict(), settings={"limits/gap": 1e-6}, relaxation=False)
    row = execute(run)
    assert row["settings_applied"] is False and row["status"] == "optimal"


def test_epigraph_slack_in_the_polish_is_not_an_error_but_a_cost_above_it_is(quad, monkeypatch):
    """An 'inaccurate' conic point may hold slack in the epigraph variables (its value above
    the plan's recomputed cost): the verified plan and its recomputed cost stand. A recomputed
    cost above the conic value would mean the model and the recomputation disagree."""
    from footstep_ltl import polish as pm
    real = pm._solve_fixed
    for shift, ok in ((1e-5, True), (-1e-5, False)):
        pm._CACHE.clear()
        monkeypatch.setattr(pm, "_solve_fixed", lambda m, s=shift: (lambda r: (r[0], r[1], r[2] + s, r[3]))(real(m)))
        row = api.solve(quad.with_(formula="F R4", horizon=5), "direct")
        assert row["polish_ok"] is ok, row["polish_message"]
        assert ok or "is above" in row["polish_message"]
    pm._CACHE.clear()
