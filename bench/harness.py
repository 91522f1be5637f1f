"""The benchmark harness: suites (TOML data) expanded into runs, executed sequentially (default),
in local processes (``--jobs``) or on a Dask distributed scheduler (``--cluster``), each
finished row appended to the table at once.

A run is one (case, encoding, formulation, repeat): one solve of one instance, verified, with
every figure of ``compare`` plus where and how it was measured.
"""
from __future__ import annotations

import contextlib
from dataclasses import dataclass, field
from functools import lru_cache
import math
from pathlib import Path
import platform
import signal
import sys
import threading
import time
import tomllib
import traceback

from .. import api
from .. import solvers
from .. import warmstart
from ..encodings.footstep import DEFAULT_FORMULATION
from ..errors import InfrastructureError, InputError, infrastructural
from ..inputs import read_text_input
from ..scenario import from_dict, load
from ..status import Status
from .generators import GENERATORS
from .generators.base import as_list
from . import schema
from .runs import Run
from .table import appender, done_keys, drop_status, machine, now

#: the dialect of a suite's ``settings``: SCIP parameter names; they reach every backend that
#: accepts this dialect, and no other
SETTINGS_DIALECT = "scip"


def suite_dir() -> Path:
    """The shipped suite files: ``suites/`` beside this module (package data)."""
    return Path(__file__).with_name("suites")


@dataclass
class Suite:
    name: str
    description: str
    runs: list[Run]
    kind: str = "bench"          # or "cross": the random suite gives cross-check settings
    cross: dict | None = None
    skipped_solvers: list = field(default_factory=list)  # optional anchors not installed


def _within(where: str, exc: InputError) -> InputError:
    """An error about a suite's value, named by the file (and with no flag: the suite, not the
    command line, gave the value)."""
    text = str(exc)
    file = where.split(": ")[0]
    return InputError(text if text.startswith(file) else f"{where}: {text}")


def load_suite(spec: str, repeat: int | None = None, time_limit: float | None = None,
               seeds: int | None = None, command: str = "") -> Suite:
    """A suite by name (bench/suites/NAME.toml) or path, expanded into runs: each repeated
    with solver seeds 0..seeds-1 (a case's ``seeds``, else the suite's, default 1) and ``repeat`` times
    (clock repeats of the same path); ``command`` is recorded in every row. Every key is
    checked here, before anything runs; an error names the file."""
    p = Path(spec)
    if not p.exists() and not p.suffix and (suite_dir() / f"{spec}.toml").exists():
        p = suite_dir() / f"{spec}.toml"
    if not p.exists() and "/" not in spec and not p.suffix:
        names = ", ".join(sorted(q.stem for q in suite_dir().glob("*.toml")))
        raise InputError(f"{spec}: no such suite (shipped: {names})")
    where = str(p)
    try:
        data = tomllib.loads(read_text_input(p, "suite file"))
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{where}: invalid TOML: {exc}") from None
    schema.check(data, schema.SUITE, where)
    name = data.get("name", p.stem)
    if "/" in name or name in ("", ".", ".."):
        raise InputError(f"{where}: name must not be a path, got {name!r}")
    try:
        if "cross" in data:
            return Suite(name, data.get("description", ""), [], "cross", _cross_entries(data, where))
        suite = _bench_suite(name, data, where, repeat, time_limit, seeds)
    except InputError as exc:
        raise _within(where, exc) from None
    for r in suite.runs:
        r.command = command
    return suite


