"""Result tables: a run key that names the instance's content, one rule for existing tables
(--resume appends, --overwrite replaces, otherwise refused), and a sweep killed and resumed
with another instance."""
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest

from footstep_ltl.bench import harness
from footstep_ltl.bench.table import read
from footstep_ltl.cli import main

DATA = Path(__file__).parent / "data"
# the fixed-heading quad: these tests are about tables, not the footstep model
QUAD = str(DATA / "quad-fixed.toml")


def _formulas(tmp_path, n=2):
    f = tmp_path / "f.txt"
    f.write_text("\n".join(["F R4", "G !R4", "F R2", "R1 U R2", "F R3", "G !R3", "F (R2 & F R4)", "!R4 U R2"][:n]))
    return f


def _cross(tmp_path, out, *extra, n=2, horizon=5):
    return main(["cross", QUAD, "--formulas", str(_formulas(tmp_path, n)), "--horizon", str(horizon),
                 "--encodings", "direct,direct-tight", "--reference", "none", "--out", str(out), "--quiet", *extra])


def test_a_resumed_cross_check_with_another_horizon_runs_that_instance(tmp_path, capsys):
    """The horizon is part of the instance: resuming with N = 6 a table of N = 5 runs the
    N = 6 runs (it used to reuse the N = 5 rows and print "N = 6"), and counts only them."""
    out = tmp_path / "x.csv"
    assert _cross(tmp_path, out) == 0
    capsys.readouterr()
    assert _cross(tmp_path, out, "--resume", horizon=6) == 0
    text = capsys.readouterr().out
    df = read(out)
    assert len(df) == 8 and sorted(df.groupby("horizon").size().items()) == [(5, 4), (6, 4)]
    assert "N = 6" in text and "2 formulas x 2 encodings" in text
    assert df.groupby("horizon")["instance_digest"].nunique().to_dict() == {5: 2, 6: 2}
    assert (df["scenario_data"].map(lambda d: d["horizon"]) == df["horizon"]).all()
    # resuming either horizon again has nothing left to run
    assert _cross(tmp_path, out, "--resume", horizon=5) == 0 and len(read(out)) == 8


SUITE = '''
name = "edited"
encodings = ["direct", "direct-tight"]
time_limit = 60.0

[[cases]]
name = "quad"
scenario = "{scenario}"
formula = "F R4"
horizon = 5
'''


def test_an_edited_scenario_under_the_same_name_is_a_new_instance(tmp_path, capsys):
    """A scenario file edited between two runs (another goal, same name, same case): resume
    runs the new instance instead of keeping the old rows, and the agreement check compares
    each instance's rows with their own."""
    scenario = tmp_path / "quad.toml"
    scenario.write_text(Path(QUAD).read_text())
    suite = tmp_path / "edited.toml"
    suite.write_text(SUITE.format(scenario=scenario))
    out = tmp_path / "t.csv"
    assert main(["bench", str(suite), "--out", str(out), "--quiet"]) == 0
    scenario.write_text(Path(QUAD).read_text().replace("goal = [1.35, 0.3, 0.0]", "goal = [1.3, 1.2, 0.0]"))
    assert main(["bench", str(suite), "--out", str(out), "--resume", "--quiet"]) == 0
    df = read(out)
    assert len(df) == 4 and df["instance_digest"].nunique() == 2
    goals = df["scenario_data"].map(lambda d: tuple(d["goal"]))
    assert set(goals) == {(1.35, 0.3, 0.0), (1.3, 1.2, 0.0)}
    assert df.groupby("instance_digest")["objective"].nunique().max() == 1  # each instance agrees
    assert df["objective"].nunique() == 2
    assert not harness.group_agreement(df.to_dict("records"))
    assert main(["bench", str(suite), "--out", str(out), "--resume", "--quiet"]) == 0
    assert len(read(out)) == 4


