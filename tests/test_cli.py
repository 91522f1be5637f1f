"""The command line: JSON keys, exit codes, bad input refused in one line with exit code 2."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

from footstep_ltl import api

from footstep_ltl.cli import main
from footstep_ltl.scenario import scenario_dir

DATA = Path(__file__).parent / "data"
QUAD = str(DATA / "quad.toml")
#: the same map on the fixed-heading model, for the tests of what a command prints and passes on
QUAD_FIXED = str(DATA / "quad-fixed.toml")

SOLVE_KEYS = {"scenario", "formula", "encoding", "formulation", "solver", "status", "objective",
              "dual_bound", "gap", "build_seconds", "solve_seconds", "nodes", "binaries",
              "continuous", "constraints", "trace", "trace_ok", "footsteps"}


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_solve_json_and_plot(capsys, tmp_path):
    png = tmp_path / "plan.png"
    code, out, _ = run(capsys, "solve", QUAD, "--formula", "R1 U R2", "--json", "--plot", str(png))
    assert code == 0
    row = json.loads(out)
    assert SOLVE_KEYS <= set(row)
    assert row["status"] == "optimal" and row["trace_ok"] is True
    assert len(row["footsteps"]) == 6 and len(row["trace"]) == 6
    assert png.stat().st_size > 10_000


@pytest.mark.fast
def test_solve_human_summary(capsys):
    code, out, _ = run(capsys, "solve", QUAD, "--encoding", "product")
    assert code == 0
    assert "status optimal" in out and "trace verified: True" in out


@pytest.mark.fast
def test_infeasible_is_proven_exit_0(capsys):
    code, out, _ = run(capsys, "solve", QUAD, "--formula", "F(R1 & R2)", "--json")
    assert code == 0 and json.loads(out)["status"] == "infeasible"


@pytest.mark.fast
def test_time_limit_is_reported_as_such(capsys):
    # the paper's until scenario does not close in 0.2 s: exit 1, never "optimal"
    code, out, _ = run(capsys, "solve", "paper-until", "--time-limit", "0.2", "--json")
    row = json.loads(out)
    assert code == 1 and row["status"] == "time_limit"
    if row["footsteps"] is not None:  # an incumbent, verified like any plan
        assert row["trace_ok"] is True and row["gap"] is not None


def test_compare_json(capsys):
    code, out, _ = run(capsys, "compare", QUAD_FIXED, "--formula", "(R1 | R4) U R2", "--json")
    res = json.loads(out)
    assert code == 0 and res["agree"] is True
    from footstep_ltl.encodings.footstep import DEFAULT_FORMULATION
    assert [(r["encoding"], r["formulation"]) for r in res["rows"]] == (
        [(e, DEFAULT_FORMULATION) for e in api.default_encodings()]
        + [("direct", f"{DEFAULT_FORMULATION}+{lv}") for lv in api.extra_levers(DEFAULT_FORMULATION)]
        + [("direct", "paper")])  # the registry's encodings, a row per extra lever, the reference last
    assert res["verdict"] == "agree" and res["pairs"]
    for r in res["rows"]:
        assert SOLVE_KEYS | {"encoding_binaries", "automaton_states", "automaton_transitions",
                             "translate_seconds"} <= set(r)
    assert next(r for r in res["rows"] if r["encoding"] == "product")["automaton_states"] >= 2


def _write(tmp_path, text):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    return str(p)


GOOD = (DATA / "quad.toml").read_text()


@pytest.mark.parametrize("mutate, message", [
    (lambda s: s.replace('horizon = 6', ''), "missing key(s): horizon"),
    (lambda s: 'colour = "red"\n' + s, "unknown key(s): colour"),
    (lambda s: s.replace('horizon = 6', 'horizon = 2'), "horizon must be from 3"),
    (lambda s: s.replace('goal = [1.35, 0.3, 0.0]', 'goal = [nan, 0.3, 0.0]'), "non-finite"),
    (lambda s: s.replace('formula = "F R4"', 'formula = "F (R4"'), "cannot parse"),
    (lambda s: s.replace('formula = "F R4"', 'formula = "F R9"'), "R9 is neither an operator nor a proposition"),
    (lambda s: s.replace('vertices = [[1.05, 0.65], [1.6, 0.65], [1.6, 1.4], [1.05, 1.4]]',
                         'vertices = [[1.05, 0.65], [1.6, 0.65], [1.2, 0.9], [1.05, 1.4]]'), "not convex"),
    (lambda s: s.replace('vertices = [[1.05, 0.65], [1.6, 0.65], [1.6, 1.4], [1.05, 1.4]]',
                         'vertices = [[1.0, 1.0], [2.0, 2.0], [3.0, 3.0]]'), "empty polygon"),
    (lambda s: s.replace('box = [0.0, 1.0, 0.0, 1.0]', 'box = [1.0, 0.0, 0.0, 1.0]'), "empty box"),
    (lambda s: s.replace('[start]', '[start]\nmiddle = [0, 0, 0]'), "unknown key(s) in [start]"),
    (lambda s: s.replace('horizon = 6', 'horizon = 6\n[[broken'), "invalid TOML"),
])
def test_bad_scenarios_refused(capsys, tmp_path, mutate, message):
    path = _write(tmp_path, mutate(GOOD))
    code, out, err = run(capsys, "solve", path)
    assert code == 2
    assert message in err and path in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


@pytest.mark.parametrize("argv, message", [
    (["solve", QUAD, "--encoding", "nope"], "unknown encoding"),
    (["solve", QUAD, "--formulation", "loose"], "unknown formulation"),
    (["solve", QUAD, "--solver", "magic"], "unknown solver"),
    (["solve", QUAD, "--solver", "cvxpy:NOTASOLVER"], "not installed"),
    (["solve", QUAD, "--time-limit", "-1"], "positive"),
    (["solve", QUAD, "--goal", "1,2"], "--goal"),
    (["solve", QUAD, "--horizon", "x"], "integer"),
    (["solve", QUAD, "--formula", "{a;b}"], "SERE"),
    (["compare", QUAD, "--encodings", "direct,bogus"], "unknown encoding"),
    (["solve", "no/such/file.toml"], "no such scenario file"),
    (["frobnicate"], "invalid choice"),
])
def test_bad_flags_refused(capsys, argv, message):
    code, out, err = run(capsys, *argv)
    assert code == 2 and message in err
    assert len(err.strip().splitlines()) == 1


def test_console_script_exit_code_and_no_traceback(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "footstep_ltl.cli", "solve", QUAD, "--horizon", "1"],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr


def test_shipped_scenarios_load():
    from footstep_ltl import load
    names = sorted(p.stem for p in scenario_dir().glob("*.toml"))
    assert {"paper-liveness", "paper-until", "paper-timed", "map-c-stride", "map-d-contact"} <= set(names)
    for n in names:
        load(n)
    assert load("paper-timed").formula == "G[6:14] R2"
    assert load("paper-liveness").horizon == 18 and load("paper-until").horizon == 13


def test_cvxpy_backend_agrees_with_scip(capsys):
    from footstep_ltl import api, load
    sc = load(DATA / "quad.toml").with_(formula="R1 U R2", horizon=5)
    a = api.solve(sc, "direct-tight", solver="scip", relaxation=False)
    b = api.solve(sc, "direct-tight", solver="cvxpy:SCIP")
    assert a["status"] == b["status"] == "optimal" and b["trace_ok"] and b["plan_ok"]
    assert abs(a["objective"] - b["objective"]) <= 1e-5 * max(1, a["objective"])
    assert b["relaxation_bound"] <= b["objective"] + 1e-6


_TIME_LIMIT_RUN = """
import json, sys
from footstep_ltl import api, load