def _bench_suite(name, data, where, repeat, time_limit, seeds) -> Suite:
    reps = repeat if repeat is not None else data.get("repeat", 1)
    nseeds = seeds if seeds is not None else data.get("seeds", 1)
    tl = time_limit if time_limit is not None else data.get("time_limit")
    chosen, skipped = _solvers(data, where)
    _check_settings(data.get("settings", {}), chosen, where)
    for ws in data.get("warm_starts", []):  # the suite's own list, named as such (not by a case)
        try:
            api.check_warm_start(ws)
        except InputError as exc:
            raise InputError(f"{where}: warm_starts: {exc.message}") from None
    runs = []
    for i, case in enumerate(data.get("cases", [])):
        try:
            schema.check(case, schema.CASE, f"{where}: cases[{i}]", _generator_keys())
            _check_settings(case.get("settings", {}), chosen, f"{where}: cases[{i}]")
            case_seeds = seeds if seeds is not None else case.get("seeds", nseeds)  # --seeds wins
            runs += _case_runs(name, data, case, f"{where}: cases[{i}]", (reps, case_seeds), tl, chosen)
        except InputError as exc:
            raise _within(f"{where}: cases[{i}]", exc) from None
    if not runs:
        raise InputError(f"{where}: the suite has no cases")
    return Suite(name, data.get("description", ""), runs, skipped_solvers=skipped)


def _cross_entries(data: dict, where: str) -> list[dict]:
    """The [cross] table (or [[cross]] tables), each checked and completed with defaults."""
    raw = data["cross"] if isinstance(data["cross"], list) else [data["cross"]]
    if not raw:
        raise InputError(f"{where}: [[cross]] has no entry")
    out = []
    for i, c in enumerate(raw):
        at = f"{where}: cross[{i}]"
        schema.check(c, schema.CROSS, at)
        if "scenario" not in c:
            raise InputError(f"{at}: needs a scenario")
        sources = [k for k in ("random", "patterns", "formulas") if k in c]
        if len(sources) > 1:
            raise InputError(f"{at}: give one of random, patterns or formulas, not {' and '.join(sources)}")
        entry = {"random": 100, "seed": 1, "size": [5, 15], "semantics": "ltlf",
                 "encodings": api.default_encodings(), "formulation": DEFAULT_FORMULATION,
                 "solver": solvers.DEFAULT_SOLVER, "settings": {}, "time_limit": data.get("time_limit"),
                 "reference": api.REFERENCE_FORMULATION, **c}
        if entry["reference"] == "none":
            entry["reference"] = None
        try:
            if entry["reference"] is not None:
                try:
                    api.check_formulation(entry["reference"])
                except InputError as exc:
                    raise InputError(f"reference: {exc.message} (or \"none\")") from None
            for e in entry["encodings"]:
                api.check_encoding(e)
            api.check_formulation(entry["formulation"])
            if "configurations" in entry:
                api.parse_configurations(entry["configurations"], entry["formulation"])
            api.check_semantics(entry["semantics"])
            entry["solver"] = solvers.parse_solver(entry["solver"])
            _check_settings(entry["settings"], [entry["solver"]], at)
            if "formulas" in c and not Path(c["formulas"]).is_absolute():
                entry["formulas"] = str(Path(where).parent / c["formulas"])
            entry["scenario_obj"] = load(entry["scenario"]).with_(horizon=entry.get("horizon"))
        except InputError as exc:
            raise _within(at, exc) from None
        entry.setdefault("name", f"{entry['scenario_obj'].name}-{entry['semantics']}-{i}")
        out.append(entry)
    names = [(e["name"], tuple(e.get("part", ()))) for e in out]
    if len(set(names)) != len(names):
        raise InputError(f"{where}: the [[cross]] entries need different names (or parts)")
    return out


def _check_settings(settings: dict, chosen: list[str], where: str) -> None:
    """Solver settings (SCIP parameters) checked by every chosen backend that takes them."""
    for sv in chosen:
        if settings and solvers.accepts_settings(sv, SETTINGS_DIALECT):
            try:
                solvers.check_settings(sv, settings)
            except InputError as exc:
                raise InputError(f"{where}: settings: {exc.message}") from None


def _solvers(data: dict, where: str) -> tuple[list[str], list[str]]:
    """The suite's solvers: (installed ones, optional anchors that are not installed)."""
    wanted = data.get("solvers", [data.get("solver", solvers.DEFAULT_SOLVER)])
    chosen, skipped = [], []
    for sv in wanted:
        try:
            chosen.append(solvers.parse_solver(sv))
        except InputError as exc:
            if sv == wanted[0]:
                raise _within(where, exc) from None
            skipped.append(sv)  # an optional anchor solver that is not installed
    return chosen, skipped


