"""How runs are executed: one run to its table row (:func:`execute`), and many, as they finish
(:func:`executed`), in this process, in a pool of local processes (``--jobs``) or on a Dask
distributed scheduler (``--cluster``). ``bench`` and ``cross`` both run through
:func:`executed`; each writes the rows it is given.
"""
from __future__ import annotations

import contextlib
from functools import lru_cache
from pathlib import Path
import platform
import signal
import sys
import threading
import time
import traceback

from .. import api
from .. import solvers
from ..errors import InfrastructureError, InputError, infrastructural
from ..scenario import from_dict
from ..status import Status
from . import columns
from .runs import Run, settings_text
from .table import machine, now

#: the dialect of a suite's ``settings``: SCIP parameter names; they reach every backend that
#: accepts this dialect, and no other
SETTINGS_DIALECT = "scip"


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
    meta.update(start_time=start, time_limit=run.time_limit, threads=1, jobs=str(run.jobs), seed=run.seed,
                solver_seed=run.solver_seed, portfolio=run.portfolio, clock=run.clock,
                solver_defaults=run.solver_defaults,
                solver_name=run.solver, settings=settings_text(run.settings), settings_applied=applied,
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
        # a value the declaration does not allow is the program's error, in this run's row
        return columns.row({**_meta(run, start, machine(), applied), **row})
    except Exception as exc:  # noqa: BLE001 - one run's failure must not end a sweep
        return columns.row({**_meta(run, start, machine(), applied), **_crashed(sc, run, exc)})


def infra_row(run: Run, exc: BaseException) -> dict:
    """The row of a run that never came back (its process or worker lost, its task refused),
    made where the table is written: the machine it ran on is unknown."""
    sc = from_dict(run.scenario_data, run.case)
    where = dict.fromkeys(machine())
    return columns.row({**_meta(run, now(), where, None), **_failed(sc, run, Status.INFRA_ERROR),
                        "message": f"infrastructure error: {type(exc).__name__}: {exc}"[:500]})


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
        row = columns.row({**_meta(run, now(), machine(), None), **_failed(sc, run, Status.INFRA_ERROR),
                           "message": f"infrastructure error: this worker {problem}"})
    else:
        row = execute(run)
    if row["status"] == Status.INFRA_ERROR:
        raise RemoteInfrastructureError(row["message"], row)
    return row


def progress_bar(total: int, quiet: bool):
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


def raise_if_stopped(stop: threading.Event) -> None:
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
        raise_if_stopped(stop)


def execute_batch(batch: tuple[Run, ...]) -> list[dict]:
    """The rows of runs executed one after the other in one process (top-level, so a pool's
    processes can call it): the runs of one instance under several configurations share this
    process's translation, footstep model and polish."""
    return [execute(r) for r in batch]


def pooled_batches(batches: list[tuple[Run, ...]], jobs: int, stop: threading.Event):
    """(batch, future) of each batch of runs on a pool of ``jobs`` processes as it finishes,
    surviving a worker that dies (a solver that aborts the process, SIGABRT, or is killed): the
    pool breaks and every unfinished batch fails with BrokenProcessPool. The batches that may
    have been in flight, the first ``jobs + 1`` unfinished in submission order (the pool hands
    work out in that order, one ahead of its workers), then run run by run, each run alone in
    a fresh process, and the others go on in a fresh pool; a run whose lone process dies gets
    its infrastructure row. So one run that kills its process costs its own row, not the
    queue's."""
    from concurrent.futures.process import BrokenProcessPool
    queue, alone = list(batches), []
    while queue or alone:
        if alone:
            todo, width = [alone.pop(0)], 1
        else:
            todo, queue, width = queue, [], jobs
        with process_pool(width) as pool:
            futs = {pool.submit(execute_batch, b): b for b in todo}
            lost = set()
            for fut in finished_futures(futs, stop):
                if width > 1 and isinstance(fut.exception(), BrokenProcessPool):
                    lost.add(fut)
                else:  # rows, or a lone run's process lost: its infrastructure row
                    yield futs[fut], fut
        broken = [b for f, b in futs.items() if f in lost]  # in submission order
        alone += [(r,) for b in broken[:jobs + 1] for r in b]
        queue = broken[jobs + 1:] + queue


def _rows_of(batch: tuple[Run, ...], fut) -> list[dict]:
    """The rows a finished future holds, or the infrastructure rows of runs that never came back."""
    try:
        rows = fut.result()
    except RemoteInfrastructureError as exc:  # every try failed on a worker
        return [exc.row]
    except Exception as exc:  # noqa: BLE001 - the worker or process was lost, the task refused
        return [infra_row(r, exc) for r in batch]
    return rows if isinstance(rows, list) else [rows]


def _dask_runs(runs: list[Run], cluster: str, stop: threading.Event):
    """(run, future) of each run on the Dask scheduler at ``cluster`` as it finishes."""
    from dask.distributed import Client, as_completed
    client = Client(cluster, timeout=CLUSTER_TIMEOUT)
    try:
        check_workers(client)
        futures = client.map(execute_remote, runs, expected=versions(), pure=False, retries=RETRIES)
        of = dict(zip(futures, runs))
        waiting = as_completed(futures)
        while not waiting.is_empty():
            batch = waiting.next_batch(block=False)
            for fut in batch:
                yield of[fut], fut
            raise_if_stopped(stop)
            if not batch:
                time.sleep(POLL_SECONDS)
    except BaseException:  # Ctrl-C, a cluster lost, or the caller stopped: closing must not
        with contextlib.suppress(Exception):  # outlast a short bound
            client.close(timeout=CLOSE_TIMEOUT)
        raise
    client.close()


def batches_of(runs: list[Run], batch_of=None) -> list[tuple[Run, ...]]:
    """Consecutive runs with the same ``batch_of(run)`` as one batch (each run alone without)."""
    out: list[list[Run]] = []
    for r in runs:
        if batch_of is not None and out and batch_of(out[-1][-1]) == batch_of(r):
            out[-1].append(r)
        else:
            out.append([r])
    return [tuple(b) for b in out]


def executed(runs: list[Run], jobs: int = 1, cluster: str | None = None,
             stop: threading.Event | None = None, batch_of=None):
    """(run, row) of each run as it finishes: in this process (``jobs`` 1), in a pool of
    ``jobs`` processes (:func:`pooled_batches`), or on a Dask scheduler (``cluster``). Every
    run yields exactly one row; a run that never came back yields its infrastructure row.
    With ``batch_of`` (run -> key), consecutive runs of one key go to one process together
    (cross: a formula's configurations, which then share its translation and its polish);
    a batch whose process dies is run again run by run. Ctrl-C's flag ``stop``
    (:func:`ctrl_c_flag`) is looked at between runs and polls: KeyboardInterrupt, no queued
    run starts and none in flight is yielded. The one executor of ``bench`` and ``cross``:
    the callers write the rows."""
    stop = stop or threading.Event()
    local_portfolios(runs, cluster, jobs)
    for r in runs:
        r.jobs = jobs if cluster is None else f"dask:{cluster}"
    if cluster is not None:
        for run, fut in _dask_runs(runs, cluster, stop):
            yield run, _rows_of((run,), fut)[0]
    elif jobs > 1:
        for batch, fut in pooled_batches(batches_of(runs, batch_of), jobs, stop):
            rows = _rows_of(batch, fut)
            if len(rows) != len(batch):  # pragma: no cover - a batch's task returned no row per run
                rows = [infra_row(r, RuntimeError("the batch returned no row for this run")) for r in batch]
            yield from zip(batch, rows)
    else:
        for r in runs:
            raise_if_stopped(stop)
            yield r, execute(r)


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
