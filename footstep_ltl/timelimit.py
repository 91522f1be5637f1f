"""A call bounded in time and memory: run in a child process and killed at the limit. Spot
holds the GIL in long translations, so threads cannot bound them; processes can.

The child is forked where ``multiprocessing`` may start children (the fast path). A daemonic
process may not (``multiprocessing`` refuses: a Dask worker under its nanny is one), so there
the child is a fresh interpreter started with ``subprocess``, the call pickled to its stdin
and the answer read from its stdout; it arms its own limits (``RLIMIT_AS``, and a real-time
timer whose signal ends it) once its imports are done."""
from __future__ import annotations

import multiprocessing as mp
import os
import pickle
import resource
import signal
import subprocess
import sys
import time

from .errors import InfrastructureError, TranslationTimeout

#: seconds a fresh interpreter may take to start and import the call's module before the
#: call's own time limit starts (a slow shared file system on a cluster node)
STARTUP_SECONDS = 60.0
#: the forked child's own timer (a backstop should its parent die) rings this much after the limit
BACKSTOP_SECONDS = 1.0


def _vm_bytes() -> int:
    """This process's current virtual memory size (0 when /proc is not there)."""
    try:
        with open("/proc/self/statm") as fh:
            return int(fh.read().split()[0]) * resource.getpagesize()
    except (OSError, ValueError, IndexError):
        return 0


def _arm(time_limit: float | None, memory_limit: int | None) -> None:
    """In the child: the address space may grow by ``memory_limit`` bytes from here, and
    SIGALRM (default action: the kernel ends the process, GIL or not) rings at ``time_limit``."""
    if memory_limit is not None:
        cap = _vm_bytes() + int(memory_limit)
        resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
    if time_limit is not None:
        signal.signal(signal.SIGALRM, signal.SIG_DFL)
        signal.setitimer(signal.ITIMER_REAL, time_limit)


def _call(fn, args) -> tuple[str, object]:
    try:
        return "ok", fn(*args)
    except MemoryError:
        return "memory", "out of memory"
    except Exception as exc:  # pragma: no cover - reported to the parent
        return "error", f"{exc.__class__.__name__}: {exc}"


def _child(conn, fn, args, time_limit, memory_limit):
    try:
        _arm(None if time_limit is None else time_limit + BACKSTOP_SECONDS, memory_limit)
        conn.send(_call(fn, args))
    finally:
        conn.close()


def forking_allowed() -> bool:
    """``multiprocessing`` may start a child here: this process is not daemonic."""
    return not mp.current_process().daemon


def with_time_limit(fn, args, time_limit: float | None, what: str, memory_limit: int | None = None):
    """fn(*args) in a child process, killed after ``time_limit`` seconds, its address space
    allowed to grow by ``memory_limit`` bytes (TranslationTimeout when either is hit); called
    directly when both are None. ``fn`` and ``args`` must pickle where the child is started
    with ``subprocess``. InfrastructureError when no child can be started or it is killed."""
    if time_limit is None and memory_limit is None:
        return fn(*args)
    run = forked if forking_allowed() else spawned
    return run(fn, args, time_limit, what, memory_limit)


def forked(fn, args, time_limit, what, memory_limit=None):
    """The bounded call in a child forked by ``multiprocessing``."""
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(child, fn, args, time_limit, memory_limit), daemon=True)
    try:
        proc.start()
    except (OSError, AssertionError) as exc:
        raise InfrastructureError(f"{what}: cannot start a child process ({exc.__class__.__name__}: {exc})") from None
    child.close()
    if not parent.poll(time_limit):
        proc.kill()
        proc.join()
        raise timeout_error(what, time_limit)
    try:
        tag, payload = parent.recv()
    except EOFError:  # the child died without a word
        tag, payload = None, None
    proc.join()
    return _answer(tag, payload, proc.exitcode, "", what, time_limit, memory_limit)


#: the child's first statement: the parent's import path, then the call (both from stdin)
_BOOT = ("import pickle, sys; sys.path[:] = pickle.load(sys.stdin.buffer); "
         "from footstep_ltl.timelimit import _serve; _serve()")


