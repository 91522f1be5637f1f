"""The distributed path on a real Dask cluster as users start one (``dask scheduler`` and
``dask worker`` with its nanny, on 127.0.0.1), and the limits and failures it depends on:
bounded calls inside a daemonic process, infrastructure errors kept apart from disagreements."""
import multiprocessing as mp
import os
from pathlib import Path
import signal
import socket
import subprocess
import sys
import time

import pandas as pd
import pytest
import spot

from footstep_ltl.bench import executor, harness
from footstep_ltl.bench.runs import Run
from footstep_ltl.bench.table import read
from footstep_ltl.cli import EXIT_INFRA, EXIT_INPUT, main
from footstep_ltl.errors import InfrastructureError

DATA = Path(__file__).parent / "data"
SLOW = "G[0:200] (R1 | F[0:30] R2)"  # Spot takes many seconds over it


def _suite(tmp_path, horizons="[5]", repeat=1):
    p = tmp_path / "small.toml"
    p.write_text(f'''
name = "small"
encodings = ["direct", "product-relaxed"]
repeat = {repeat}
time_limit = 60.0

[[cases]]
scenario = "{DATA / 'quad-fixed.toml'}"
horizons = {horizons}
''')
    return p


# ---- bounded calls inside a daemonic process --------------------------------------------------
def _bounded_calls_here(queue):
    from footstep_ltl.automata.translate import translate
    from footstep_ltl.errors import TranslationTimeout
    from footstep_ltl.timelimit import with_time_limit
    import spot
    out = {"daemon": mp.current_process().daemon}
    t0 = time.monotonic()
    try:
        translate(spot.formula(SLOW), ["R1", "R2", "R3"], time_limit=1.0)
        out["slow"] = "finished"
    except TranslationTimeout as exc:
        out["slow"], out["slow_seconds"] = str(exc), time.monotonic() - t0
    except BaseException as exc:  # noqa: BLE001 - the old code's AssertionError lands here
        out["slow"] = f"{type(exc).__name__}: {exc}"
    try:
        with_time_limit(bytearray, (4 * 1024 ** 3,), 30, "allocating", memory_limit=256 * 1024 ** 2)
        out["memory"] = "allocated"
    except BaseException as exc:  # noqa: BLE001
        out["memory"] = f"{type(exc).__name__}: {exc}"
    try:
        out["quick"] = translate(spot.formula("F R2"), ["R1", "R2", "R3"], time_limit=30).n_states
    except BaseException as exc:  # noqa: BLE001
        out["quick"] = f"{type(exc).__name__}: {exc}"
    queue.put(out)


def test_limits_stop_a_translation_inside_a_daemonic_process():
    """A Dask worker under its nanny is a daemonic process, where multiprocessing may start no
    child; the time and memory limits still hold there, and a quick call still answers."""
    ctx = mp.get_context("fork")
    queue = ctx.Queue()
    proc = ctx.Process(target=_bounded_calls_here, args=(queue,), daemon=True)
    proc.start()
    out = queue.get(timeout=60)
    proc.join()
    assert out["daemon"] is True
    assert out["slow"].startswith("Spot did not finish translating") and "within 1 s" in out["slow"], out
    # the limit stopped it, not the end of Spot's work: a bound 30 times the limit, which no
    # load reaches (left alone, Spot was still translating it after 60 s)
    assert out["slow_seconds"] < 30
    assert out["memory"].startswith("TranslationTimeout: allocating exceeded its memory limit"), out
    assert out["quick"] == 2, out


# ---- infrastructure errors, locally ---------------------------------------------------------
def test_an_infrastructure_error_is_reported_not_a_disagreement_and_resume_redoes_it(
        tmp_path, capsys, monkeypatch):
    from footstep_ltl import verify
    out = tmp_path / "t.csv"
    suite = str(_suite(tmp_path))

    def no_child(*args, **kwargs):
        raise InfrastructureError("checking the trace: cannot start a child process (BlockingIOError)")
    monkeypatch.setattr(verify, "with_time_limit", no_child)
    verify.clear_caches()
    assert main(["bench", suite, "--out", str(out), "--quiet"]) == EXIT_INFRA == 5
    printed = capsys.readouterr().out
    assert "DISAGREE" not in printed and printed.count("INFRASTRUCTURE ERROR") == 2
    df = read(out)
    assert list(df["status"]) == ["infra_error"] * 2
    assert df["message"].str.contains("cannot start a child process").all()
    assert not harness.group_agreement(df.to_dict("records"))
    monkeypatch.undo()
    assert main(["bench", suite, "--out", str(out), "--quiet", "--resume"]) == 0
    df = read(out)
    assert list(df["status"]) == ["optimal"] * 2  # the failed rows were dropped and run again
    assert df["encoding"].tolist() == ["direct", "product-relaxed"]


