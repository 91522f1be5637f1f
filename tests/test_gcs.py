"""The graph of convex sets: cone rows in every backend, product-gcs's relaxation as a bound,
its rounding, and the gcs method's certificate (and its refusal to certify what it cannot)."""
from __future__ import annotations

from pathlib import Path

import pytest

from footstep_ltl import api, gcs, load
from footstep_ltl import solvers
from footstep_ltl.encodings.model import Model
from footstep_ltl.scenario import from_dict
from footstep_ltl.solvers import Status
from footstep_ltl.tolerances import MIP_GAP

DATA = Path(__file__).parent / "data"


def test_a_cone_row_means_the_same_to_every_backend():
    """min -x - y s.t. ||(x, y)|| <= 2 z, z <= 0.5: relaxed, z = 0.5 and the optimum is
    -sqrt(2) at x = y = sqrt(2)/2; with z binary, z = 0 forces x = y = 0 (optimum 0)."""
    m = Model()
    x, y = m.add_var("x", "C", -5, 5), m.add_var("y", "C", -5, 5)
    z = m.binary("z", "g")
    m.le(z, 0.5)
    m.add_cone([x, y], 2 * z)
    m.objective = -1 * x - y
    rel = {s: solvers.solve(m, s, relax=True).objective for s in ("scip", "clarabel", "cvxpy:CLARABEL")}
    for s, v in rel.items():
        assert v == pytest.approx(-2 ** 0.5, abs=1e-6), s
    assert solvers.solve(m, "scip").objective == pytest.approx(0.0, abs=1e-7)
    # clarabel refuses a mixed-integer model instead of answering its relaxation
    assert solvers.solve(m, "clarabel").status is Status.ERROR


@pytest.mark.parametrize("path", ["quad.toml", "quad-fixed.toml"])
def test_the_relaxation_bounds_the_optimum_and_the_rounding_finds_it(path):
    sc = load(DATA / path)
    bnb = api.solve(sc, warm_start="off", relaxation=False)
    row = api.solve(sc, warm_start="gcs", relaxation=False)
    assert row["status"] == bnb["status"] == "optimal"
    assert row["objective_judged"] == pytest.approx(bnb["objective_judged"], rel=1e-6)
    assert row["plan_ok"] and row["trace_ok"]
    # the bound is below the optimum and close to it (measured: gaps 8.6e-5 and 4.4e-4)
    assert row["gcs_bound"] <= bnb["objective_judged"] * (1 + 1e-7)
    assert row["gcs_bound"] >= 0.99 * bnb["objective_judged"]
    assert row["gcs_plans"] >= 1 and row["gcs_objective"] >= row["gcs_bound"]
    # not within 1e-6: the solver went on and proved the optimum itself
    assert not row["gcs_certified"] and row["gcs_gap"] > MIP_GAP


def _one_region(formula: str, horizon: int = 5) -> object:
    data = load(DATA / "quad-fixed.toml").to_dict()
    data.update(name="one-region", formula=formula, horizon=horizon, goal=[0.5, 0.5, 0.0])
    data["regions"] = [r for r in data["regions"] if r["name"] == "R1"]
    data.pop("mission", None)
    return from_dict(data)


def test_a_graph_with_one_path_is_certified_without_branching():
    """One region, the fixed heading: the graph is one path, its relaxation is the problem
    itself, and the rounded plan meets the bound: certified, no node searched."""
    sc = _one_region("G R1")
    row = api.solve(sc, warm_start="gcs", relaxation=False)
    bnb = api.solve(sc, warm_start="off", relaxation=False)
    assert row["gcs_certified"] and row["status"] == "optimal" and row["nodes"] == 0
    assert row["solver"] == "scip" and row["gcs_gap"] <= MIP_GAP
    assert row["objective_judged"] == pytest.approx(bnb["objective_judged"], rel=1e-6)
    assert row["dual_bound"] == pytest.approx(row["gcs_bound"])


def test_an_unsatisfiable_formula_has_no_path():
    sc = _one_region("X[!] X[!] X[!] X[!] X[!] R1")  # strong X past the last footstep (N = 5)
    inst = api.build(sc, "product-gcs")
    assert inst.facts["gcs_edges"] == 0
    row = api.solve(sc, warm_start="gcs", relaxation=False)
    assert row["status"] == "infeasible" and not row["gcs_certified"]


def test_a_wrong_rounding_is_caught_by_the_plan_check(monkeypatch):
    """Planted: every rounded path is sent through the wrong region at its last footstep. The
    plan check refuses them all, so nothing is certified and the solver finds the optimum."""
    real = gcs.fixings

    def wrong(fm, graph, path):
        fix = real(fm, graph, path)
        k = fm.N - 1
        for r, hs in fm.H.items():
            fix[fm.model.var_index(hs[k])] = 1.0 if r == "R3" else 0.0
        return fix
    monkeypatch.setattr(gcs, "fixings", wrong)
    sc = load(DATA / "quad-fixed.toml")
    row = api.solve(sc, warm_start="gcs", relaxation=False)
    assert row["gcs_candidates"] >= 1 and row["gcs_plans"] == 0 and row["gcs_objective"] is None
    assert not row["gcs_certified"] and row["status"] == "optimal" and row["plan_ok"]


