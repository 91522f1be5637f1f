"""Benchmark harness: suites, resume after an interruption, Dask, cross-check, figures."""
import os
from pathlib import Path
import platform

import pandas as pd
import pytest
import spot

from footstep_ltl import api
from footstep_ltl.bench import cross as cross_mod
from footstep_ltl.bench import executor, harness
from footstep_ltl.cli import main
from footstep_ltl.bench.table import read
from footstep_ltl.encodings.base import Encoding
from footstep_ltl.scenario import from_dict
from footstep_ltl.solvers import scip

DATA = Path(__file__).parent / "data"


def _suite(tmp_path, repeat=1, encodings='["direct-tight", "product-relaxed"]'):
    p = tmp_path / "tiny.toml"
    p.write_text(f'''
name = "tiny"
encodings = {encodings}
repeat = {repeat}
time_limit = 60.0

[[cases]]
scenario = "{DATA / 'quad-fixed.toml'}"
horizons = [5, 6]

[[cases]]
name = "until"
scenario = "{DATA / 'quad-fixed.toml'}"
formula = "(R1 | R4) U R2"
horizon = 5
''')
    return p


def test_suite_expands_cases_and_writes_rows(tmp_path):
    suite = harness.load_suite(str(_suite(tmp_path)))
    assert len(suite.runs) == 3 * 2
    out = tmp_path / "t.csv"
    before = pd.Timestamp.now(tz="UTC")
    rows = harness.run_runs(suite.runs, out, quiet=True)
    df = read(out)
    assert len(df) == len(rows) == 6
    # where and how each row was measured, with the values of this run
    assert (df["suite"] == "tiny").all() and (df["repeat"] == 0).all() and df["seed"].isna().all()
    assert (df["solver_name"] == "scip").all() and (df["solver"] == "scip").all()
    assert (df["solver_version"] == scip.version()).all() and scip.version().startswith("SCIP ")
    assert (df["spot_version"].astype(str) == spot.version()).all()  # "2.13" reads back as a number
    assert (df["python_version"] == platform.python_version()).all()
    assert df["machine"].str.endswith(f"({os.cpu_count()} cores)").all() and (df["cores"] == os.cpu_count()).all()
    assert (df["time_limit"] == 60.0).all() and (df["threads"] == 1).all() and (df["jobs"] == 1).all()
    started = pd.to_datetime(df["start_time"], utc=True)
    assert started.between(before - pd.Timedelta(seconds=1), pd.Timestamp.now(tz="UTC")).all()
    assert (df["settings"] == "{}").all() and (df["semantics"] == "ltlf").all()
    # the figures of compare: sizes as the encodings predict, times measured, plans verified
    for r in rows:
        inst = api.build(from_dict(r["scenario_data"], r["case"]), r["encoding"])
        assert r["binaries"] == inst.model.binaries and r["constraints"] == inst.model.constraints
    assert (df["encoding_binaries"] == 0).all()  # both encodings add no binaries
    assert (df.loc[df["encoding"] == "direct-tight", "translate_seconds"] == 0).all()
    # a translation spends time once; a cache hit (the same formula earlier in this process)
    # reports none, and says so
    prod = df[df["encoding"] == "product-relaxed"]
    assert prod["translation_cached"].notna().all()
    assert (prod.loc[~prod["translation_cached"].astype(bool), "translate_seconds"] > 0).all()
    assert (prod.loc[prod["translation_cached"].astype(bool), "translate_seconds"] == 0).all()
    # build time is wall time less the translation's own wall time: never negative, never clamped
    assert (df["build_seconds"] > 0).all()
    assert (df["solve_seconds"] >= 0).all() and df["solve_seconds"].sum() > 0
    assert set(df["status"]) == {"optimal"} and df["trace_ok"].all() and df["plan_ok"].all()
    assert list(df["case"]) == ["quad-N5"] * 2 + ["quad-N6"] * 2 + ["until"] * 2
    assert df["trace"].map(len).min() >= 5          # plans are stored for the figures
    assert not harness.group_agreement(df.to_dict("records"))