seen = []
real = api.relaxation_row
def spy(inst, time_limit, row):  # the relaxation's budget, and what the run had spent by then
    seen.append({"limit": time_limit, "solve_seconds": row["solve_seconds"]})
    return real(inst, time_limit, row)
api.relaxation_row = spy
sc = load(sys.argv[1]).with_(horizon=10)
row = api.solve(sc, "direct", "paper", time_limit=2.0, warm_start="off")
print(json.dumps({"seen": seen, "row": row}, default=str))
"""


def test_the_time_limit_bounds_the_whole_run():
    """A 2 s limit on an instance whose solve runs into it (paper formulation): the relaxation
    gets what the solve left, not the limit again (it used to get 2 s more). Asserted on the
    budget handed over, not on a time measured, so no machine's speed or load changes the
    verdict. In a fresh interpreter, so that nothing of an earlier test is in the run."""
    out = subprocess.run([sys.executable, "-c", _TIME_LIMIT_RUN, QUAD], capture_output=True, text=True,
                         timeout=600, check=True).stdout
    res = json.loads(out.strip().splitlines()[-1])
    row, seen = res["row"], res["seen"]
    assert row["status"] == "time_limit" and len(seen) == 1
    limit = seen[0]["limit"]
    assert limit is not None and limit <= 2.0 - seen[0]["solve_seconds"] + 1e-9, seen
    parts = sum(row.get(k) or 0.0 for k in ("translate_seconds", "build_seconds", "solve_seconds",
                                             "verify_seconds", "polish_seconds", "relaxation_seconds"))
    # the parts are timed on the wall clock (the solver's default) or in CPU time, never more
    # than the run's wall time (on a loaded machine the wall time exceeds the CPU time)
    assert parts <= row["run_wall_seconds"] + 0.05
    assert row["relaxation_status"] == "time_limit"  # stopped or not started: never a bound claimed
    assert row["relaxation_bound"] is None


def test_cross_refuses_the_flags_it_does_not_use(capsys, tmp_path):
    """cross used to accept --formula, --json, --seed with a formula file and --size without
    --random, and ignore them (or record a seed that drew nothing)."""
    f = tmp_path / "f.txt"
    f.write_text("F R4\n")
    base = ["cross", QUAD, "--formulas", str(f), "--horizon", "5", "--encodings", "direct",
            "--out", str(tmp_path / "x.csv"), "--quiet"]
    for extra, flag, says in ((["--formula", "F R4"], "--formula", "--random, --patterns or --formulas"),
                              (["--json"], "--json", "no JSON output"),
                              (["--seed", "1"], "--seed", "--formula-seed"),
                              (["--size", "1:2"], "--size", "only with --random")):
        code, out, err = run(capsys, *base, *extra)
        assert code == 2 and err.startswith(f"footstep-ltl: error: {flag}: ") and says in err, err
        assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x.csv").exists()
    suite = tmp_path / "rs.toml"
    suite.write_text(f'name = "rs"\n[cross]\nscenario = "{QUAD}"\nhorizon = 5\nrandom = 1\nencodings = ["direct"]\n')
    for flag in (["--seeds", "2"], ["--repeat", "2"]):
        code, _, err = run(capsys, "bench", str(suite), "--out", str(tmp_path / "rs.csv"), *flag)
        assert code == 2 and err.startswith(f"footstep-ltl: error: {flag[0]}: a cross-check suite does not use it")
    # a cross-check suite runs on a cluster like any suite: its address is checked before any run
    code, _, err = run(capsys, "bench", str(suite), "--out", str(tmp_path / "rs.csv"), "--cluster", "no address")
    assert code == 2 and err.startswith("footstep-ltl: error: --cluster: 'no address' is not a scheduler address")
    code, _, err = run(capsys, "bench", str(suite), "--out", str(tmp_path / "rs.csv"), "--cluster",
                       "tcp://127.0.0.1:1", "--jobs", "2")
    assert code == 2 and err.startswith("footstep-ltl: error: --jobs: a run on --cluster") and "not both" in err
    assert not (tmp_path / "rs.csv").exists()
    code, _, err = run(capsys, "patterns", "visit", "--times", "2")
    assert code == 2 and "--times: only with locations" in err


def test_cross_and_bench_in_a_fresh_folder_make_their_results_folder(capsys, tmp_path, monkeypatch):
    """The default tables are results/NAME.csv: in a folder without results/ it is made (the
    error used to name --out, a flag never given); cross runs with a time limit by default."""
    monkeypatch.chdir(tmp_path)
    f = tmp_path / "f.txt"
    f.write_text("F R4\n")
    code, out, err = run(capsys, "cross", QUAD, "--formulas", str(f), "--horizon", "5",
                         "--encodings", "direct,direct-tight", "--reference", "none", "--quiet")
    assert code == 0, err
    from footstep_ltl.bench.table import read
    df = read(tmp_path / "results" / "cross-quad.csv")
    assert len(df) == 2 and (df["time_limit"] == 60.0).all()
    (tmp_path / "results").rename(tmp_path / "elsewhere")
    (tmp_path / "results").write_text("a file")
    code, out, err = run(capsys, "cross", QUAD, "--formulas", str(f), "--horizon", "5",
                         "--encodings", "direct,direct-tight", "--reference", "none")
    assert code == 2 and "--out" not in err and "results is not a folder" in err


def test_cross_says_when_randltl_makes_fewer_formulas_than_asked(capsys, tmp_path):
    """Tree size 1 over the four regions of quad allows 6 distinct formulas (the four atoms,
    true and false): asked for 7, cross says so in its own words; Spot's warning stays out."""
    code, out, err = run(capsys, "cross", QUAD, "--random", "7", "--size", "1:1", "--formula-seed", "1",
                         "--horizon", "5", "--encodings", "direct", "--out", str(tmp_path / "x.csv"), "--quiet")
    assert code == 0
    assert "randltl made only 6 distinct formulas of the 7 asked" in out and "6 formulas x 1 encodings" in out
    assert "could not generate" not in err and err == ""