def test_a_table_written_before_the_digest_column_resumes_by_its_saved_scenarios(tmp_path, capsys):
    """Tables without ``instance_digest`` key their rows by the scenario each row saved: the
    same instance is recognised, nothing reruns; a table with neither is refused in one line."""
    scenario = tmp_path / "quad.toml"
    scenario.write_text(Path(QUAD).read_text())
    suite = tmp_path / "edited.toml"
    suite.write_text(SUITE.format(scenario=scenario))
    out = tmp_path / "t.csv"
    assert main(["bench", str(suite), "--out", str(out), "--quiet"]) == 0
    raw = pd.read_csv(out, dtype=str, keep_default_na=False)
    raw.drop(columns=["instance_digest", "table_version"]).to_csv(out, index=False)  # as version 1 wrote
    assert main(["bench", str(suite), "--out", str(out), "--resume", "--quiet"]) == 0
    assert len(read(out)) == 2
    capsys.readouterr()
    raw.drop(columns=["instance_digest", "scenario_data"]).to_csv(out, index=False)
    before = out.read_bytes()
    assert main(["bench", str(suite), "--out", str(out), "--resume", "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(out) in err[0] and "instance_digest" in err[0] and "--overwrite" in err[0]
    assert out.read_bytes() == before


def _refused_once(capsys, table, argv):
    before = table.read_bytes()
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(table) in err[0] and "--resume" in err[0] and "--overwrite" in err[0], err
    assert table.read_bytes() == before


def test_every_command_refuses_an_existing_table_without_resume_or_overwrite(tmp_path, capsys):
    """bench (it used to append), cross and bench on a cross-check suite (they used to start
    the table afresh): without --resume or --overwrite an existing table is left as it is."""
    suite = tmp_path / "s.toml"
    suite.write_text(SUITE.format(scenario=QUAD))
    table = tmp_path / "b.csv"
    argv = ["bench", str(suite), "--out", str(table), "--quiet"]
    assert main(argv) == 0
    _refused_once(capsys, table, argv)
    assert main(argv + ["--overwrite"]) == 0 and len(read(table)) == 2  # replaced, not appended
    xs = tmp_path / "x.csv"
    assert _cross(tmp_path, xs) == 0
    _refused_once(capsys, xs, ["cross", QUAD, "--formulas", str(_formulas(tmp_path)), "--horizon", "5",
                               "--encodings", "direct,direct-tight", "--reference", "none", "--out", str(xs),
                               "--quiet"])
    cs = tmp_path / "rs.toml"
    cs.write_text(f'name = "rs"\n[cross]\nscenario = "{QUAD}"\nhorizon = 5\nformulas = "{_formulas(tmp_path)}"\n'
                  'encodings = ["direct", "direct-tight"]\nreference = "none"\n')
    ct = tmp_path / "rs.csv"
    assert main(["bench", str(cs), "--out", str(ct), "--quiet"]) == 0
    _refused_once(capsys, ct, ["bench", str(cs), "--out", str(ct), "--quiet"])
    assert main(["bench", str(cs), "--out", str(ct), "--quiet", "--resume"]) == 0 and len(read(ct)) == 4
    assert main(["bench", str(cs), "--out", str(ct), "--quiet", "--resume", "--overwrite"]) == 2


def test_a_sweep_killed_then_resumed_with_another_horizon_and_then_the_first_holds_every_run_once(tmp_path):
    """kill -9 in the middle of a cross-check at N = 5 (and a half-written line), resumed at
    N = 6, then at N = 5 again: every (formula, encoding, horizon) is in the table once, and
    every row's horizon is that of the scenario it saved and of its instance digest."""
    n = 5
    out = tmp_path / "k.csv"
    argv = ["cross", QUAD, "--formulas", str(_formulas(tmp_path, n)), "--encodings", "direct,direct-tight",
            "--reference", "none", "--out", str(out), "--quiet"]
    proc = subprocess.Popen([sys.executable, "-m", "footstep_ltl.cli", *argv, "--horizon", "5"],
                            start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if out.exists() and out.read_bytes().count(b"\n") >= 3:  # header and one formula's two rows
            break
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    first = read(out)
    assert 2 <= len(first) < 2 * n, len(first)
    with open(out, "ab") as fh:
        fh.write(b"cross,quad#4,direct,half-written")
    assert main(argv + ["--horizon", "6", "--resume"]) == 0
    assert (read(out)["horizon"] == 6).sum() == 2 * n
    assert main(argv + ["--horizon", "5", "--resume"]) == 0
    df = read(out)
    assert len(df) == 4 * n
    assert not df.duplicated(["formula", "encoding", "horizon"]).any()
    assert sorted(df.groupby("horizon").size().items()) == [(5, 2 * n), (6, 2 * n)]
    assert (df["scenario_data"].map(lambda d: d["horizon"]) == df["horizon"]).all()
    from footstep_ltl.bench.runs import instance_digest
    assert (df["scenario_data"].map(lambda d: instance_digest(d, "ltlf")) == df["instance_digest"]).all()
    assert set(map(tuple, first[["formula", "encoding", "objective"]].astype(str).values)) <= \
        set(map(tuple, df[df["horizon"] == 5][["formula", "encoding", "objective"]].astype(str).values))


@pytest.mark.fast
def test_the_clock_is_part_of_a_run_and_of_its_key():
    """SCIP's clock (timing/clocktype) decides how a run's times and its budget count: the
    run, its key and the table's configurations say which; a row written before the column
    existed is read as SCIP's CPU clock, the setting of those versions."""
    from footstep_ltl.bench.runs import Run
    from footstep_ltl.bench.stats import with_configs
    from footstep_ltl.bench.columns import upgrade
    from footstep_ltl.solvers import clock_of
    from footstep_ltl.timelimit import Budget
    import time
    assert clock_of("scip") == "wall" and clock_of("scip", {"timing/clocktype": 1}) == "cpu"
    common = dict(suite="s", case="c", encoding="direct", formulation="tight", repeat=0, solver="scip",
                  scenario_data={"horizon": 5})
    a, b = Run(**common, settings={"timing/clocktype": 1}), Run(**common)
    assert (a.clock, b.clock) == ("cpu", "wall") and a.key()[-1] == "cpu" and a.key() != b.key()
    v1 = pd.DataFrame({"settings": ["{}", "{'timing/clocktype': 2}", "{}"], "clock": ["", "", "wall"]})
    assert list(upgrade(v1, text=True)["clock"]) == ["cpu", "wall", "wall"]
    assert list(upgrade(v1.drop(columns="clock"), text=True)["clock"]) == ["cpu", "wall", "cpu"]
    wall, cpu = Budget(1.0, "wall"), Budget(1.0, "cpu")
    time.sleep(0.3)  # sleeping spends wall time, not CPU time
    assert wall.spent() >= 0.29 and cpu.spent() < 0.1 and wall.left() < 0.72
    with pytest.raises(ValueError):
        Budget(1.0, "gpu")
    df = pd.DataFrame([{"case": "x", "encoding": "direct", "status": "optimal", "clock": c} for c in ("cpu", "wall")])
    assert list(with_configs(df)["config"]) == ["direct cpu clock", "direct wall clock"]
    assert list(with_configs(df.iloc[:1])["config"]) == ["direct"]


@pytest.mark.fast
def test_configurations_are_labelled_by_the_settings_and_revisions_that_differ():
    """Rows of one case that differ only in solver settings are two configurations, named by
    the parameters that differ; a revision of one backend's defaults labels rows only where
    rows of that backend differ in it (another backend's own revision is not a difference)."""
    from footstep_ltl.bench.stats import setting_labels, with_configs
    row = {"case": "x", "encoding": "direct", "status": "optimal", "solver": "scip"}
    df = pd.DataFrame([{**row, "settings": "{'timing/clocktype': 1}"},
                       {**row, "settings": "{'timing/clocktype': 1, 'branching/relpscost/initcand': 10}"}])
    assert list(with_configs(df)["config"]) == ["direct relpscost/initcand=default",
                                                "direct relpscost/initcand=10"]
    assert list(setting_labels(pd.Series(["{}", "", "not a dict", None]))) == ["", "", "", ""]
    mixed = pd.DataFrame([{**row, "solver_defaults": "r2"}, {**row, "solver": "cvxpy:CPLEX", "solver_defaults": ""}])
    assert list(with_configs(mixed)["config"]) == ["direct scip", "direct cvxpy:CPLEX"]
    three = pd.DataFrame([{**row, "solver_defaults": "r2"}, {**row, "solver_defaults": ""},
                          {**row, "solver": "cvxpy:CPLEX", "solver_defaults": ""}])
    assert list(with_configs(three)["config"]) == ["direct scip defaults r2", "direct scip defaults r1",
                                                   "direct cvxpy:CPLEX"]
    two = pd.DataFrame([{**row, "solver_defaults": "r2"}, {**row, "solver_defaults": float("nan")}])
    assert list(with_configs(two)["config"]) == ["direct defaults r2", "direct defaults r1"]


@pytest.mark.fast
def test_the_summary_keeps_apart_configurations_that_differ_only_in_solver_settings():
    """Two settings of one formulation in one case (as perf-default holds the default under
    two revisions of SCIP's settings) are two lines of the summary, each with its own median
    and ratio, never one line of medians over both."""
    from footstep_ltl.bench.summary import markdown
    base = {"case": "c", "encoding": "direct", "warm_start": "on", "solver": "scip", "status": "optimal",
            "objective": 1.0, "gap": 0.0, "nodes": 10, "binaries": 5, "encoding_binaries": 1, "constraints": 9,
            "message": ""}
    rows = [{**base, "formulation": "paper", "settings": "{}", "solve_seconds": 8.0}]
    rows += [{**base, "formulation": "tight", "settings": s, "solve_seconds": v}
             for s, v in (("{'branching/relpscost/initcand': 100}", 4.0), ("{}", 2.0))]
    lines = [ln for ln in markdown(pd.DataFrame(rows), {"formulation": "paper"}).splitlines() if ln.startswith("| c ")]
    assert len(lines) == 3
    assert "tight, relpscost/initcand=100 |" in lines[1] and "| 4.00 | 2.00x |" in lines[1]
    assert "tight, relpscost/initcand=default |" in lines[2] and "| 2.00 | 4.00x |" in lines[2]
    # a table of r1 rows resumed under r2: each row's ratio is against the reference of its own
    # revision, in its own case
    old_rows = [{**r, "solver_defaults": ""} for r in rows[:1] + rows[2:]]
    new_rows = [{**r, "solver_defaults": "r2", "solve_seconds": r["solve_seconds"] / 2} for r in rows[:1] + rows[2:]]
    other = [{**r, "case": "d"} for r in new_rows]
    text = markdown(pd.DataFrame(old_rows + new_rows + other), {"formulation": "paper"})
    ratios = {(ln.split(" | ")[0], ln.split(" | ")[2]): ln.split(" | ")[8] for ln in text.splitlines()
              if ln.startswith("| c ") or ln.startswith("| d ")}
    assert ratios == {("| c", "paper, defaults r1"): "1.00x", ("| c", "tight, defaults r1"): "4.00x",
                      ("| c", "paper, defaults r2"): "1.00x", ("| c", "tight, defaults r2"): "4.00x",
                      ("| d", "paper, defaults r2"): "1.00x", ("| d", "tight, defaults r2"): "4.00x"}, ratios


def test_a_table_never_holds_runs_of_two_revisions_of_the_solvers_defaults_as_one(tmp_path, monkeypatch):
    """A backend's own defaults (SCIP's DEFAULT_SETTINGS) decide the search as much as a
    suite's settings: every row records their revision, the run key holds it, and a table
    written under another revision (or before the column existed: the first) is not found
    done by --resume; its rows and the new ones are two configurations."""
    from footstep_ltl.bench.runs import Run
    from footstep_ltl.bench.stats import with_configs
    from footstep_ltl.solvers import defaults_of
    from footstep_ltl.solvers.scip import ScipBackend
    run = Run(suite="s", case="c", encoding="direct", formulation="tight", repeat=0, solver="scip",
              scenario_data={"horizon": 5})
    assert run.solver_defaults == defaults_of("scip") == ScipBackend.defaults != ""
    key = run.key()
    monkeypatch.setattr(ScipBackend, "defaults", "")
    assert run.key() != key
    # a table of the first revision, written before the column existed
    out = tmp_path / "t.csv"
    harness.run_runs(harness.load_suite(str(_tiny(tmp_path))).runs, out, quiet=True)
    df = pd.read_csv(out, dtype=str, keep_default_na=False)
    assert set(df["solver_defaults"]) == {""}
    df.drop(columns=["solver_defaults"]).to_csv(out, index=False)
    assert harness.run_runs(harness.load_suite(str(_tiny(tmp_path))).runs, out, resume=True, quiet=True) == []
    monkeypatch.undo()  # today's revision: other runs, which --resume runs and labels apart
    again = harness.run_runs(harness.load_suite(str(_tiny(tmp_path))).runs, out, resume=True, quiet=True)
    assert [r["solver_defaults"] for r in again] == [ScipBackend.defaults]
    labels = set(with_configs(read(out))["config"])
    assert labels == {"direct-tight defaults r1", f"direct-tight defaults {ScipBackend.defaults}"}


def _tiny(tmp_path, settings='settings = {"timing/clocktype" = 1}\n'):
    p = tmp_path / "tiny.toml"
    p.write_text(f'name = "tiny"\nencodings = ["direct-tight"]\ntime_limit = 30.0\n{settings}\n'
                 f'[[cases]]\nscenario = "{QUAD}"\nhorizons = [5]\n')
    return p


def test_a_table_written_before_the_clock_column_resumes_without_running_again(tmp_path):
    suite = harness.load_suite(str(_tiny(tmp_path)))
    out = tmp_path / "t.csv"
    harness.run_runs(suite.runs, out, quiet=True)
    df = pd.read_csv(out, dtype=str, keep_default_na=False)
    assert set(df["clock"]) == {"cpu"}  # the suite names SCIP's CPU clock
    df.drop(columns=["clock"]).to_csv(out, index=False)  # as an older version wrote it
    again = harness.run_runs(harness.load_suite(str(_tiny(tmp_path))).runs, out, resume=True, quiet=True)
    assert again == []
    # without the setting, the suite's runs are on the wall clock now: other runs than the
    # table's, which --resume runs and labels apart
    _tiny(tmp_path, settings="")
    wall = harness.run_runs(harness.load_suite(str(_tiny(tmp_path, settings=""))).runs, out, resume=True, quiet=True)
    assert [r["clock"] for r in wall] == ["wall"]


def test_a_gzip_compressed_table_reads_as_the_table_and_is_never_appended_to(tmp_path, capsys):
    """A large saved table may be kept gzip-compressed (``TABLE.csv.gz``): every reader sees
    the same rows (report, figures, auto-fit and field read through ``read_checked``); a
    damaged file is one line; --out refuses it, so nothing appends to a compressed table."""
    import gzip
    from footstep_ltl.bench.table import read_checked
    out = tmp_path / "t.csv"
    assert main(["bench", str(_tiny(tmp_path)), "--out", str(out), "--quiet"]) == 0
    gz = tmp_path / "t.csv.gz"
    gz.write_bytes(gzip.compress(out.read_bytes()))
    pd.testing.assert_frame_equal(read_checked(gz), read_checked(out))
    capsys.readouterr()
    assert main(["report", str(gz), "--out", str(tmp_path / "rep")]) == 0
    assert "## Where the wall time went" in (tmp_path / "rep" / "report.md").read_text()
    bad = tmp_path / "bad.csv.gz"
    bad.write_bytes(gzip.compress(out.read_bytes())[:200])
    capsys.readouterr()
    assert main(["report", str(bad), "--out", str(tmp_path / "rep2")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "damaged gzip" in err[0], err
    assert main(["bench", str(_tiny(tmp_path)), "--out", str(gz), "--resume", "--quiet"]) == 2
    assert "must end in .csv" in capsys.readouterr().err


def test_one_model_is_one_configuration_whatever_order_its_levers_are_named_in(tmp_path, capsys):
    """A formulation's levers in canonical order wherever a name is parsed: the run, its row
    and its key; a table written with another order reads, and resumes, as the canonical name."""
    from footstep_ltl import api
    from footstep_ltl.bench.runs import Run
    from footstep_ltl.encodings.footstep import DEFAULT_FORMULATION, canonical_formulation
    from footstep_ltl.scenario import load
    assert canonical_formulation("tight+mc+theta") == "tight+theta+mc"
    assert canonical_formulation(DEFAULT_FORMULATION) == DEFAULT_FORMULATION
    assert canonical_formulation("tight+log+hull+sector+mc+adj+prune+theta") == DEFAULT_FORMULATION + "+hull+log"
    row = api.solve(load(QUAD).with_(horizon=5, formula="F R4"), "direct", "tight+mc+theta", relaxation=False)
    assert row["formulation"] == "tight+theta+mc"
    assert Run.key_of({"formulation": "tight+mc+theta"}) == Run.key_of({"formulation": "tight+theta+mc"})
    suite = tmp_path / "s.toml"
    suite.write_text(f'name = "s"\nencodings = ["direct"]\nformulations = ["tight+mc+theta", "tight+theta+mc"]\n'
                     f'time_limit = 30.0\n[[cases]]\nscenario = "{QUAD}"\nhorizons = [5]\n')
    runs = harness.load_suite(str(suite)).runs
    assert [r.formulation for r in runs] == ["tight+theta+mc"]  # one model, one run
    out = tmp_path / "t.csv"
    harness.run_runs(runs, out, quiet=True)
    text = out.read_text()
    out.write_text(text.replace("tight+theta+mc", "tight+mc+theta"))  # as another order was written
    assert list(read(out)["formulation"]) == ["tight+theta+mc"]
    assert harness.run_runs(harness.load_suite(str(suite)).runs, out, resume=True, quiet=True) == []
