"""Seeded suites, the statistics of a table, its figures, and the report: regenerated from the
saved table alone, in a process that cannot import any solver or Spot."""
import math
from pathlib import Path
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from footstep_ltl.bench import harness, stats
from footstep_ltl.bench.summary import statistics
from footstep_ltl.bench.table import read
from footstep_ltl.cli import main

DATA = Path(__file__).parent / "data"

#: what the report must run without
BLOCKED = ("pyscipopt", "cvxpy", "spot", "cplex", "gurobipy")

BLOCKER = f'''
import sys
class Blocker:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in {BLOCKED!r}:
            raise ImportError("blocked: " + name)
        return None
sys.meta_path.insert(0, Blocker())
from footstep_ltl.bench.report import write_report
write_report(sys.argv[1], sys.argv[2], sys.argv[3])
assert not any(m.split(".")[0] in {BLOCKED!r} for m in sys.modules), sorted(sys.modules)
'''


@pytest.fixture(scope="module")
def seeded_table(tmp_path_factory):
    """A suite run with 2 seeds through the command line: 2 encodings on an instance where
    SCIP branches, one where it does not."""
    tmp = tmp_path_factory.mktemp("seeded")
    suite = tmp / "seeded.toml"
    suite.write_text(f'''
name = "seeded"
encodings = ["direct", "product-relaxed"]
time_limit = 60.0

[[cases]]
name = "two"
scenario = "{DATA / 'quad.toml'}"
formula = "F R4 & F R3"
horizon = 7

[[cases]]
scenario = "{DATA / 'quad-fixed.toml'}"
horizon = 5
''')
    out = tmp / "seeded.csv"
    assert main(["bench", str(suite), "--seeds", "2", "--out", str(out), "--quiet"]) == 0
    return suite, out


def test_seeds_flag_runs_every_configuration_with_every_seed(seeded_table):
    suite, out = seeded_table
    df = read(out)
    assert len(df) == 2 * 2 * 2
    assert sorted(df.groupby(["case", "encoding"])["solver_seed"].apply(sorted).map(tuple).unique()) == [(0, 1)]
    assert (df["command"] == f"footstep-ltl bench {suite} --seeds 2 --out {out} --quiet").all()
    # resuming with the same seeds has nothing left to do; a third seed runs only seed 2
    runs = harness.load_suite(str(suite), seeds=3).runs
    assert len(runs) == 12 and {r.solver_seed for r in runs} == {0, 1, 2}
    left = [r for r in runs if r.key() not in harness.done_keys(out)]
    assert {r.solver_seed for r in left} == {2} and len(left) == 4


def test_report_regenerates_from_the_table_without_any_solver(seeded_table, tmp_path):
    _, table = seeded_table
    out = tmp_path / "report"
    command = f"footstep-ltl report {table} --out {out}"
    blocked = subprocess.run([sys.executable, "-c", BLOCKER, str(table), str(out), command],
                             capture_output=True, text=True, timeout=300)
    assert blocked.returncode == 0, blocked.stderr[-3000:]
    first = {p.name: p.read_bytes() for p in out.iterdir()}
    assert main(["report", str(table), "--out", str(out)]) == 0
    again = {p.name: p.read_bytes() for p in out.iterdir()}
    assert first == again  # the same text and the same figures, byte for byte
    text = first["report.md"].decode()
    for part in ("## How this was measured", "SCIP 10", "Seeds: 0, 1", "footstep-ltl bench", "## Method",
                 "![performance-profile](performance-profile.png)", "![variability](variability.png)",
                 "![anytime-two](anytime-two.png)", "| direct | product-relaxed | 2 |", "Wilcoxon"):
        assert part in text, part
    assert {"performance-profile.png", "variability.png", "cactus.png", "anytime-two.png"} <= set(first)


