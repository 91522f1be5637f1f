"""The agreement criterion: polished objectives, the same discrete plan polished to the same
cost, lower bounds never above a verified plan; and the solver backends' failures kept apart
from licence refusals."""
import pytest

from footstep_ltl import api, load, solvers
from footstep_ltl.bench.generators.stones import family, stones
from footstep_ltl.scenario import from_dict
from footstep_ltl.solvers import Status
from footstep_ltl.solvers import cvxpy_backend as cb

ALL = tuple(api.exact_encodings())  # the registry: a new encoding is run here too


def test_the_false_alarm_of_large_multipliers_is_gone():
    """Map A, goal (2, 1.5, pi/2), R1 U (R2 & X R2) at N = 10: the solvers' objectives spread by
    1.25e-6 relative (the plans lean on the circles within SCIP's feasibility tolerance, with
    multipliers of about 2000); polished, the same discrete plan costs the same to 1e-9. The
    spread shows in the formulation without the sector lever (with it, SCIP lands on the same
    values here), and under the first revision of SCIP's settings (with the second, which
    branches otherwise, they land 4e-8 apart). Two encodings, one of each kind, whose values
    are 1.0e-6 relative apart (all four spread by 1.3e-6, at twice the time)."""
    sc = load("paper-until").with_(formula="R1 U (R2 & X R2)", horizon=10)
    r1 = {"branching/relpscost/initcand": 100, "heuristics/rens/freq": 0}  # SCIP's own values
    out = api.compare(sc, ("direct", "product"), formulation="tight+theta+prune+adj+mc", reference=None,
                      relaxation=False, settings=r1)
    assert out["agree"], out["problems"]
    rows = out["rows"]
    assert {r["status"] for r in rows} == {"optimal"}
    objs = [r["objective"] for r in rows]
    assert max(objs) - min(objs) > 1e-6 * max(objs) * 0.1  # the solvers' own values do differ
    by_plan = {}
    for r in rows:
        assert r["polish_ok"] and r["polish_sensitivity"] > 100  # large multipliers
        by_plan.setdefault(r["discrete_plan"], []).append(r["objective_polished"])
    assert any(len(costs) > 1 for costs in by_plan.values())  # rows of one plan, held to 1e-9
    for costs in by_plan.values():
        assert max(costs) - min(costs) <= 1e-9 * max(costs)
    assert all(abs(r["objective_polished"] - 15.1537) < 1e-4 for r in rows)  # the independent model's value


def test_the_same_discrete_plan_is_polished_once_per_process_and_the_reuse_is_recorded(quad, monkeypatch):
    """The fixed QCQP depends on the footstep model and the binaries only: the rows of one
    instance with the same discrete plan (every encoding of one formulation) are polished by
    one solve, the later rows say so (``polish_reused``), and all get the same cost; a row
    of another formulation (the paper's reference) is another QCQP and gets its own solve."""
    from footstep_ltl import polish as pm
    calls = []
    real = pm.solve_fixed
    monkeypatch.setattr(pm, "solve_fixed", lambda m, extra=None: calls.append(1) or real(m, extra))
    rows = api.compare(quad.with_(formula="F R4", horizon=5), ALL, relaxation=False, levers=[])["rows"]
    n = len(ALL)
    assert len(rows) == n + 1 and rows[-1]["formulation"] == "paper"
    assert len({r["discrete_plan"] for r in rows[:n]}) == 1 and rows[-1]["discrete_plan"] != rows[0]["discrete_plan"]
    assert [bool(r["polish_reused"]) for r in rows] == [False] + [True] * (n - 1) + [False]
    assert 2 <= len(calls) <= 4  # one or two Clarabel routes per distinct plan
    costs = [r["objective_polished"] for r in rows[:n]]
    assert max(costs) == min(costs)


def test_the_plan_digest_names_the_formulation(quad):
    """Two formulations are two QCQPs: the same binaries under each get different digests, so
    their polished costs are never held to the same-plan tolerance."""
    sc = quad.with_(formula="F R4", horizon=5)
    a = api.solve(sc, "direct", formulation="tight")
    b = api.solve(sc, "direct", formulation="tight+mc")
    assert a["trace"] == b["trace"] and a["discrete_plan"] != b["discrete_plan"]