def test_solver_seed_reaches_solve_and_compare(capsys):
    code, out, _ = run(capsys, "solve", QUAD_FIXED, "--solver-seed", "3", "--json")
    assert code == 0 and json.loads(out)["solver_seed"] == 3
    code, out, _ = run(capsys, "compare", QUAD_FIXED, "--encodings", "direct,product", "--solver-seed", "2", "--json")
    assert code == 0 and {r["solver_seed"] for r in json.loads(out)["rows"]} == {2}


@pytest.mark.fast
def test_the_compare_table_stays_aligned_with_long_configuration_names(capsys):
    """A lever's row (direct/tight+...+hull) and a long polish route used to push the columns
    after them to the right on their line only."""
    from footstep_ltl.cli import print_table
    rows = [{"encoding": "direct", "formulation": "tight", "status": "optimal", "judged_by": "polish:clarabel"},
            {"encoding": "direct", "formulation": "tight+theta+prune+adj+mc+sector+hull", "status": "optimal",
             "judged_by": "polish:clarabel-regularised"}]
    print_table(rows)
    lines = capsys.readouterr().out.splitlines()
    starts = {line.index("optimal") if "optimal" in line else line.index("status") for line in lines}
    assert len(starts) == 1 and len({len(line) for line in lines}) == 1, lines