def test_interrupted_run_loses_nothing_and_resume_skips_done_rows(tmp_path, monkeypatch):
    suite = harness.load_suite(str(_suite(tmp_path)))
    out = tmp_path / "t.csv"
    real = executor.execute
    calls = {"n": 0}

    def interrupted(run):
        calls["n"] += 1
        if calls["n"] == 4:
            raise KeyboardInterrupt
        return real(run)

    monkeypatch.setattr(executor, "execute", interrupted)
    with pytest.raises(KeyboardInterrupt):
        harness.run_runs(suite.runs, out, quiet=True)
    assert len(read(out)) == 3                       # every finished row is on disk
    monkeypatch.setattr(executor, "execute", real)
    again = harness.run_runs(harness.load_suite(str(_suite(tmp_path))).runs, out, resume=True, quiet=True)
    assert len(again) == 3                           # only the missing runs
    df = read(out)
    assert len(df) == 6
    assert not df.duplicated(["case", "encoding", "repeat"]).any()


def test_dask_local_cluster_streams_rows_into_the_table(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    suite = harness.load_suite(str(_suite(tmp_path)))
    out = tmp_path / "d.csv"
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cl:
        rows = harness.run_runs(suite.runs[:2], out, cluster=cl.scheduler_address, quiet=True)
    df = read(out)
    assert len(rows) == len(df) == 2
    assert set(df["status"]) <= {"optimal", "infeasible"}
    assert df["jobs"].str.startswith("dask:").all()


def test_bench_cli_and_figures_from_saved_table(tmp_path, capsys):
    out = tmp_path / "tiny.csv"
    assert main(["bench", str(_suite(tmp_path)), "--out", str(out), "--quiet"]) == 0
    figdir = tmp_path / "fig"
    # the figures come from the table alone: solving is made impossible while drawing
    import footstep_ltl.solvers as solvers
    orig = solvers.solve
    solvers.solve = lambda *a, **k: (_ for _ in ()).throw(AssertionError("figures must not solve"))
    try:
        assert main(["figures", str(out), "--out", str(figdir)]) == 0
    finally:
        solvers.solve = orig
    names = {p.name for p in figdir.iterdir()}
    for stem in ("time-vs-horizon", "binaries-vs-horizon", "cactus", "time-breakdown",
                 "relaxation-gaps", "time-vs-relaxation-gap", "plan-until"):
        assert f"{stem}.png" in names and f"{stem}.pdf" in names, stem
    assert all((figdir / n).stat().st_size > 5000 for n in names if not n.endswith(".md"))
    summary = (figdir / "summary.md").read_text()
    assert "| quad-N5 | direct-tight |" in summary and "ratio" in summary


def test_a_table_of_many_cases_gets_its_per_case_figures_on_request(tmp_path, capsys, monkeypatch):
    """Per-case figures (plans, anytime plots, per-case panels) are drawn by default only up to
    PER_CASE_LIMIT cases, so figures and report scale with the table; --per-case draws them."""
    from footstep_ltl.bench import figures
    out = tmp_path / "tiny.csv"
    assert main(["bench", str(_suite(tmp_path)), "--out", str(out), "--quiet"]) == 0
    monkeypatch.setattr(figures, "PER_CASE_LIMIT", 1)  # three cases: "many" here
    per_case = ("plan-", "anytime-", "time-breakdown", "relaxation-gaps")
    for extra, drawn in (([], False), (["--per-case"], True)):
        for cmd in ("figures", "report"):
            d = tmp_path / f"{cmd}{len(extra)}"
            assert main([cmd, str(out), "--out", str(d), *extra]) == 0
            names = [p.name for p in d.iterdir()]
            assert any(n.startswith(per_case) for n in names) is drawn, (cmd, extra, names)
            assert any(n.startswith("cactus") for n in names) or cmd == "report"
        text = (tmp_path / f"report{len(extra)}" / "report.md").read_text()
        assert ("`report --per-case` draws them" in text) is not drawn


def test_cross_agrees_on_random_formulas(quad_fixed):
    res = cross_mod.cross(quad_fixed.with_(horizon=5), 6, seed=11, size=(4, 10), quiet=True)
    assert res["counts"]["disagree"] == 0
    assert len(res["rows"]) == 6 * (len(api.default_encodings()) + 1)  # and the reference row
    assert {r["formulation"] for r in res["rows"]} == {api.DEFAULT_FORMULATION, api.REFERENCE_FORMULATION}
    assert res["formulas"] == cross_mod.random_formulas(quad_fixed.region_names, 6, 11, (4, 10))


class _ForgetsTheFormula(Encoding):
    """A deliberately wrong encoding: adds nothing, so it ignores every specification."""
    name = "forgetful"

    def encode(self, fm, formula, **options):
        return {}


def test_cross_and_compare_report_a_wrong_encoding(quad_fixed, monkeypatch, capsys):
    monkeypatch.setitem(api.ENCODINGS, "forgetful", _ForgetsTheFormula)
    res = cross_mod.cross(quad_fixed, 1, 0, encodings=["direct-tight", "forgetful"], formulas=["F R4"], quiet=True,
                          reference=None)
    assert res["counts"]["disagree"] == 1
    problems = res["disagreements"][0]["problems"]
    # its plan is optimal for the solver but violates the formula: verification turns it into
    # an error (never reported as optimal), and the error is a disagreement
    assert any("forgetful: error" in p and "trace violates the formula" in p for p in problems)
    assert [r["status"] for r in res["rows"]] == ["optimal", "error"]
    code = main(["compare", str(DATA / "quad-fixed.toml"), "--formula", "F R4",
                 "--encodings", "direct-tight,forgetful", "--reference", "none"])
    assert code == 4 and "agree: NO" in capsys.readouterr().out


def test_bad_suite_refused(tmp_path, capsys):
    p = tmp_path / "bad.toml"
    p.write_text('name = "x"\nspeed = "fast"\n')
    assert main(["bench", str(p)]) == 2
    assert "unknown key(s): speed" in capsys.readouterr().err
    assert main(["bench", "no-such-suite"]) == 2
    # a bad warm start in the suite's own list is named as the suite's, in one line
    p.write_text('name = "x"\nwarm_starts = ["shift"]\n[[cases]]\nscenario = "paper-until"\n')
    capsys.readouterr()
    assert main(["bench", str(p)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and f"{p}: warm_starts: unknown warm start 'shift'" in err
    assert "cases[0]" not in err


def test_shipped_suites_expand():
    for name in ("paper", "scaling"):
        s = harness.load_suite(name)
        assert s.runs and all(r.encoding in api.ENCODINGS for r in s.runs)
    assert harness.load_suite("random").kind == "cross"
    scaling = harness.load_suite("scaling")
    assert {r.scenario_data["horizon"] for r in scaling.runs} >= {8, 40}
    assert max(len(r.scenario_data["regions"]) for r in scaling.runs) == 20


def test_csv_appender_extends_the_header_without_losing_rows(tmp_path):
    from footstep_ltl.bench.table import CsvAppender
    p = tmp_path / "t.csv"
    t = CsvAppender(p)
    t.append({"case": "a", "x": 1.0, "trace": ["R1", "R2"]})
    t.append({"case": "b", "y": 2.0})                 # a new column: header rewritten once
    CsvAppender(p).append({"case": "c", "x": 3.0})    # reopened: appends under the same header
    df = read(p)
    assert list(df["case"]) == ["a", "b", "c"]
    assert df["trace"][0] == ["R1", "R2"] and df["trace"][1] is None
    assert df["y"][1] == 2.0 and df["x"][2] == 3.0


def test_python_api_returns_dataframes(quad_fixed, tmp_path):
    import footstep_ltl as fl
    df = fl.compare(quad_fixed.with_(formula="R1 U R2", horizon=5), encodings=["direct", "product-relaxed"],
                    levers=[])
    assert isinstance(df, pd.DataFrame) and len(df) == 3 and df.attrs["agree"] is True  # with the reference
    assert df.attrs["verdict"] == "agree" and df.loc[2, "formulation"] == "paper"
    one = fl.solve(str(DATA / "quad-fixed.toml"), encoding="direct-tight", relaxation=False)
    assert one.loc[0, "status"] == "optimal" and one.loc[0, "trace_ok"]
    cr = fl.cross(quad_fixed.with_(horizon=5), random=2, seed=4, encodings=["direct", "direct-tight"])
    assert len(cr) == 6 and cr.attrs["counts"]["disagree"] == 0 and "optimal_traces" in cr.attrs["diversity"]
    table = fl.run_suite(str(_suite(tmp_path)), str(tmp_path / "api.csv"))
    assert len(table) == 6 and set(table["encoding"]) == {"direct-tight", "product-relaxed"}


def test_cross_cli_writes_the_table_and_counts(tmp_path, capsys):
    out = tmp_path / "cross.csv"
    code = main(["cross", str(DATA / "quad-fixed.toml"), "--random", "3", "--formula-seed", "5", "--horizon", "5",
                 "--size", "4:8", "--encodings", "direct,product-relaxed", "--out", str(out), "--quiet"])
    text = capsys.readouterr().out
    assert code == 0 and "0 disagreements" in text
    df = read(out)
    assert len(df) == 9 and {"formula", "encoding", "seed", "agree", "verdict"} <= set(df.columns)
    assert (df["seed"] == 5).all() and df["agree"].all() and (df["verdict"] == "agree").all()
    assert "distinct optimal traces" in text and "+ direct/paper" in text


def test_cross_kind_suite_runs_through_bench(tmp_path, capsys):
    p = tmp_path / "rs.toml"
    p.write_text(f'name = "rs"\n[cross]\nscenario = "{DATA / "quad-fixed.toml"}"\nhorizon = 5\nrandom = 2\n'
                 'seed = 3\nsize = [4, 8]\nencodings = ["direct", "direct-tight"]\n')
    out = tmp_path / "rs.csv"
    assert main(["bench", str(p), "--out", str(out), "--quiet"]) == 0
    assert "'disagree': 0" in capsys.readouterr().out and len(read(out)) == 6


def test_jobs_run_in_processes_and_are_recorded(tmp_path):
    suite = harness.load_suite(str(_suite(tmp_path)))
    out = tmp_path / "j.csv"
    rows = harness.run_runs(suite.runs[:2], out, jobs=2, quiet=True)
    df = read(out)
    assert len(rows) == len(df) == 2 and (df["jobs"] == 2).all()
    assert set(df["status"]) <= {"optimal", "infeasible"} and df["trace_ok"].all()


TWO_SOLVERS = f'''
name = "two"
solvers = ["scip", "cvxpy:SCIP"]
encodings = ["direct", "direct-tight"]
time_limit = 60.0

[[cases]]
scenario = "{DATA / 'quad-fixed.toml'}"
formula = "F R4"
horizons = [5, 6]
'''


def _keys(df):
    return sorted(tuple(str(v) for v in k) for k in df[["case", "encoding", "solver"]].itertuples(index=False))


def test_resume_after_kill_9_on_a_two_solver_suite_loses_and_duplicates_nothing(tmp_path):
    """A suite of 2 horizons x 2 encodings x 2 solvers, killed with SIGKILL after some rows
    landed, then a half-written line appended (a kill in the middle of a write), then resumed:
    every run is in the table exactly once, and runs whose sibling with the other solver had
    finished are not skipped."""
    import os
    import signal
    import subprocess
    import sys
    import time
    suite = tmp_path / "two.toml"
    suite.write_text(TWO_SOLVERS)
    out = tmp_path / "two.csv"
    cmd = [sys.executable, "-m", "footstep_ltl.cli", "bench", str(suite), "--out", str(out), "--quiet"]
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if out.exists() and out.read_bytes().count(b"\n") >= 3:  # header and two rows
            break
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    first = read(out)
    assert 2 <= len(first) < 8, len(first)
    with open(out, "ab") as fh:  # a row cut short by the kill
        fh.write(b"two,quad-N6,0,half-written")
    assert main(["bench", str(suite), "--out", str(out), "--resume", "--quiet"]) == 0
    df = read(out)
    assert len(df) == 8 and not df.duplicated(["case", "encoding", "solver"]).any()
    expected = sorted((c, e, s) for c in ("quad-N5", "quad-N6") for e in ("direct", "direct-tight")
                      for s in ("scip", "cvxpy:SCIP"))
    assert _keys(df) == expected
    assert _keys(first) == sorted(set(_keys(first)))  # the first rows kept as they were
    assert set(map(tuple, first[["case", "encoding", "solver", "objective"]].astype(str).values)) <= \
        set(map(tuple, df[["case", "encoding", "solver", "objective"]].astype(str).values))


def test_a_new_column_keeps_the_old_rows_text(tmp_path):
    """Regression: the header rewrite read the old rows with pandas and wrote them back re-typed
    (formula "false" became "False", a seed of 1 became 1.0), so --resume no longer knew them."""
    import csv
    from footstep_ltl.bench.table import CsvAppender
    out = tmp_path / "t.csv"
    t = CsvAppender(out)
    t.append({"suite": "s", "formula": "false", "seed": 1, "nodes": None})
    t.append({"suite": "s", "formula": "true", "seed": None, "nodes": 5, "extra": "x"})
    rows = list(csv.DictReader(open(out, newline="")))
    assert [(r["formula"], r["seed"], r["nodes"], r["extra"]) for r in rows] == \
        [("false", "1", "", ""), ("true", "", "5", "x")]


def test_pattern_families_map_their_propositions_onto_the_regions():
    dac = cross_mod.pattern_formulas("dac", ["R1", "R2", "R3"])
    assert len(dac) == 55 and dac[1] == "(F R1) -> ((!R2) U R1)"
    # p0..p5 onto three regions: p_i is region i mod 3, the same formulas every time
    assert dac == cross_mod.pattern_formulas("dac", ["R1", "R2", "R3"])
    assert "R4" not in " ".join(dac)
    assert {f: len(cross_mod.pattern_formulas(f, ["A1", "A2"])) for f in ("eh", "sb", "p")} == \
        {"eh": 12, "sb": 27, "p": 20}


def test_cross_from_a_formula_file_with_jobs_and_resume(tmp_path, capsys):
    formulas = tmp_path / "f.txt"
    formulas.write_text("# two formulas\nF R4\n\nG !R4\n")
    out = tmp_path / "x.csv"
    argv = ["cross", str(DATA / "quad-fixed.toml"), "--formulas", str(formulas), "--horizon", "5",
            "--encodings", "direct,product", "--jobs", "2", "--out", str(out), "--quiet"]
    assert main(argv) == 0
    assert "2 formulas x 2 encodings + direct/paper" in capsys.readouterr().out
    assert main(argv + ["--resume"]) == 0  # nothing left to run, the counts from the table
    assert "2 satisfiable, 0 unsatisfiable" in capsys.readouterr().out
    df = read(out)
    assert len(df) == 6 and set(df["formula"]) == {"F R4", "G !R4"}
    (entry,) = cross_mod.summary(out)  # judged again from the table alone
    assert (entry["entry"], entry["formulas"], entry["runs"], entry["satisfiable"], entry["disagree"]) == \
        ("quad", 2, 6, 2, 0)


def test_a_run_that_raises_is_an_error_row_and_the_sweep_goes_on(tmp_path, monkeypatch):
    """One run's exception (a bug) ends neither the sweep nor loses the other runs: it is a row
    with status error naming the exception and where it was raised."""
    from footstep_ltl import api as api_mod
    suite = tmp_path / "s.toml"
    suite.write_text(f'''
name = "s"
encodings = ["direct", "product"]
[[cases]]
scenario = "{DATA / 'quad-fixed.toml'}"
formula = "F R4"
horizon = 5
''')
    runs = harness.load_suite(str(suite)).runs
    real = api_mod.solve

    def flaky(sc, encoding, *a, **k):
        if encoding == "direct":
            raise ValueError("theta 3.14159266 outside [-pi, pi]")
        return real(sc, encoding, *a, **k)
    monkeypatch.setattr(api_mod, "solve", flaky)
    out = tmp_path / "t.csv"
    rows = harness.run_runs(runs, out, quiet=True)
    by = {r["encoding"]: r for r in rows}
    assert by["direct"]["status"] == "error"
    assert "ValueError" in by["direct"]["message"] and "test_harness.py" in by["direct"]["message"]
    assert by["product"]["status"] == "optimal"
    assert harness.group_agreement(rows)  # an error row is a disagreement: the exit code says so
    assert len(read(out)) == 2
    from footstep_ltl.bench.table import done_keys
    assert done_keys(out) == {r.key() for r in runs}  # the error row too: --resume does not rerun it


def _ctrl_c_after_a_row(argv, out, settle=0.0) -> int:
    """Start the command in its own process group, press Ctrl-C there (SIGINT to the group, as a
    terminal does) once the table has a first row, and return its exit code (within 30 s)."""
    import signal
    import subprocess
    import time
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    t0 = time.monotonic()
    while not out.exists() or len(out.read_text().splitlines()) < 2:  # header and a first row
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() - t0 < 120
        time.sleep(0.05)
    time.sleep(settle)
    os.killpg(proc.pid, signal.SIGINT)
    try:
        code = proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert code == 130, proc.communicate()
    return code


@pytest.mark.parametrize("jobs", [1, 2])
def test_ctrl_c_stops_bench_and_writes_no_row_for_the_runs_it_cut(tmp_path, jobs):
    """A real SIGINT to the whole process group, as a terminal's Ctrl-C sends it, while SCIP
    solves: SCIP's own handler catches it, and its "userinterrupt" must neither become a row
    (an error that --resume would then count as done) nor keep bench going."""
    import sys
    suite = tmp_path / "slowish.toml"
    suite.write_text(f'''
name = "slowish"
encodings = ["direct", "direct-tight", "product", "product-relaxed"]
time_limit = 60.0

[[cases]]
scenario = "{DATA / 'quad.toml'}"
horizons = [6, 7, 8, 9, 10]
''')
    out = tmp_path / "t.csv"
    argv = [sys.executable, "-m", "footstep_ltl.cli", "bench", str(suite), "--out", str(out), "--quiet",
            "--jobs", str(jobs)]
    _ctrl_c_after_a_row(argv, out, settle=0.3)  # 0.3 s: into the next solves
    df = read(out)
    total = len(harness.load_suite(str(suite)).runs)
    assert 1 <= len(df) < total
    assert set(df["status"]) <= {"optimal", "infeasible"}, df[["case", "encoding", "status", "message"]]
    # --resume runs exactly the runs that have no row: the cut ones among them
    from footstep_ltl.bench.table import done_keys
    have = done_keys(out)
    todo = [r for r in harness.load_suite(str(suite)).runs if r.key() not in have]
    assert len(todo) == total - len(df) and not df.duplicated(["case", "encoding"]).any()


@pytest.mark.fast
def test_a_ctrl_c_lost_in_a_finalizer_still_stops_the_wait(monkeypatch):
    """Python handles SIGINT wherever the main thread is; if that is a finalizer, the
    KeyboardInterrupt is printed as ignored and lost (seen: bench waiting for a Dask cluster
    went on after Ctrl-C). The flag of ``ctrl_c_flag`` is not lost, and the loops that wait for
    runs raise from it."""
    import signal
    import sys
    import threading
    if threading.current_thread() is not threading.main_thread():
        pytest.skip("signals are handled in the main thread only")
    lost = []
    monkeypatch.setattr(sys, "unraisablehook", lambda u: lost.append(u.exc_type))

    class Finalized:
        def __del__(self):
            os.kill(os.getpid(), signal.SIGINT)  # handled here, inside __del__
            sum(range(10))

    with executor.ctrl_c_flag() as stop:
        Finalized()  # collected at once, its __del__ runs and the KeyboardInterrupt is lost
        assert lost == [KeyboardInterrupt] and stop.is_set()
        with pytest.raises(KeyboardInterrupt):
            executor.raise_if_stopped(stop)
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored


def test_a_ctrl_c_during_scips_presolve_is_not_forgotten(quad_fixed, monkeypatch):
    """SCIP stops its presolve on Ctrl-C (status userinterrupt), and a following optimize()
    solves on as if nothing had happened: the interrupt must reach the caller (seen: a serial
    cross-check that went on after Ctrl-C)."""
    import pyscipopt
    from pyscipopt import SCIP_EVENTTYPE, Eventhdlr

    class CtrlC(Eventhdlr):  # what SCIP's SIGINT handler does, once: interrupt the solve
        pressed = False

        def eventinit(self):
            self.model.catchEvent(SCIP_EVENTTYPE.PRESOLVEROUND, self)

        def eventexec(self, event):
            if not CtrlC.pressed:
                CtrlC.pressed = True
                self.model.interruptSolve()

    class Interrupted(pyscipopt.Model):
        def presolve(self):
            self.includeEventhdlr(CtrlC(), "ctrl-c", "a planted Ctrl-C in the presolve")
            return super().presolve()
    monkeypatch.setattr(pyscipopt, "Model", Interrupted)
    with pytest.raises(KeyboardInterrupt):
        scip.solve(api.build(quad_fixed.with_(horizon=5), "direct").model)
    assert CtrlC.pressed


@pytest.mark.parametrize("jobs", [1, 2])
def test_ctrl_c_stops_a_cross_check(tmp_path, jobs):
    """The cross-check's own loop (formulas in a process pool) stops on Ctrl-C too, and starts
    no queued formula."""
    import sys
    out = tmp_path / "x.csv"
    argv = [sys.executable, "-m", "footstep_ltl.cli", "cross", str(DATA / "quad.toml"), "--random", "40",
            "--formula-seed", "2", "--horizon", "7", "--jobs", str(jobs), "--out", str(out), "--quiet"]
    _ctrl_c_after_a_row(argv, out)
    assert len(set(read(out)["formula"])) < 40


def test_a_run_whose_translation_hit_the_limit_is_done_for_resume(tmp_path):
    """A product run whose Spot translation exceeds the limit ends before the solver: its row
    still carries the run's key (the solver seed among it), so --resume does not run it again
    and add the same row once more."""
    (tmp_path / "s.toml").write_text(
        'name = "t"\nencodings = ["product"]\ntime_limit = 0.5\nseeds = 2\n'
        '[[cases]]\ngenerator = "families"\nfamily = "strict-ordered-visit"\nk = 5\n'
        'heading = "fixed"\nvariant = "feasible"\n')
    suite = harness.load_suite(str(tmp_path / "s.toml"))
    out = tmp_path / "t.csv"
    rows = harness.run_runs(suite.runs, out, quiet=True)
    assert [r["status"] for r in rows] == ["time_limit"] * 2 and all("translation" in r["message"] for r in rows)
    assert sorted(r["solver_seed"] for r in rows) == sorted(r.solver_seed for r in suite.runs)
    assert harness.run_runs(harness.load_suite(str(tmp_path / "s.toml")).runs, out, resume=True, quiet=True) == []
    assert len(read(out)) == 2


def test_a_case_of_missions_is_found_done_by_resume(tmp_path):
    """A case given as missions (no formula key): its rows record the formula the missions
    conjoin to, and the run's key used to read the file's (empty) formula key instead, so
    every --resume ran such a case again and appended a copy of each row."""
    p = tmp_path / "missions.toml"
    p.write_text(f'''
name = "missions"
encodings = ["direct-tight"]
time_limit = 60.0

[[cases]]
name = "visit"
scenario = "{DATA / 'quad-fixed.toml'}"
horizon = 4
mission = [{{pattern = "visit", locations = ["R2"]}}]
''')
    out = tmp_path / "m.csv"
    first = harness.run_runs(harness.load_suite(str(p)).runs, out, quiet=True)
    assert len(first) == 1 and first[0]["formula"]
    again = harness.run_runs(harness.load_suite(str(p)).runs, out, resume=True, quiet=True)
    assert again == [] and len(read(out)) == 1


@pytest.mark.fast
def test_a_cross_checks_parameters_are_one_dataclass_and_a_suite_entry_maps_onto_it():
    """cross() takes a CrossCheck (what is compared) and an Execution (where rows go, how runs
    run); a parameter given by name lands in the one that has it, an unknown one is refused;
    a suite's [[cross]] entry maps onto a CrossCheck, the command line's time limit over the
    entry's, as bench and mutants both use it."""
    from footstep_ltl.bench.cross import CrossCheck, Execution, _parameters
    from footstep_ltl.bench.suites import load_suite
    check, run = _parameters(None, None, 5, 3, {"encodings": ["direct"], "out": "x.csv", "jobs": 2})
    assert (check.k, check.seed, check.encodings, run.out, run.jobs) == (5, 3, ["direct"], "x.csv", 2)
    assert _parameters(CrossCheck(semantics="stutter"), Execution(quiet=True), None, None, {})[0].semantics == "stutter"
    with pytest.raises(TypeError, match="unexpected parameters: bogus"):
        cross_mod.cross(None, bogus=1)
    entry = load_suite("campaign").cross[0]
    c = CrossCheck.of_entry(entry, ["F R1"], "campaign")
    assert (c.name, c.seed, c.semantics, c.goal_seed, c.part, c.time_limit, c.suite) == \
        ("grid-a-ltlf", 1, "ltlf", 11, (0, 25), 60.0, "campaign")
    assert CrossCheck.of_entry(entry, ["F R1"], "campaign", time_limit=5.0, part=(3, 4)).time_limit == 5.0
    assert CrossCheck.of_entry(entry, ["F R1"], "campaign", part=(3, 4)).part == (3, 4)