def test_a_degenerate_plan_with_huge_multipliers_is_not_judged_beyond_its_accuracy():
    """Three stones, F R3 at N = 5: the plan sits where a region edge and a circle meet
    (sensitivity ~7000); its polished point violates the rows by ~2e-9, so it can be cheaper
    than the plan's optimum by up to ~2e-5, and the solvers' bounds lie 2e-6 above it: within
    that allowance, above the cap of 1e-6. The verdict says it cannot judge, and why; it does
    not claim agreement, nor a disagreement the numbers do not support."""
    sc = from_dict(stones(3, 5, family("eventually-sequence", 3, 1, 5)), "stones")
    out = api.compare(sc, ("direct", "product"), reference=None, relaxation=False)
    assert all(r["status"] == "optimal" and r["polish_sensitivity"] > 1000 for r in out["rows"])
    assert out["verdict"] == "cannot judge" and out["problems"] == []
    assert all("above the cap" in r for r in out["reasons"])
    assert all(p["excess"] <= p["allowance"] or p["excess"] < 1e-5 for p in out["pairs"])


def _row(enc, status="optimal", obj=10.0, dual=10.0, polished=10.0, plan="a", sens=100.0, gap=0.0,
         residual=1e-12):
    return {"encoding": enc, "status": status, "objective": obj, "dual_bound": dual, "gap": gap,
            "objective_polished": polished, "discrete_plan": plan, "polish_sensitivity": sens,
            "trace_ok": True, "polish_ok": polished is not None, "polish_route": "clarabel",
            "objective_judged": polished, "judged_residual": residual if polished is not None else None}


def test_agree_catches_what_it_must_and_only_that():
    # solver values apart, same plan, same polished cost: agree (the spread, 1.3e-6 relative,
    # is what a plan residual of 1e-8 can move a cost of sensitivity 1e4 by)
    rows = [dict(_row("direct", obj=15.153692, dual=15.153692, polished=15.15371215, sens=1e4), plan_residual=1e-8),
            dict(_row("direct-tight", obj=15.153711, dual=15.1537108, polished=15.15371215, sens=1e4),
                 plan_residual=1e-8),
            dict(_row("product", obj=15.153708, dual=15.1537075, polished=15.15371215, sens=1e4), plan_residual=1e-8)]
    v = api.agree(rows)
    assert v.verdict == "agree" and v.problems == [] and v.reasons == [] and len(v.pairs) == 9
    # an encoding that cuts off the optimum: its bound is above another's verified plan
    v = api.agree([_row("direct", dual=10.5, obj=10.5, polished=10.5, plan="b"), _row("product")])
    assert v.verdict == "disagree" and "bounds the optimum below" in v.problems[0]
    # the same discrete plan polished to two costs
    v = api.agree([_row("direct"), _row("product", polished=10.0 + 1e-7)])
    assert v.disagree and "same discrete plan" in v.problems[0]
    # a plan where another encoding proved infeasibility; different statuses
    v = api.agree([_row("direct"), _row("product", status="infeasible", polished=None, dual=None)])
    assert v.disagree and any("proved infeasibility" in p for p in v.problems)
    # a time-limited incumbent below the proven optimum
    v = api.agree([_row("direct", plan="b"), _row("product", status="time_limit", polished=9.0, dual=5.0, plan="c")])
    assert v.disagree and "bounds the optimum below by 10" in v.problems[0]
    # an error says something; a licence refusal says nothing, so one row is left: no comparison
    assert api.agree([_row("direct"), {"encoding": "product", "status": "error", "message": "x"}]).disagree
    v = api.agree([_row("direct"), {"encoding": "product", "status": "licence_limit"}])
    assert v.verdict == "cannot judge" and "nothing to compare" in v.reasons[0]