def test_figures_draw_the_profile_variability_and_anytime_plots(seeded_table, tmp_path):
    _, table = seeded_table
    assert main(["figures", str(table), "--out", str(tmp_path)]) == 0
    names = {p.name for p in tmp_path.iterdir()}
    assert {"performance-profile.png", "variability.pdf", "anytime-two.png", "anytime-quad.png"} <= names
    summary = (tmp_path / "summary.md").read_text()
    assert "## Statistics" in summary and "| direct | 2 | 4 | 4 |" in summary


def _table(times_a, times_b, status_b=None, limit=10.0):
    """A synthetic table: configurations a and b on instances i0.. x seed 0."""
    rows = []
    for enc, times in (("a", times_a), ("b", times_b)):
        for i, t in enumerate(times):
            st = (status_b or {}).get(i, "optimal") if enc == "b" else "optimal"
            rows.append({"case": f"i{i}", "encoding": enc, "status": st, "solve_seconds": t, "nodes": 10 * t,
                         "time_limit": limit, "solver_seed": 0, "objective": 1.0, "plan_ok": True,
                         "incumbent_trace": [[t / 2, 2.0], [t, 1.0]]})
    return pd.DataFrame(rows)


def test_shifted_geometric_mean_and_its_bootstrap_interval():
    assert stats.shifted_geomean([1.0, 3.0], 1.0) == pytest.approx(math.sqrt(2 * 4) - 1)
    x = np.array([0.5, 1.0, 2.0, 8.0, 3.0])
    lo, hi = stats.bootstrap_interval(x, 1.0)
    assert lo <= stats.shifted_geomean(x, 1.0) <= hi
    assert (lo, hi) == stats.bootstrap_interval(x, 1.0)  # a fixed seed: the same every time


def test_time_limited_runs_count_at_the_limit_and_pairs_are_tested():
    # b is slower on all 8 instances and stops at the limit on one: PAR1 counts it at 10 s
    a = [1.0, 2.0, 1.5, 3.0, 0.5, 2.5, 1.2, 0.8]
    b = [2 * t for t in a]
    b[3] = 60.0
    rn = stats.runs(_table(a, b, status_b={3: "time_limit"}))
    assert rn.loc[(rn["config"] == "b") & (rn["case"] == "i3"), "time"].item() == 10.0
    assert not rn.loc[(rn["config"] == "b") & (rn["case"] == "i3"), "solved"].item()
    pw = stats.pairwise(rn).iloc[0]
    assert pw["instances"] == 8 and pw["nonzero"] == 8 and pw["ratio"] > 1.5
    assert pw["p"] == pytest.approx(2 / 2 ** 8)  # exact test: all 8 differences of one sign
    assert stats.verdict(pw).startswith("a is faster than b (ratio ")
    conf = stats.per_configuration(rn).set_index("config")
    assert conf.loc["b", "solved"] == 7 and conf.loc["a", "solved"] == 8
    # the primal integral is recomputed from the traces: half the time at gap 1/2, then 0
    assert rn.loc[rn["config"] == "a", "primal_integral_best"].to_numpy() == pytest.approx(
        [t / 2 + t / 4 for t in a])


def test_ties_and_mixed_results_are_no_significant_difference():
    same = stats.pairwise(stats.runs(_table([1.0, 2.0, 3.0], [1.0, 2.0, 3.0]))).iloc[0]
    assert same["nonzero"] == 0 and math.isnan(same["p"]) and "no difference to test" in stats.verdict(same)
    mixed = stats.pairwise(stats.runs(_table([1.0, 2.0, 3.0, 4.0], [1.5, 1.5, 3.5, 3.5]))).iloc[0]
    assert mixed["p"] >= 0.05 and stats.verdict(mixed).startswith("no significant difference")
    assert "| a | b | 4 | 4 |" in statistics(_table([1.0, 2.0, 3.0, 4.0], [1.5, 1.5, 3.5, 3.5]))


def test_holm_adjustment():
    assert list(stats.holm([0.01, 0.04, 0.03])) == pytest.approx([0.03, 0.06, 0.06])
    assert math.isnan(stats.holm([0.01, math.nan])[1])