def _generator_keys() -> set[str]:
    return set().union(*(g.keys for g in GENERATORS.values()))


def _case_runs(suite: str, data: dict, case: dict, where: str, rounds: tuple[int, int], tl,
               chosen) -> list[Run]:
    """The runs of one [[cases]] entry, ``rounds`` = (repeats, seeds); repeats and seeds
    outermost, so configurations are measured side by side in every round."""
    reps, nseeds = rounds
    encs = case.get("encodings", data.get("encodings", api.default_encodings()))
    forms = case.get("formulations", data.get("formulations", [DEFAULT_FORMULATION]))
    for e in encs:
        api.check_encoding(e)
    for form in forms:
        api.check_formulation(form)
    warms = case.get("warm_starts", data.get("warm_starts", ["auto"]))
    if not isinstance(warms, list) or not warms:
        raise InputError(f"warm_starts: expected a list of {', '.join(warmstart.MODES)}, got {warms!r}")
    for ws in warms:
        api.check_warm_start(ws)
    settings = {**data.get("settings", {}), **case.get("settings", {})}
    return [Run(suite=suite, case=cname, encoding=e, formulation=form, repeat=rep, solver=solver,
                scenario_data=sc.to_dict(), time_limit=case.get("time_limit", tl), settings=dict(settings),
                floor=bool(data.get("floor", False)), warm_start=ws, solver_seed=seed,
                portfolio=case["portfolio"] if case.get("portfolio", 1) > 1 else None)
            for sc, cname in _expand_case(case, where)
            for rep in range(reps) for seed in range(nseeds) for form in forms for ws in warms
            for solver in chosen for e in encs]


def _expand_case(case: dict, where: str):
    """(scenario, case name) pairs of one [[cases]] entry; a case's ``mission`` tables (with
    or without its ``formula``) replace the scenario's specification."""
    if "generator" in case:
        gen = case["generator"]
        if gen not in GENERATORS:
            raise InputError(f"{where}: unknown generator {gen!r} ({GENERATORS.choices()})")
        made = list(GENERATORS[gen]().cases(case))
        for data, cname in made:  # a case's name names its one generated scenario
            name = case["name"] if "name" in case and len(made) == 1 else cname
            yield _with_mission(from_dict(data, where), case, where), name
        return
    if "scenario" not in case:
        raise InputError(f"{where} needs a scenario (or a generator)")
    base = load(case["scenario"])
    for N in as_list(case.get("horizons", case.get("horizon"))):
        sc = base.with_(formula=case.get("formula") if "mission" not in case else None, horizon=N,
                        goal=tuple(case["goal"]) if "goal" in case else None)
        sc = _with_mission(sc, case, where)
        cname = case.get("name", base.name)
        if "horizons" in case:
            cname = f"{cname}-N{sc.horizon}"
        yield sc, cname


def _with_mission(sc, case: dict, where: str):
    """The scenario with the case's missions (and its formula, conjoined), if it has any."""
    if "mission" not in case:
        return sc
    if not isinstance(case["mission"], list) or not case["mission"]:
        raise InputError(f"{where}: mission must be a non-empty array of tables")
    try:
        return sc.with_(formula=case.get("formula"), missions=case["mission"])
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None


def _crashed(sc, run: Run, exc: Exception) -> dict:
    """The row of a run whose solve raised: status error (or infra_error, for a failure of the
    machine), the exception and where it was raised in the message, nothing else claimed. The
    sweep goes on; the table and the exit code (an error row disagrees) show it."""
    frame = traceback.extract_tb(exc.__traceback__)[-1]
    where = f"{Path(frame.filename).name}:{frame.lineno}"
    infra = infrastructural(exc)
    return {**_failed(sc, run, Status.INFRA_ERROR if infra else Status.ERROR),
            "message": f"{'infrastructure' if infra else 'internal'} error at {where}: "
                       f"{type(exc).__name__}: {exc}"[:500]}