def test_the_allowance_comes_from_the_plan_residual_and_is_capped():
    """A bound above a plan is allowed what the plan's residual times its sensitivity can
    move the cost by: with an exact plan (residual 1e-12) a bound 5e-7 relative above it
    disagrees (the old allowance, 1e-8 x sensitivity, let 1e-4 through); with a plan of
    residual 1e-7 and sensitivity 1e4 the allowance (1e-3) is above the cap (1e-5): a bound
    1e-4 above cannot be judged, one 1e-2 above disagrees."""
    exact = _row("product", sens=1e4, residual=1e-12, plan="b")
    v = api.agree([_row("direct", status="time_limit", dual=10.0 + 5e-6, obj=None, polished=None), exact])
    assert v.disagree and "allowance" in v.problems[0]
    pair = next(p for p in v.pairs if p["plan"] == "product")
    assert pair["excess"] == pytest.approx(5e-6) and pair["allowance"] < 2e-6
    loose = _row("product", sens=1e4, residual=1e-7, plan="b")
    v = api.agree([_row("direct", status="time_limit", dual=10.0 + 1e-4, obj=None, polished=None), loose])
    assert v.verdict == "cannot judge" and "above the cap" in v.reasons[0]
    v = api.agree([_row("direct", status="time_limit", dual=10.0 + 1e-2, obj=None, polished=None), loose])
    assert v.disagree
    v = api.agree([_row("direct", status="time_limit", dual=10.0 + 1e-6, obj=None, polished=None), loose])
    assert v.agree  # within the capped allowance


def test_old_tables_cached_values_and_missing_columns_never_agree():
    """A row with a plan but no judged objective (a table from before judged objectives), or
    with a polished value taken from another row, cannot be judged; with one row's objective
    and bound raised by 1 % an old table's rows still do not agree."""
    old = [{k: v for k, v in _row(e).items() if k not in ("objective_judged", "judged_residual")}
           for e in ("direct", "product")]
    v = api.agree(old)
    assert v.verdict == "cannot judge" and "older version" in v.reasons[0]
    old[1].update(objective=10.1, dual_bound=10.1)
    assert not api.agree(old).agree
    cached = [_row("direct"), {**_row("product"), "polish_cached": True}]
    v = api.agree(cached)
    assert v.verdict == "cannot judge" and "another row" in v.reasons[0]
    csv_cached = [_row("direct"), {**_row("product"), "polish_cached": "True"}]  # read back from a table
    assert api.agree(csv_cached).verdict == "cannot judge"
    # nothing proved and no plan: consistent, but nothing was checked
    limited = [{"encoding": e, "status": "time_limit", "objective": None, "dual_bound": 3.0, "gap": None,
                "trace_ok": False} for e in ("direct", "product")]
    assert api.agree(limited).verdict == "cannot judge"


def test_a_correct_optimum_is_never_lost_to_its_polish():
    """Map A, goal (2, 1.5, pi/2), G(R2 -> X R3) & F R2 at N = 9: Clarabel ends 'almost solved'
    on the plan's QCQP and its point lies outside a reachability circle by more than 1e-7; the
    polish then takes SCIP on the same fixed QCQP, and the optimum stands in every encoding."""
    sc = load("paper-until").with_(formula="G(R2 -> X R3) & F R2", horizon=9)
    out = api.compare(sc, ("direct", "product-relaxed"), reference=None, relaxation=False)
    assert out["verdict"] == "agree", out["problems"] + out["reasons"]
    for r in out["rows"]:
        assert r["status"] == "optimal" and r["plan_ok"], r["message"]
        assert r["polish_ok"] and r["judged_residual"] <= 1e-7
        assert r["objective_judged"] == pytest.approx(200.0851, abs=1e-3)


def test_when_no_polish_verifies_the_solver_plan_is_judged(quad, monkeypatch):
    """Both polish routes fail (planted): the row stays optimal, judged by the solver's own
    verified plan with its measured residual, and says so."""
    from footstep_ltl import polish as pm
    monkeypatch.setattr(pm, "solve_fixed", lambda m, extra=None: (None, "planted failure", None, None))
    monkeypatch.setattr(pm, "_solve_second", lambda m: (None, "planted failure", None))
    row = api.solve(quad.with_(formula="F R4", horizon=5), "direct")
    assert row["status"] == "optimal" and row["plan_ok"] and not row["polish_ok"]
    assert row["judged_by"] == "solver plan" and row["objective_judged"] == pytest.approx(row["objective"], rel=1e-6)
    assert row["judged_residual"] == row["plan_residual"] and "planted failure" in row["polish_message"]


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
    from footstep_ltl.bench.executor import execute
    from footstep_ltl.bench.runs import Run
    run = Run(suite="s", case="c", encoding="direct", formulation="tight", repeat=0, solver="cvxpy:SCIP",
              scenario_data=quad.with_(horizon=5).to_dict(), settings={"limits/gap": 1e-6}, relaxation=False)
    row = execute(run)
    assert row["settings_applied"] is False and row["status"] == "optimal"