def _seeded(times_a, times_b, seeds, noise=0.0, **kw):
    """``_table`` with every instance run with ``seeds`` seeds, seed s's time scaled by
    1 + noise * s (the solver's path changes, the instance does not)."""
    df = _table(times_a, times_b, **kw)
    out = []
    for s in range(seeds):
        d = df.copy()
        d["solver_seed"] = s
        d["solve_seconds"] = d["solve_seconds"] * (1 + noise * s)
        out.append(d)
    return pd.concat(out, ignore_index=True)


def test_seed_duplicates_of_an_instance_do_not_change_a_p_values_sample_size():
    """The instance is the unit: 8 instances with 5 seeds each are 8 samples, not 40. b is
    slower on every instance, so the exact two-sided test over 8 gives 2 / 2^8 whatever the
    seeds (over 40 runs it would give a far smaller p)."""
    a = [1.0, 2.0, 1.5, 3.0, 0.5, 2.5, 1.2, 0.8]
    b = [2 * t for t in a]
    one = stats.pairwise(stats.runs(_seeded(a, b, 1))).iloc[0]
    five = stats.pairwise(stats.runs(_seeded(a, b, 5, noise=0.03))).iloc[0]
    assert one["p"] == pytest.approx(2 / 2 ** 8) and five["p"] == pytest.approx(2 / 2 ** 8)
    assert one["instances"] == five["instances"] == 8 and five["runs"] == 40
    assert five["ratio"] == pytest.approx(one["ratio"], rel=0.02)
    assert "| a | b | 8 | 8 |" in statistics(_seeded(a, b, 5, noise=0.03))


def test_the_bootstrap_resamples_instances_with_all_their_seeds():
    """Copies of an instance's runs under more seeds add no information about other
    instances: the interval over 4 instances is the same with 1 seed or with 6 identical
    ones (resampling runs would narrow it), and equals the bootstrap of the 4 instance means."""
    a, b = [0.5, 2.0, 8.0, 30.0], [1.0, 3.0, 9.0, 20.0]
    one = stats.per_configuration(stats.runs(_seeded(a, b, 1))).set_index("config")
    six = stats.per_configuration(stats.runs(_seeded(a, b, 6))).set_index("config")
    assert six.loc["a", "time_ci"] == pytest.approx(one.loc["a", "time_ci"])
    assert six.loc["a", "runs"] == 24 and six.loc["a", "instances"] == 4
    assert one.loc["a", "time_ci"] == pytest.approx(stats.bootstrap_interval(a, stats.TIME_SHIFT))
    assert six.loc["a", "nodes_ci"] == pytest.approx(one.loc["a", "nodes_ci"])
    # with seeds that differ, each instance counts once, at its mean over its seeds
    rn = stats.runs(_seeded(a, b, 3, noise=0.5))
    per = stats.instances(rn)
    means = per[per["config"] == "a"]["time"].to_numpy()
    conf = stats.per_configuration(rn).set_index("config")
    assert conf.loc["a", "time_ci"] == pytest.approx(stats.bootstrap_interval(means, stats.TIME_SHIFT))


def test_runs_without_a_plan_are_censored_at_the_limit_in_the_anytime_means():
    """b finds no plan on i3 within the 10 s limit (a finds one): its first plan counts at
    10 s and its primal gap is 1 throughout, instead of the run dropping out of b's means."""
    a = [1.0, 2.0, 1.5, 3.0]
    df = _table(a, a, status_b={3: "time_limit"})
    df["first_plan_seconds"] = df["solve_seconds"] / 2
    hard = (df["encoding"] == "b") & (df["case"] == "i3")
    df.loc[hard, ["first_plan_seconds", "objective", "plan_ok"]] = [math.nan, math.nan, False]
    df["incumbent_trace"] = [None if h else tr for h, tr in zip(hard, df["incumbent_trace"])]
    conf = stats.per_configuration(stats.runs(df)).set_index("config")
    fp = [t / 2 for t in a[:3]] + [10.0]
    assert conf.loc["b", "first_plan_sgm"] == pytest.approx(stats.shifted_geomean(fp, stats.TIME_SHIFT))
    assert conf.loc["b", "no_plan"] == 1 and conf.loc["a", "no_plan"] == 0
    pi = [t / 2 + t / 4 for t in a[:3]] + [10.0]  # gap 1 over the whole 10 s
    assert conf.loc["b", "primal_integral_sgm"] == pytest.approx(stats.shifted_geomean(pi, stats.TIME_SHIFT))
    assert conf.loc["b", "first_plan_sgm"] > conf.loc["a", "first_plan_sgm"]
    assert "| runs without a plan |" in statistics(df)