def _failed(sc, run: Run, status: Status) -> dict:
    """The result columns of a run that gave no answer."""
    return {"scenario": sc.name, "formula": sc.formula, "mission": sc.mission_label,
            "horizon": sc.horizon, "encoding": run.encoding, "formulation": run.formulation,
            "solver": run.solver, "semantics": run.semantics, "warm_start": run.warm_start,
            "solver_seed": run.solver_seed, "status": status, "objective": None,
            "dual_bound": None, "gap": None, "trace": None, "trace_ok": False, "footsteps": None}


def _meta(run: Run, start: str, where: dict, applied: bool | None) -> dict:
    """The columns that say what was run, where (``where``: :func:`machine`) and how."""
    meta = {"suite": run.suite, "case": run.case, "repeat": run.repeat, "instance_digest": run.instance_digest,
            **where}
    meta.update(start_time=start, time_limit=run.time_limit, threads=1, jobs=run.jobs, seed=run.seed,
                solver_seed=run.solver_seed, portfolio=run.portfolio, clock=run.clock,
                solver_defaults=run.solver_defaults,
                solver_name=run.solver, settings=str(run.settings or {}), settings_applied=applied,
                scenario_data=run.scenario_data, command=run.command)
    return meta


def execute(run: Run) -> dict:
    """One run: solve and verify; returns the table row. Top-level so processes and Dask
    workers can call it."""
    sc = from_dict(run.scenario_data, run.case)
    start = now()
    settings = run.settings or None
    applied = True
    if settings and not solvers.accepts_settings(run.solver, SETTINGS_DIALECT):
        settings, applied = None, False  # SCIP parameters mean nothing to this backend: recorded
    kwargs = dict(encoding=run.encoding, formulation=run.formulation, solver=run.solver,
                  time_limit=run.time_limit, settings=settings, floor=run.floor, semantics=run.semantics,
                  warm_start=run.warm_start, relaxation=run.relaxation)
    try:
        if run.portfolio:  # round s races seeds s*k .. s*k + k - 1: the rounds share no seed
            from ..portfolio import race
            k, s = run.portfolio, run.solver_seed or 0
            row = {**race(sc, [s * k + i for i in range(k)], **kwargs), "solver_seed": run.solver_seed}
        else:
            row = api.solve(sc, seed=run.solver_seed, **kwargs)
    except Exception as exc:  # noqa: BLE001 - one run's failure must not end a sweep
        row = _crashed(sc, run, exc)
    return {**_meta(run, start, machine(), applied), **row}


def infra_row(run: Run, exc: BaseException) -> dict:
    """The row of a run that never came back (its process or worker lost, its task refused),
    made where the table is written: the machine it ran on is unknown."""
    sc = from_dict(run.scenario_data, run.case)
    where = dict.fromkeys(machine())
    return {**_meta(run, now(), where, None), **_failed(sc, run, Status.INFRA_ERROR),
            "message": f"infrastructure error: {type(exc).__name__}: {exc}"[:500]}


class RemoteInfrastructureError(InfrastructureError):
    """Raised by a Dask task whose run failed for the machine's sake, so that Dask retries it
    (``retries``); carries the run's row for the table should every try fail."""

    def __init__(self, message: str, row: dict):
        super().__init__(message, row)
        self.row = row

    def __str__(self) -> str:
        return self.args[0]


#: every package a run's answer depends on (and Dask's own), as :func:`versions` names them
VERSIONED = ("footstep-ltl", "spot", "scip", "python", "dask", "distributed", "cloudpickle")


@lru_cache(maxsize=1)
def versions() -> dict:
    """This process's versions of :data:`VERSIONED`; a worker must have the client's."""
    from importlib.metadata import PackageNotFoundError, version
    import cloudpickle
    import dask
    import distributed
    import spot
    from ..solvers import scip
    try:
        project = version("footstep-ltl")
    except PackageNotFoundError:  # a checkout on the path, not installed
        project = None
    return {"footstep-ltl": project, "spot": spot.version(), "scip": scip.version(),
            "python": platform.python_version(), "dask": dask.__version__,
            "distributed": distributed.__version__, "cloudpickle": cloudpickle.__version__}