def _dies(run):
    os._exit(9)  # as a process killed outright


def test_a_killed_process_gives_infrastructure_rows_made_by_the_client(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(executor, "execute", _dies)
    out = tmp_path / "t.csv"
    assert main(["bench", str(_suite(tmp_path)), "--out", str(out), "--quiet", "--jobs", "2"]) == EXIT_INFRA
    assert "DISAGREE" not in capsys.readouterr().out
    df = read(out)
    assert list(df["status"]) == ["infra_error"] * 2 and df["machine"].isna().all()  # ran where, unknown
    assert df["message"].str.startswith("infrastructure error: BrokenProcessPool").all()
    assert sorted(df["encoding"]) == ["direct", "product-relaxed"] and (df["case"] == "quad-N5").all()


_REAL_EXECUTE = executor.execute


def _aborts_on_one(run):
    if run.case == "quad-N6" and run.encoding == "direct":
        import faulthandler
        faulthandler.disable()  # the abort is planted: no crash report in the suite's output
        os.abort()  # as SCIP did on one instance (SIGABRT in its NLP heuristic's Ipopt/MUMPS)
    return _REAL_EXECUTE(run)


def test_a_run_that_aborts_its_process_costs_its_own_row_not_the_queues(tmp_path, monkeypatch):
    """Six runs on two processes, one of which aborts its worker: that run gets its
    infrastructure row (from its lone retry), the five others their answers; before, the broken
    pool made every unfinished run an infrastructure error, and --resume met the same abort."""
    monkeypatch.setattr(executor, "execute", _aborts_on_one)
    suite = harness.load_suite(str(_suite(tmp_path, horizons="[5, 6, 7]")))
    rows = harness.run_runs(suite.runs, tmp_path / "t.csv", jobs=2, quiet=True)
    status = {(r["case"], r["encoding"]): r["status"] for r in rows}
    assert len(rows) == 6 and status.pop(("quad-N6", "direct")) == "infra_error"
    assert set(status.values()) == {"optimal"}, status
    assert len(read(tmp_path / "t.csv")) == 6


# ---- a real cluster --------------------------------------------------------------------------
def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Cluster:
    """A ``dask scheduler`` and ``dask worker`` processes on 127.0.0.1, each in its own process
    group (a worker's nanny and its worker process are killed together)."""

    def __init__(self, tmp_path):
        self.tmp = tmp_path
        self.port = _free_port()
        self.address = f"tcp://127.0.0.1:{self.port}"
        self.procs = []
        self._start("scheduler", "--host", "127.0.0.1", "--port", str(self.port), "--no-dashboard")
        self.wait_for_workers(0)

    def _start(self, *argv):
        log = open(self.tmp / f"dask-{len(self.procs)}.log", "w")
        p = subprocess.Popen([sys.executable, "-m", "dask", *argv], stdout=log, stderr=subprocess.STDOUT,
                             start_new_session=True, cwd=self.tmp)
        self.procs.append(p)
        return p

    def worker(self, *extra):
        """A standard worker (with its nanny), one process of one thread."""
        before = self.n_workers()
        p = self._start("worker", self.address, "--nworkers", "1", "--nthreads", "1", "--no-dashboard",
                        "--host", "127.0.0.1", *extra)
        self.wait_for_workers(before + 1)
        return p

    def n_workers(self) -> int:
        from dask.distributed import Client
        with Client(self.address, timeout=30) as c:
            return len(c.scheduler_info()["workers"])

    def wait_for_workers(self, n, timeout=60):
        t0 = time.monotonic()
        while True:
            try:
                if self.n_workers() >= n:
                    return
            except OSError:
                pass
            assert time.monotonic() - t0 < timeout, f"the cluster did not get {n} workers"
            time.sleep(0.3)

    def kill(self, p):
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
        p.wait()

    def close(self):
        for p in reversed(self.procs):
            self.kill(p)


@pytest.fixture
def cluster(tmp_path):
    c = Cluster(tmp_path)
    yield c
    c.close()


def _keys(df) -> list:
    return sorted(Run.key_of(r) for r in df.astype(str).to_dict("records"))


@pytest.mark.cluster
def test_a_suite_on_a_standard_dask_worker_gives_the_rows_of_a_local_run(tmp_path, cluster, capsys):
    cluster.worker()
    suite = str(_suite(tmp_path))
    local, dist = tmp_path / "local.csv", tmp_path / "dist.csv"
    assert main(["bench", suite, "--out", str(local), "--quiet"]) == 0
    assert main(["bench", suite, "--out", str(dist), "--quiet", "--cluster", cluster.address]) == 0
    capsys.readouterr()
    a, b = read(local), read(dist)
    assert list(a.columns) == list(b.columns)
    assert _keys(a) == _keys(b) and len(b) == 2
    assert list(b["status"]) == list(a["status"]) == ["optimal"] * 2
    assert b["jobs"].str.startswith("dask:tcp://127.0.0.1:").all()
    assert b["machine"].notna().all() and b["host"].notna().all()
    # the same answers: every local and distributed row of the instance agree (polished criterion)
    both = pd.concat([a, b]).to_dict("records")
    assert not harness.group_agreement(both, by=("case",))
    # resume does not care where a row was made: the local table is complete for the cluster too
    assert main(["bench", suite, "--out", str(local), "--quiet", "--cluster", cluster.address,
                 "--resume"]) == 0
    assert "0 runs this time" in capsys.readouterr().out and len(read(local)) == 2


def _rows(path) -> int:
    return max(0, len(path.read_text().splitlines()) - 1) if path.exists() else 0


def _wait_rows(path, n, bench, timeout=90):
    t0 = time.monotonic()
    while _rows(path) < n:
        assert bench.poll() is None, "bench ended early"
        assert time.monotonic() - t0 < timeout, f"fewer than {n} rows after {timeout} s"
        time.sleep(0.1)


@pytest.mark.cluster
def test_a_killed_worker_loses_no_row_and_a_resumed_run_completes_the_table(tmp_path, cluster):
    import psutil
    nanny = cluster.worker()
    suite = _suite(tmp_path, horizons="[5, 6]", repeat=4)
    total = len(harness.load_suite(str(suite)).runs)
    out = tmp_path / "t.csv"
    argv = [sys.executable, "-m", "footstep_ltl.cli", "bench", str(suite), "--out", str(out), "--quiet",
            "--cluster", cluster.address]
    # -X faulthandler: if bench hangs after Ctrl-C, SIGABRT makes it print every thread's stack
    bench = subprocess.Popen([sys.executable, "-X", "faulthandler"] + argv[1:], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    try:
        _wait_rows(out, 2, bench)
        # the worker process dies mid-run; its nanny starts another, which goes on
        worker = next(c for c in psutil.Process(nanny.pid).children() if "spawn_main" in " ".join(c.cmdline()))
        worker.kill()
        killed_at = _rows(out)
        _wait_rows(out, killed_at + 2, bench)
        # now the whole worker, nanny and all: nothing runs; the user stops bench
        cluster.kill(nanny)
        time.sleep(1.0)
        stopped_at = _rows(out)
        assert stopped_at < total, "the suite finished before the worker was killed"
        bench.send_signal(signal.SIGINT)
        try:
            code = bench.wait(timeout=60)
        except subprocess.TimeoutExpired:
            bench.send_signal(signal.SIGABRT)
            _, err = bench.communicate(timeout=30)
            err = "\n".join(line for line in err.splitlines() if not line.startswith("Extension modules"))
            pytest.fail("bench still ran 60 s after Ctrl-C; its output and threads:\n" + err[-12000:])
        assert code == 130, bench.communicate()
    finally:
        if bench.poll() is None:
            bench.kill()
    df = read(out)
    assert len(df) == stopped_at and len(set(_keys(df))) == len(df)  # whole rows, none twice
    assert set(df["status"]) == {"optimal"}
    cluster.worker()
    done = subprocess.run(argv + ["--resume"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert f"{total - stopped_at} runs this time, {total} rows" in done.stdout
    df = read(out)
    expected = sorted(r.key() for r in harness.load_suite(str(suite)).runs)
    assert _keys(df) == expected  # every run exactly once
    assert set(df["status"]) == {"optimal"}
    assert not harness.group_agreement(df.to_dict("records"))


BREAK_CHILDREN = '''
import errno, subprocess

def _no_child(*args, **kwargs):
    raise OSError(errno.EAGAIN, "Resource temporarily unavailable")

subprocess.Popen._execute_child = _no_child  # as where the node's process limit is reached
'''

OTHER_VERSION = '''
import spot
spot.version = lambda: "2.0"  # as a worker with another Spot would say
'''


@pytest.mark.cluster
def test_workers_that_cannot_run_the_tasks_give_infrastructure_errors_not_disagreements(
        tmp_path, cluster, capsys):
    suite = str(_suite(tmp_path))
    out = tmp_path / "t.csv"
    # a worker whose versions differ is refused before anything runs
    (tmp_path / "other_version.py").write_text(OTHER_VERSION)
    w = cluster.worker("--preload", str(tmp_path / "other_version.py"))
    assert main(["bench", suite, "--out", str(out), "--quiet", "--cluster", cluster.address]) == EXIT_INPUT
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"has spot 2.0, this client {spot.version()}" in err[0] and "--cluster" in err[0], err
    assert not out.exists()
    cluster.kill(w)
    cluster.wait_for_workers(0)
    # a worker that can start no child process: every try fails, and bench says why
    (tmp_path / "break_children.py").write_text(BREAK_CHILDREN)
    cluster.worker("--preload", str(tmp_path / "break_children.py"))
    assert main(["bench", suite, "--out", str(out), "--quiet", "--cluster", cluster.address]) == EXIT_INFRA
    printed = capsys.readouterr().out
    assert "DISAGREE" not in printed and printed.count("INFRASTRUCTURE ERROR") == 2, printed
    df = read(out)
    assert list(df["status"]) == ["infra_error"] * 2
    assert df["message"].str.contains("cannot start a child process").all()
    assert df["host"].notna().all()  # the worker's row: it says where it failed


def _aborts_on_direct(run):
    if run.encoding == "direct" and run.case.endswith("#1"):
        import faulthandler
        faulthandler.disable()  # the abort is planted: no crash report in the suite's output
        os.abort()
    return _REAL_EXECUTE(run)


def test_cross_shares_the_executor_one_aborted_run_costs_its_own_row_and_resume_reruns_it(
        tmp_path, monkeypatch, capsys):
    """cross runs through bench's executor: on two processes, a run that aborts its process
    gets its own infrastructure row (its formula cannot be judged, the others are judged), and
    --resume runs it again (before, the whole cross-check ended in a traceback)."""
    from footstep_ltl.bench.cross import cross
    from footstep_ltl.scenario import load
    sc = load(DATA / "quad-fixed.toml").with_(horizon=5)
    out = tmp_path / "x.csv"
    monkeypatch.setattr(executor, "execute", _aborts_on_direct)
    formulas = ["F R4", "G !R3", "R2 U R4"]
    res = cross(sc, formulas=formulas, encodings=["direct", "direct-tight"], reference=None, out=out,
                jobs=2, quiet=True)
    df = read(out)
    assert len(df) == 6 and res["counts"]["cannot_judge"] == 1 and not res["disagreements"]
    bad = df[df.status == "infra_error"]
    assert list(zip(bad.case, bad.encoding)) == [(f"{sc.name}#1", "direct")]
    monkeypatch.undo()
    again = cross(sc, formulas=formulas, encodings=["direct", "direct-tight"], reference=None, out=out,
                  jobs=2, quiet=True, resume=True)
    df = read(out)
    assert len(df) == 6 and "infra_error" not in set(df.status)
    assert again["counts"]["cannot_judge"] == 0 and not again["disagreements"]
    assert sum(again["counts"].values()) == 3


@pytest.mark.cluster
def test_cross_on_a_standard_dask_worker_gives_the_rows_of_a_local_run(tmp_path, cluster, capsys):
    cluster.worker()
    base = ["cross", str(DATA / "quad-fixed.toml"), "--horizon", "5", "--random", "2", "--formula-seed", "3",
            "--encodings", "direct,direct-tight", "--reference", "none", "--quiet"]
    local, dist = tmp_path / "local.csv", tmp_path / "dist.csv"
    assert main([*base, "--out", str(local)]) in (0, 1)
    assert main([*base, "--out", str(dist), "--cluster", cluster.address]) in (0, 1)
    out = capsys.readouterr().out
    assert "0 disagreements" in out
    a, b = read(local), read(dist)
    assert _keys(a) == _keys(b) and len(b) == 4
    assert list(b.status) == list(a.status) and list(b.verdict) == list(a.verdict)
    assert b["jobs"].str.startswith("dask:tcp://127.0.0.1:").all()
    both = pd.concat([a, b]).to_dict("records")
    assert not harness.group_agreement(both, by=("case",))