def test_the_spread_over_seeds_has_its_own_table():
    a, b = [1.0, 2.0], [1.0, 2.0]
    df = _seeded(a, b, 3, noise=1.0)  # seed s takes (1 + s) times as long
    spread = stats.seed_spread(stats.runs(df)).set_index("config")
    assert spread.loc["a", "widest"] == "i1" and spread.loc["a", "seeds"] == 3
    assert spread.loc["a", "max_ratio"] == pytest.approx((6.0 + 1) / (2.0 + 1))
    assert "| a | 2 | 3 | " in statistics(df) and "Spread over seeds" in statistics(df)


def test_figures_draw_a_table_with_a_translation_stopped_by_the_limit(tmp_path, monkeypatch):
    """A run whose Spot translation hit the limit has no model (no binaries, no rows, no solve
    time): the figures and the summary draw it as '-' and do not stop."""
    import importlib
    from footstep_ltl.bench import harness
    from footstep_ltl.bench.figures import draw_all
    from footstep_ltl.timelimit import timeout_error
    tr = importlib.import_module("footstep_ltl.automata.translate")
    monkeypatch.setattr(tr, "with_time_limit", lambda fn, args, limit, what, memory_limit=None: (_ for _ in ()).throw(timeout_error(what, limit)))
    tr._CACHE.clear()
    suite = tmp_path / "t.toml"
    quad = Path(__file__).parent / "data" / "quad.toml"
    suite.write_text(f'name = "t"\nencodings = ["direct-tight", "product"]\ntime_limit = 20.0\n\n'
                     f'[[cases]]\nscenario = "{quad}"\nhorizon = 5\nformula = "F R4"\n')
    out = tmp_path / "t.csv"
    rows = harness.run_runs(harness.load_suite(str(suite)).runs, out, quiet=True)
    assert [r["status"] for r in rows] == ["optimal", "time_limit"] and rows[1].get("binaries") is None
    draw_all(out, tmp_path / "fig")
    line = next(ln for ln in (tmp_path / "fig" / "summary.md").read_text().splitlines() if "| product |" in ln)
    assert "time_limit" in line and "- (+-)" in line and "nan" not in line


@pytest.mark.fast
def test_the_wall_time_breakdown_names_what_no_column_holds():
    """Per configuration and in total: each part's seconds and share of the rows' wall time,
    and the wall time left outside the parts (never negative on a row whose parts exceed it)."""
    from footstep_ltl.bench.report import time_breakdown
    rows = [{"case": "a", "encoding": "direct", "formulation": "tight", "status": "optimal", "build_seconds": 1.0,
             "solve_seconds": 6.0, "polish_seconds": 1.0, "run_wall_seconds": 10.0},
            {"case": "b", "encoding": "direct", "formulation": "tight", "status": "optimal", "build_seconds": 0.5,
             "solve_seconds": 4.0, "polish_seconds": 0.5, "run_wall_seconds": 4.0}]  # CPU parts > wall
    lines = time_breakdown(pd.DataFrame(rows))
    total = [line for line in lines if line.startswith("| all |")][0].split(" | ")
    assert total[1:3] == ["2", "14.0"]
    assert total[3:] == ["1.5 (11%)", "10.0 (71%)", "1.5 (11%)", "2.0 (14%) |"]  # b's excess counts 0, not -1
    assert time_breakdown(pd.DataFrame(rows).drop(columns="run_wall_seconds")) == []