def _version_problem(theirs: dict, mine: dict) -> str | None:
    for k in VERSIONED:
        if theirs.get(k) != mine.get(k):
            return f"has {k} {theirs.get(k) or '(none)'}, this client {mine.get(k)}"
    return None


def execute_remote(run: Run, expected: dict) -> dict:
    """:func:`execute` on a Dask worker: a worker whose versions differ from ``expected`` (the
    client's) runs nothing, and a failure of the machine is raised for Dask to retry."""
    problem = _version_problem(versions(), expected)
    if problem:
        sc = from_dict(run.scenario_data, run.case)
        row = {**_meta(run, now(), machine(), None), **_failed(sc, run, Status.INFRA_ERROR),
               "message": f"infrastructure error: this worker {problem}"}
    else:
        row = execute(run)
    if row["status"] == Status.INFRA_ERROR:
        raise RemoteInfrastructureError(row["message"], row)
    return row


def _progress(total: int, quiet: bool):
    from tqdm import tqdm
    return tqdm(total=total, disable=quiet or not sys.stderr.isatty(), unit="run",
                dynamic_ncols=True, file=sys.stderr)


#: seconds to wait for a Dask scheduler to answer
CLUSTER_TIMEOUT = 10
#: seconds an interrupted run gives the Dask client to close (Dask's default is twice the
#: connection timeout, and a user who pressed Ctrl-C waits for it)
CLOSE_TIMEOUT = 5


def check_cluster(address: str) -> None:
    """Refuse a scheduler address that is malformed or does not answer, and a cluster whose
    workers lack the client's versions (InputError, ``cluster``)."""
    import re
    if not re.fullmatch(r"(tcp|tls|inproc|ucx)://[^\s/:]+(:\d{1,5})?|[^\s/:]+:\d{1,5}", address):
        raise InputError(f"{address!r} is not a scheduler address (tcp://HOST:PORT)", "cluster")
    try:
        from dask.distributed import Client
    except ImportError:
        raise InputError("needs Dask distributed: pip install 'footstep-ltl[cluster]'", "cluster") from None
    try:
        client = Client(address, timeout=CLUSTER_TIMEOUT)
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(f"no Dask scheduler answers at {address} within {CLUSTER_TIMEOUT} s "
                         f"({exc.__class__.__name__})", "cluster") from None
    with client:
        check_workers(client)


def check_workers(client) -> None:
    """Every worker connected now has the client's :func:`versions` and imports the project;
    InputError naming the first that does not. (Workers that join later are checked by each
    task: :func:`execute_remote`.)"""
    mine = versions()
    for worker, theirs in sorted(client.run(versions, on_error="return").items()):
        if isinstance(theirs, BaseException):  # Dask wraps an error of the worker's in Exception
            why = str(theirs) if type(theirs) is Exception else f"{type(theirs).__name__}: {theirs}"
            raise InputError(f"worker {worker} cannot run the project ({why})"[:300], "cluster")
        problem = _version_problem(theirs, mine)
        if problem:
            raise InputError(f"worker {worker} {problem}: install the same versions on every worker",
                             "cluster")


#: Dask retries a run that failed for the machine's sake this many times (a run computes and
#: writes nothing on its worker, so running it again is safe)
RETRIES = 2


def stop_pool(pool) -> None:
    """Stop a process pool at once: cancel the queued runs and end the workers' current ones
    (their results are dropped: a run is written only when it finished)."""
    procs = list((getattr(pool, "_processes", None) or {}).values())  # shutdown forgets them
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in procs:
        if proc.is_alive():
            proc.terminate()


#: how often a loop that waits for runs looks whether Ctrl-C was pressed (s)
POLL_SECONDS = 0.1