def spawned(fn, args, time_limit, what, memory_limit=None):
    """The bounded call in a fresh interpreter started with ``subprocess`` (allowed in a
    daemonic process)."""
    payload = pickle.dumps(list(sys.path)) + pickle.dumps((fn, args, time_limit, memory_limit))
    try:
        proc = subprocess.Popen([sys.executable, "-c", _BOOT], stdin=subprocess.PIPE,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    except OSError as exc:
        raise InfrastructureError(f"{what}: cannot start a child process ({exc.__class__.__name__}: {exc})") from None
    wait = None if time_limit is None else time_limit + STARTUP_SECONDS
    try:
        out, err = proc.communicate(payload, timeout=wait)
    except subprocess.TimeoutExpired:  # its own timer did not ring: it never got to the call
        proc.kill()
        proc.communicate()
        raise InfrastructureError(f"{what}: the child process did not start within {STARTUP_SECONDS:g} s") from None
    try:
        tag, answer = pickle.loads(out)
    except Exception:  # noqa: BLE001 - no answer: the exit status says why
        tag, answer = None, None
    return _answer(tag, answer, proc.returncode, err.decode(errors="replace"), what, time_limit, memory_limit)


def _serve() -> None:
    """The child of :func:`spawned`: read the call, arm the limits, write the answer."""
    fn, args, time_limit, memory_limit = pickle.load(sys.stdin.buffer)
    result = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)  # whatever the call prints goes to stderr, not into the answer
    _arm(time_limit, memory_limit)
    answer = _call(fn, args)
    signal.setitimer(signal.ITIMER_REAL, 0)
    pickle.dump(answer, result)
    result.close()


def timeout_error(what, time_limit) -> TranslationTimeout:
    exc = TranslationTimeout(f"Spot did not finish {what} within {time_limit:g} s")
    exc.seconds = float(time_limit)  # the translation's budget, all of it spent
    return exc


def _answer(tag, payload, exitcode, stderr, what, time_limit, memory_limit):
    """The call's value, or the exception its child's answer or exit status stands for."""
    if tag is None:  # no answer: the exit status says why
        if exitcode == -signal.SIGALRM:
            raise timeout_error(what, time_limit)
        if exitcode == -signal.SIGKILL:
            raise InfrastructureError(f"{what}: the child process was killed (SIGKILL: the machine's "
                                      "out-of-memory killer, or from outside)")
        if exitcode is not None and exitcode > 0:
            last = (stderr.strip().splitlines() or ["no message"])[-1]
            raise InfrastructureError(f"{what}: the child process failed (exit code {exitcode}: {last})"[:400])
        tag, payload = "memory", f"the process died (exit code {exitcode})"  # a C++ abort at the cap
    if tag == "memory":
        raise TranslationTimeout(f"{what} exceeded its memory limit of "
                                 f"{(memory_limit or 0) / 1024 ** 3:g} GiB ({payload})")
    if tag != "ok":
        raise RuntimeError(f"{what} failed: {payload}")
    return payload


def cpu_seconds() -> float:
    """CPU time of this process and of its finished subprocesses (Spot's bounded calls): the
    clock of SCIP's time limit (``timing/clocktype`` 1), so that one budget covers both."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


class Budget:
    """One time limit shared by the parts of a run (translation, warm start, solve, trace
    checks, relaxation): each part gets what the parts before it left. Counted on the clock
    the solver's own limit uses: ``clock`` "cpu" (:func:`cpu_seconds`) or "wall"."""

    def __init__(self, seconds: float | None, clock: str = "cpu"):
        if clock not in ("cpu", "wall"):
            raise ValueError(f"clock must be cpu or wall, got {clock!r}")
        self.seconds = seconds
        self.clock = clock
        self.start = cpu_seconds()
        self.wall_start = time.perf_counter()

    def cpu(self) -> float:
        """CPU seconds of the run so far (this process and its finished children)."""
        return cpu_seconds() - self.start

    def spent(self) -> float:
        """Seconds of the budget spent, on its clock."""
        return self.cpu() if self.clock == "cpu" else self.wall()

    def wall(self) -> float:
        return time.perf_counter() - self.wall_start

    def left(self, at_least: float = 0.0) -> float | None:
        """Seconds left (None: no limit), and at least ``at_least``."""
        if self.seconds is None:
            return None
        return max(at_least, self.seconds - self.spent())
