"""The portfolio: k solver seeds raced in k processes; the first proof wins, the rest stop."""
import os
from pathlib import Path
import time

import psutil
import pytest

from footstep_ltl import api, portfolio
from footstep_ltl.bench import harness
from footstep_ltl.bench.table import done_keys, read
from footstep_ltl.cli import main
from footstep_ltl.errors import InfrastructureError, InputError
from footstep_ltl.status import Status

DATA = Path(__file__).parent / "data"


def test_a_race_returns_a_verified_optimum_and_names_its_winner(quad_fixed):
    sc = quad_fixed.with_(formula="F R4 & F R2", horizon=6)
    alone = api.solve(sc, "direct", seed=0, relaxation=False)
    row = portfolio.race(sc, [0, 1], encoding="direct", relaxation=False)
    assert row["status"] == "optimal" and row["plan_ok"] and row["trace_ok"]
    assert row["objective"] == pytest.approx(alone["objective"], rel=1e-6)
    assert row["portfolio"] == 2 and row["portfolio_seeds"] == "0,1" and row["portfolio_winner"] in (0, 1)
    ends = dict(e.split(":") for e in row["portfolio_statuses"].split(","))
    assert ends[str(row["portfolio_winner"])] == "optimal" and set(ends) == {"0", "1"}
    assert row["solver_seed"] == 0 and row["portfolio_wall_seconds"] > 0


def _planted(answers):
    """api.solve replaced, in the members too (they are forked): seed -> (seconds, row)."""
    def solve(scenario, seed=None, **kwargs):
        wait, row = answers[seed]
        time.sleep(wait)
        return {"solver_seed": seed, **row}
    return solve


def test_the_first_proof_wins_and_the_others_are_stopped(quad_fixed, monkeypatch):
    monkeypatch.setattr(api, "solve", _planted({0: (60.0, {"status": Status.OPTIMAL, "objective": 1.0}),
                                                1: (0.2, {"status": Status.OPTIMAL, "objective": 1.0})}))
    t0 = time.monotonic()
    row = portfolio.race(quad_fixed, [0, 1])
    assert time.monotonic() - t0 < 30  # not the slow member's 60 s
    assert row["portfolio_winner"] == 1 and row["portfolio_statuses"] == "0:stopped,1:optimal"
    assert not psutil.Process(os.getpid()).children(recursive=True)  # the slow member is gone


def test_a_race_without_a_proof_is_never_optimal(quad_fixed, monkeypatch):
    """The best verified plan of a limit wins; a lower objective whose plan failed verification
    (status error) does not."""
    monkeypatch.setattr(api, "solve", _planted({
        0: (0.0, {"status": Status.TIME_LIMIT, "objective": 5.0, "plan_ok": True}),
        1: (0.1, {"status": Status.TIME_LIMIT, "objective": 3.0, "plan_ok": True}),
        2: (0.0, {"status": Status.ERROR, "objective": 1.0, "plan_ok": False, "message": "planted"}),
        3: (0.0, {"status": Status.TIME_LIMIT, "objective": None})}))
    row = portfolio.race(quad_fixed, [0, 1, 2, 3])
    assert row["status"] == "time_limit" and row["objective"] == 3.0 and row["portfolio_winner"] == 1
    assert row["portfolio_statuses"] == "0:time_limit,1:time_limit,2:error,3:time_limit"
    monkeypatch.setattr(api, "solve", _planted({
        0: (0.0, {"status": Status.ERROR, "objective": 1.0, "plan_ok": False}),
        1: (0.1, {"status": Status.TIME_LIMIT, "objective": None})}))
    assert portfolio.race(quad_fixed, [0, 1])["portfolio_winner"] == 1  # no plan, but no error


def test_a_member_that_dies_is_no_answer(quad_fixed, monkeypatch):
    def solve(scenario, seed=None, **kwargs):
        if seed == 0:
            os._exit(3)
        time.sleep(0.5)
        return {"solver_seed": seed, "status": Status.INFEASIBLE, "objective": None}
    monkeypatch.setattr(api, "solve", solve)
    row = portfolio.race(quad_fixed, [0, 1])
    assert row["status"] == "infeasible" and row["portfolio_statuses"] == "0:died,1:infeasible"


def test_a_race_where_no_member_answers_raises(quad_fixed, monkeypatch):
    def raises(scenario, seed=None, **kwargs):
        raise ValueError(f"planted {seed}")
    monkeypatch.setattr(api, "solve", raises)
    with pytest.raises(RuntimeError, match="every member raised: seed 0: ValueError: planted 0"):
        portfolio.race(quad_fixed, [0, 1])

    def dies(scenario, seed=None, **kwargs):
        if seed == 0:
            os._exit(3)
        raise ValueError("planted")
    monkeypatch.setattr(api, "solve", dies)
    with pytest.raises(InfrastructureError, match="died"):
        portfolio.race(quad_fixed, [0, 1])


def test_a_suite_run_whose_race_raises_is_a_whole_error_row(tmp_path, monkeypatch):
    """The sweep goes on, and the row has the run's columns (and so its key for --resume)."""
    def raises(scenario, seed=None, **kwargs):
        raise ValueError("planted")
    monkeypatch.setattr(api, "solve", raises)
    p = tmp_path / "r.toml"
    p.write_text(f'name = "r"\nencodings = ["direct"]\n[[cases]]\nscenario = "{DATA / "quad-fixed.toml"}"\n'
                 'horizon = 5\nportfolio = 2\n')
    runs = harness.load_suite(str(p)).runs
    (row,) = harness.run_runs(runs, tmp_path / "r.csv", quiet=True)
    assert row["status"] == "error" and row["encoding"] == "direct" and "every member raised" in row["message"]
    assert done_keys(tmp_path / "r.csv") == {runs[0].key()}