def test_epigraph_slack_in_the_polish_is_not_an_error_but_a_cost_above_it_is(quad, monkeypatch):
    """An 'inaccurate' conic point may hold slack in the epigraph variables (its value above
    the plan's recomputed cost): the verified plan and its recomputed cost stand. A recomputed
    cost above the conic value would mean the model and the recomputation disagree: that
    route is rejected (and SCIP's route polishes instead)."""
    from footstep_ltl import polish as pm
    real = pm.solve_fixed
    for shift, route in ((1e-5, "clarabel"), (-1e-5, "scip")):
        monkeypatch.setattr(pm, "solve_fixed", lambda m, extra=None, s=shift: (
            lambda r: (r[0], r[1], r[2] + s, r[3]))(real(m, extra)))
        pm._POLISHED.clear()  # each planted fault polishes afresh
        row = api.solve(quad.with_(formula="F R4", horizon=5), "direct")
        assert row["polish_ok"] and row["polish_route"] == route, row["polish_message"]
        assert route == "clarabel" or "is above" in row["polish_message"]
        assert row["status"] == "optimal"


# ---- the smaller faults of a verdict -------------------------------------------------------
def test_a_loose_gap_limit_is_not_reported_optimal():
    """SCIP stopped by a suite's loose ``limits/gap`` has a plan and a bound, not a proof."""
    sc = load("paper-until").with_(formula="F R3", horizon=9)
    loose = api.solve(sc, "direct", settings={"limits/gap": 0.5}, warm_start="off", relaxation=False)
    assert loose["status"] == "gap_limit" and loose["gap"] > 1e-6 and loose["plan_ok"]
    tight = api.solve(sc, "direct", warm_start="off", relaxation=False)
    assert tight["status"] == "optimal"
    assert api.agree([loose, tight]).verdict == "agree"  # the loose bound is below the optimum


def test_overlapping_regions_are_refused(quad):
    data = quad.to_dict()
    data["regions"].append({"name": "R9", "vertices": [[0.5, 0.5], [0.9, 0.5], [0.9, 0.9]]})
    data["regions"][0] = {"name": data["regions"][0]["name"], "vertices": [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]}
    with pytest.raises(api.InputError, match="overlap"):
        from_dict(data, "t")
    touching = quad.to_dict()  # a shared edge is not an overlap
    touching["regions"] = [{"name": "A", "vertices": [[0, 0], [1, 0], [1, 1], [0, 1]]},
                           {"name": "B", "vertices": [[1, 0], [2, 0], [2, 1], [1, 1]]}]
    touching["start"] = {"left": [0.2, 0.6, 0.0], "right": [0.2, 0.2, 0.0]}
    touching["formula"] = "true"
    assert [r.name for r in from_dict(touching, "t").regions] == ["A", "B"]


def test_fixings_are_checked_against_the_bounds(quad):
    m = api.build(quad.with_(horizon=5), "direct").model
    b = next(i for i, t in enumerate(m.vtype) if t == "B" and m.ub[i] == 1.0)
    with pytest.raises(ValueError, match="outside"):
        m.fixed({b: 2.0})
    with pytest.raises(ValueError, match="binary"):
        m.fixed({b: 0.5})
    assert m.fixed({b: 1.0 + 1e-9}).lb[b] == 1.0  # within the rounding tolerance: onto the bound


def test_an_inexact_polish_gives_way_to_the_more_exact_route():
    """grid-b under stutter, ((!(G5 | G8)) U (G G5)) M true at N = 6 with its campaign goal:
    Clarabel ends 'almost solved' at a point that verifies at 1e-7 but violates the rows by
    4.5e-8 (sensitivity 1e4), 9e-5 below SCIP's proven bound, which could not be judged. The
    polish then tries SCIP on the fixed QCQP and takes the point of least residual: the
    rows agree."""
    from footstep_ltl.bench.cross import random_goal
    grid = load("grid-b")
    sc = grid.with_(formula="((!(G5 | G8)) U (G G5)) M true", horizon=6, goal=random_goal(grid, 22, 87))
    out = api.compare(sc, ("direct-tight", "product"), semantics="stutter", reference=None, relaxation=False)
    assert out["verdict"] == "agree", out["reasons"]
    for r in out["rows"]:
        assert r["polish_status"].startswith("clarabel:optimal_inaccurate") and r["polish_route"] != "clarabel"
        assert r["polish_residual"] < 1e-8