@contextlib.contextmanager
def ctrl_c_flag():
    """An Event set by Ctrl-C (SIGINT) while the block runs, besides the KeyboardInterrupt.

    Python raises KeyboardInterrupt wherever the main thread is when it handles the signal;
    raised inside a finalizer (``__del__``, a weakref callback) it is printed as "Exception
    ignored" and lost (Python's reference, ``object.__del__``). The flag is not lost, and the
    loops that wait for runs look at it between polls. Where SIGINT is ignored, it stays
    ignored; a handler installed by someone else runs first (it is chained), and the loops stop
    on the flag all the same."""
    stop = threading.Event()
    old = signal.getsignal(signal.SIGINT)
    if threading.current_thread() is not threading.main_thread() or not callable(old):
        yield stop  # signals reach the main thread only; SIG_IGN and SIG_DFL stay as they are
        return

    def handler(signum, frame):
        stop.set()
        old(signum, frame)  # Python's default handler raises KeyboardInterrupt

    signal.signal(signal.SIGINT, handler)
    try:
        yield stop
    finally:
        signal.signal(signal.SIGINT, old)


def _raise_if(stop: threading.Event) -> None:
    if stop.is_set():
        raise KeyboardInterrupt


@contextlib.contextmanager
def process_pool(jobs: int):
    """A pool of ``jobs`` processes (concurrent.futures) that, left by an exception (Ctrl-C,
    a failed run, a caller that stopped early), starts no queued run and ends the running ones
    (:func:`stop_pool`), and otherwise waits for its workers to exit."""
    from concurrent.futures import ProcessPoolExecutor
    pool = ProcessPoolExecutor(jobs)
    try:
        yield pool
    except BaseException:
        stop_pool(pool)
        raise
    pool.shutdown()


def finished_futures(futures, stop: threading.Event):
    """Each of the ``futures`` (concurrent.futures) as it finishes; KeyboardInterrupt once
    Ctrl-C's flag ``stop`` (:func:`ctrl_c_flag`) is set, looked at every POLL_SECONDS."""
    from concurrent.futures import FIRST_COMPLETED, wait
    pending = set(futures)
    while pending:
        finished, pending = wait(pending, POLL_SECONDS, FIRST_COMPLETED)
        yield from finished
        _raise_if(stop)


def pooled_runs(runs: list[Run], jobs: int, stop: threading.Event, finish_future) -> None:
    """The runs on a pool of ``jobs`` processes, each finished future to ``finish_future(run,
    future)``, surviving a worker that dies (a solver that aborts the process, SIGABRT, or is
    killed): the pool breaks and every unfinished run fails with BrokenProcessPool. The runs
    that may have been in flight, the first ``jobs + 1`` unfinished in submission order (the
    pool hands work out in that order, one ahead of its workers), then run each alone in a
    fresh process, and the others go on in a fresh pool; a run whose lone process dies gets
    its infrastructure row. So one run that kills its process costs its own row, not the
    queue's (before, every queued run of the suite became an infrastructure error)."""
    from concurrent.futures.process import BrokenProcessPool
    queue, alone = list(runs), []
    while queue or alone:
        if alone:
            batch, width = [alone.pop(0)], 1
        else:
            batch, queue, width = queue, [], jobs
        with process_pool(width) as pool:
            futs = {pool.submit(execute, r): r for r in batch}
            lost = set()
            for fut in finished_futures(futs, stop):
                if width > 1 and isinstance(fut.exception(), BrokenProcessPool):
                    lost.add(fut)
                else:  # a row, or a lone run's process lost: its infrastructure row
                    finish_future(futs[fut], fut)
        broken = [r for f, r in futs.items() if f in lost]  # in submission order
        alone += broken[:jobs + 1]
        queue = broken[jobs + 1:] + queue


def local_portfolios(runs: list[Run], cluster: str | None, jobs: int = 1) -> None:
    """InputError when runs with a portfolio would go to a cluster (a race forks its members,
    which a Dask worker, a daemonic process, may not) or run beside other runs (a race of k
    seeds takes k cores; beside other runs its times would measure the contention)."""
    if not any(r.portfolio for r in runs):
        return
    if cluster is not None:
        raise InputError("portfolio: a race starts processes of its own, which a Dask worker may "
                         "not; run a suite with portfolio cases on local processes", "cluster")
    if jobs > 1:
        raise InputError("portfolio: a race takes a core per seed; run a suite with portfolio cases "
                         "one run at a time", "jobs")