_ORPHANS = """
import os, sys, time
from footstep_ltl import api, load, portfolio
def slow(scenario, seed=None, **kwargs):
    open(os.path.join(sys.argv[1], str(os.getpid())), "w").close()
    time.sleep(120)
api.solve = slow
portfolio.race(load(sys.argv[2]), [0, 1])
"""


def test_no_member_outlives_a_race_whose_process_is_killed(tmp_path):
    """SIGTERM (or SIGKILL) to the race's process skips its own stop; the kernel's
    parent-death signal ends the members."""
    import signal
    import subprocess
    import sys
    parent = subprocess.Popen([sys.executable, "-c", _ORPHANS, str(tmp_path), str(DATA / "quad-fixed.toml")])
    t0 = time.monotonic()
    while len(list(tmp_path.iterdir())) < 2:
        assert time.monotonic() - t0 < 60 and parent.poll() is None
        time.sleep(0.05)
    pids = [int(p.name) for p in tmp_path.iterdir()]
    parent.send_signal(signal.SIGTERM)
    parent.wait(timeout=30)
    gone, alive = psutil.wait_procs([psutil.Process(p) for p in pids if psutil.pid_exists(p)], timeout=10)
    assert not alive, f"members left running: {alive}"


@pytest.mark.fast
@pytest.mark.parametrize("k", [0, 65, True, 1.5, "2"])
def test_a_bad_number_of_members_is_refused(k):
    with pytest.raises(InputError, match="portfolio"):
        portfolio.check_members(k)


@pytest.mark.fast
@pytest.mark.parametrize("seeds", [[0, 0], [-1, 2], [0, 1.5]])
def test_seeds_that_are_not_distinct_naturals_are_refused(quad_fixed, seeds):
    with pytest.raises(InputError, match="distinct seeds"):
        portfolio.race(quad_fixed, seeds)


@pytest.mark.fast
@pytest.mark.parametrize("value, why", [("0", "must be from 1 to 64"), ("x", "expected an integer")])
def test_a_bad_portfolio_flag_is_one_line_and_exit_2(value, why, capsys):
    assert main(["solve", str(DATA / "quad-fixed.toml"), "--portfolio", value]) == 2
    err = capsys.readouterr().err
    assert why in err and len(err.strip().splitlines()) == 1


def test_a_suite_case_races_and_resume_finds_it_done(tmp_path):
    p = tmp_path / "race.toml"
    p.write_text(f'''
name = "race"
encodings = ["direct"]
seeds = 2
time_limit = 60.0

[[cases]]
name = "one"
scenario = "{DATA / 'quad-fixed.toml'}"
horizon = 5

[[cases]]
name = "two"
scenario = "{DATA / 'quad-fixed.toml'}"
horizon = 5
portfolio = 2
''')
    suite = harness.load_suite(str(p))
    out = tmp_path / "race.csv"
    rows = harness.run_runs(suite.runs, out, quiet=True)
    by = {(r["case"], r["solver_seed"]): r for r in rows}
    assert set(by) == {("one", 0), ("one", 1), ("two", 0), ("two", 1)}
    assert by[("two", 1)]["portfolio_seeds"] == "2,3" and by[("two", 0)]["portfolio_seeds"] == "0,1"
    assert all(r["status"] == "optimal" and r["trace_ok"] for r in rows)
    assert not harness.group_agreement(rows)
    assert done_keys(out) == {r.key() for r in harness.load_suite(str(p)).runs}  # none runs again
    df = read(out)
    assert df["portfolio"].isna().sum() == 2 and (df["portfolio"].dropna() == 2).all()
    from footstep_ltl.bench.stats import CONFIG, with_configs
    assert set(with_configs(df)[CONFIG]) == {"direct one seed", "direct portfolio 2"}  # never one configuration
    with pytest.raises(InputError, match="on local processes"):
        harness.run_runs(suite.runs, tmp_path / "x.csv", cluster="tcp://127.0.0.1:1", quiet=True)
    with pytest.raises(InputError, match="one run at a time"):
        harness.run_runs(suite.runs, tmp_path / "x.csv", jobs=2, quiet=True)
    assert main(["bench", str(p), "--jobs", "2", "--out", str(tmp_path / "y.csv")]) == 2
    assert not (tmp_path / "y.csv").exists()


def test_a_table_written_before_portfolios_existed_is_still_resumed(tmp_path):
    """Its runs were single seeds: a missing portfolio column reads as none, so --resume
    finds them done and may append to the table."""
    import pandas as pd
    from footstep_ltl.bench.table import check_appendable
    p = tmp_path / "old.toml"
    p.write_text(f'name = "old"\nencodings = ["direct"]\n[[cases]]\nscenario = "{DATA / "quad-fixed.toml"}"\n'
                 'horizon = 5\n')
    out = tmp_path / "old.csv"
    runs = harness.load_suite(str(p)).runs
    harness.run_runs(runs, out, quiet=True)
    pd.read_csv(out).drop(columns=["portfolio"]).to_csv(out, index=False)
    check_appendable(out)
    assert done_keys(out) == {r.key() for r in runs}