def test_a_plan_judged_far_above_its_own_proof_is_not_called_the_optimum():
    """Map B, F R5 at N = 15: SCIP's polish route stopped at its limit holding a feasible point
    of cost 64.35 while the plan's optimum is 3.3554; that point was taken as the polished
    cost, every row polished to it, and the rows agreed on 64.35. An optimal row's judged cost
    must lie within its allowance of its own proof (gap, and sensitivity times the larger of the
    solver plan's and the judged point's residuals); beyond that and the cap it cannot be
    judged. Within the allowance it agrees as before."""
    far = [_row(e, obj=3.355444, dual=3.355444, polished=64.349926) for e in ("direct", "product")]
    v = api.agree(far)
    assert v.verdict == "cannot judge" and "not shown to be the optimum" in v.reasons[0]
    # 5e-5 above the proof: within sensitivity 1e4 x the solver plan's residual 1e-8, agree
    near = [dict(_row(e, polished=10.0 + 5e-5, sens=1e4), plan_residual=1e-8) for e in ("direct", "product")]
    assert api.agree(near).agree
    # the same excess with an exact solver plan: above the allowance and the cap (1e-5)
    exact = [dict(r, plan_residual=1e-12) for r in near]
    assert api.agree(exact).verdict == "cannot judge"
    # the proof's own slack (objective - bound, within the solver's gap) is allowed: the
    # solver's plan costs what the polish found, 5e-5 above the bound; read from the row's
    # numbers, so an empty gap column (a CSV's NaN) changes nothing
    slack = [dict(r, objective=10.0 + 5e-5, gap=5e-6) for r in exact]
    assert api.agree(slack).agree
    assert api.agree([dict(r, gap=float("nan")) for r in slack]).agree
    # a gap column that claims slack the numbers do not have gives none
    assert api.agree([dict(r, gap=1e-5) for r in exact]).verdict == "cannot judge"
    # a sensitivity unknown (no conic solve gave multipliers) explains nothing beyond the cap:
    # the case above with Clarabel failed and SCIP's route taken; within the cap it agrees
    unknown = [dict(r, polish_sensitivity=None, polish_route="scip") for r in far]
    v = api.agree(unknown)
    assert v.verdict == "cannot judge" and "sensitivity is unknown" in v.reasons[0]
    within = [dict(_row(e, polished=10.0 + 5e-6, sens=None), plan_residual=1e-8) for e in ("direct", "product")]
    assert api.agree(within).agree  # 5e-7 relative, within the cap (1e-6)


def test_scips_polish_route_takes_a_point_only_with_its_proof(monkeypatch):
    """At its time limit SCIP may hold any feasible point; the polish takes it only when SCIP's
    gap proves it optimal within POLISH_SCIP_GAP."""
    from footstep_ltl import polish as pm
    from footstep_ltl.solvers.base import SolveResult
    got = {}
    monkeypatch.setattr(solvers, "solve", lambda *a, **k: got["res"])
    got["res"] = SolveResult(Status.TIME_LIMIT, objective=64.35, dual_bound=0.0, gap=1.0, values=[1.0])
    x, status, value = pm._solve_second(None)
    assert x is None and value is None and "not proved optimal" in status
    got["res"] = SolveResult(Status.TIME_LIMIT, objective=3.0, dual_bound=None, gap=None, values=[1.0])
    x, status, value = pm._solve_second(None)
    assert x is None and "gap unknown" in status
    got["res"] = SolveResult(Status.TIME_LIMIT, objective=3.0, dual_bound=3.0, gap=1e-9, values=[1.0])
    assert pm._solve_second(None) == ([1.0], "time_limit", 3.0)
    got["res"] = SolveResult(Status.OPTIMAL, objective=3.0, dual_bound=3.0, gap=0.0, values=[2.0])
    assert pm._solve_second(None) == ([2.0], "optimal", 3.0)