def run_runs(runs: list[Run], out: str | Path, jobs: int = 1, cluster: str | None = None,
             resume: bool = False, quiet: bool = False) -> list[dict]:
    """Execute runs, appending each finished row to ``out`` (here, in this process, whatever
    ran them); returns the rows of this call. With ``resume`` the runs already in the table
    are skipped, and those that failed for the machine's sake (infra_error) run again, their
    old rows dropped."""
    table = appender(out)  # before any run: an --out that cannot be written is bad input
    if resume:
        drop_status(out, Status.INFRA_ERROR)
        have = done_keys(out)
        runs = [r for r in runs if r.key() not in have]
    local_portfolios(runs, cluster, jobs)
    for r in runs:
        r.jobs = jobs if cluster is None else f"dask:{cluster}"
    rows = []
    bar = _progress(len(runs), quiet)

    def finish(row):
        table.append(row)
        rows.append(row)
        bar.set_postfix_str(f"{row['case']} {row['encoding']}: {row['status']}")
        bar.update(1)

    def finish_future(run, fut):
        try:
            row = fut.result()
        except RemoteInfrastructureError as exc:  # every try failed on a worker
            row = exc.row
        except Exception as exc:  # noqa: BLE001 - the worker or process was lost, the task refused
            row = infra_row(run, exc)
        finish(row)

    with ctrl_c_flag() as stop, contextlib.closing(bar):
        if cluster is not None:
            from dask.distributed import Client, as_completed
            client = Client(cluster, timeout=CLUSTER_TIMEOUT)
            try:
                check_workers(client)
                futures = client.map(execute_remote, runs, expected=versions(), pure=False,
                                     retries=RETRIES)
                of = dict(zip(futures, runs))
                waiting = as_completed(futures)
                while not waiting.is_empty():
                    batch = waiting.next_batch(block=False)
                    for fut in batch:
                        finish_future(of[fut], fut)
                    _raise_if(stop)
                    if not batch:
                        time.sleep(POLL_SECONDS)
            except BaseException:  # Ctrl-C, or a cluster lost: the finished rows are on disk;
                with contextlib.suppress(Exception):  # closing must not outlast a short bound
                    client.close(timeout=CLOSE_TIMEOUT)
                raise
            client.close()
        elif jobs > 1:
            # Ctrl-C (here or in a worker): no queued run starts, none in flight is written,
            # the finished rows are on disk
            pooled_runs(runs, jobs, stop, finish_future)
        else:
            for r in runs:
                _raise_if(stop)
                bar.set_description_str(f"{r.case} {r.encoding}")
                finish(execute(r))
    return rows


def group_verdicts(rows: list[dict], by=("suite", "case")) -> list[tuple]:
    """(group key, Verdict) for each group of rows: every encoding, formulation, solver and
    repeat of one instance (a case of one content: its instance digest) must give the same
    answer. Rows of infrastructure errors are not compared (:func:`infra_failures` lists them)."""
    from .table import row_digest
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        groups.setdefault(tuple(r.get(k) for k in by) + (row_digest(r),), []).append(r)
    out = []
    for key, rs in groups.items():
        for r in rs:  # rows read back from CSV carry NaN for missing numbers
            for k in ("objective", "gap"):
                if isinstance(r.get(k), float) and math.isnan(r[k]):
                    r[k] = None
        out.append((key[:-1], api.agree(rs)))
    return out


def group_agreement(rows: list[dict], by=("suite", "case")) -> list[tuple]:
    """(group key, problems) for each group of rows that disagree."""
    return [(key, v.problems) for key, v in group_verdicts(rows, by) if v.disagree]


def infra_failures(rows: list[dict]) -> list[dict]:
    """The rows that failed for the machine's sake (status infra_error)."""
    return [r for r in rows if r.get("status") == Status.INFRA_ERROR]