def test_a_bound_above_the_plan_is_never_taken_as_a_proof(monkeypatch):
    """Planted: the relaxation's bound is only 'almost solved' (Clarabel's looser accuracy):
    it is reported but neither certifies nor becomes the row's dual bound."""
    real = solvers.clarabel.solve

    def almost(*a, **k):
        res = real(*a, **k)
        res.extra["clarabel_status"] = "AlmostSolved"
        return res
    monkeypatch.setattr(solvers.clarabel, "solve", almost)
    row = api.solve(_one_region("G R1"), warm_start="gcs", relaxation=False)
    assert row["gcs_bound"] is not None and not row["gcs_certified"]
    assert row["nodes"] is not None and row["solver"] == "scip" and row["status"] == "optimal"


def test_solve_method_gcs_on_the_command_line(capsys):
    from footstep_ltl.cli import main
    assert main(["solve", str(DATA / "quad-fixed.toml"), "--method", "gcs"]) == 0
    out = capsys.readouterr().out
    assert "graph of convex sets" in out and "relaxation bound" in out
    assert main(["solve", str(DATA / "quad-fixed.toml"), "--method", "gcs", "--warm-start", "on"]) == 2
    err = capsys.readouterr().err
    assert "--method gcs" in err and "Traceback" not in err


def test_gcs_bounds_of_a_table_sit_between_the_relaxations_and_the_optimum(tmp_path):
    import pandas as pd
    from footstep_ltl.bench.gcs_bounds import gcs_bounds, instances, summary
    sc = load(DATA / "quad-fixed.toml")
    rows = []
    for enc in ("direct", "direct-tight"):
        r = api.solve(sc, encoding=enc, warm_start="off")
        rows.append({**r, "instance_digest": "q", "case": "quad-fixed", "scenario_data": sc.to_dict()})
    df = pd.DataFrame(rows)
    out = gcs_bounds(df)
    assert len(out) == 1 and out.gcs_status.iloc[0] == "Solved"
    o = out.iloc[0]
    assert o.relaxation_direct <= o.gcs_bound <= o.optimum * (1 + 1e-7)
    assert 0 <= o.gcs_gap < o.best_other_gap
    assert "1 instances, 1 with a bound Clarabel calls solved" in summary(out)
    assert "a disagreement) on 0 of the 1 bounded" in summary(out)
    wrong = out.assign(gcs_gap=-1e-3)  # a bound above the optimum is named
    assert "a disagreement) on 1 of the 1 bounded: quad-fixed" in summary(wrong)
    with pytest.raises(Exception, match="relaxation_bound"):
        instances(df.drop(columns=["relaxation_bound"]))


def test_gcs_bounds_resume_bounds_only_the_missing_instances(tmp_path, monkeypatch, capsys):
    import pandas as pd
    from footstep_ltl.bench import gcs_bounds
    from footstep_ltl.cli import main
    sc = load(DATA / "quad-fixed.toml")
    r = api.solve(sc, encoding="direct", warm_start="off")
    from footstep_ltl.bench.table import appender
    table = tmp_path / "t.csv"
    sink = appender(table)
    for d in ("a", "b"):
        sink.append({**r, "instance_digest": d, "case": d, "scenario_data": sc.to_dict()})
    out = tmp_path / "b.csv"
    assert main(["gcs-bounds", str(table), "--out", str(out), "--quiet"]) == 0
    full = pd.read_csv(out)
    lines = out.read_text().splitlines(keepends=True)
    out.write_text("".join(lines[:2]))  # as if stopped after the first instance
    calls = []
    real = gcs_bounds.bound
    monkeypatch.setattr(gcs_bounds, "bound", lambda *a, **k: calls.append(a) or real(*a, **k))
    assert main(["gcs-bounds", str(table), "--out", str(out), "--resume", "--quiet"]) == 0
    assert len(calls) == 1
    again = pd.read_csv(out)
    assert list(again.instance_digest) == ["a", "b"]
    pd.testing.assert_frame_equal(again.drop(columns="gcs_seconds"), full.drop(columns="gcs_seconds"))
    assert again.gcs_seconds.iloc[0] == full.gcs_seconds.iloc[0]  # the kept row is the old one
    assert "2 instances, 2 with a bound" in capsys.readouterr().out
    assert main(["gcs-bounds", str(table), "--resume", "--quiet"]) == 2
    assert "--resume" in capsys.readouterr().err
    assert main(["gcs-bounds", str(table), "--out", str(table), "--resume", "--quiet"]) == 2
    assert "not a gcs-bounds table" in capsys.readouterr().err
