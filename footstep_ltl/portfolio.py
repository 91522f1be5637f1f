"""A portfolio of solver seeds: one instance solved with k seeds at once, one process each.
The first member that proves its answer (optimal or infeasible) wins, and the others are
stopped.

A MIP solver's time on one instance varies widely with its random seed (on this footstep
model, N = 12, five seeds gave 6.1 s to 26.9 s), so a race over k seeds takes about the
fastest of k draws. This is how one hard instance uses more than one core. Its times are
wall-clock times on k cores, so they are reported apart from the one-thread figures.

Every member is a whole :func:`footstep_ltl.api.solve`: its plan is verified in its own
process, and the winner's row is returned as it was verified. When no member proves anything
within the limit, the row of the best verified plan is returned with its own status (never
optimal). When no member returns a row at all (each raised or died), the race raises.

Members are stopped with SIGKILL to their process groups (Spot's child included) when the race
ends, and by the kernel when the race's process dies (Linux's parent-death signal), so none
outlives it."""
from __future__ import annotations

import ctypes
import multiprocessing as mp
from multiprocessing.connection import wait
import os
import signal
import time

from .errors import InfrastructureError, InputError, infrastructural
from .scenario import Scenario
from .status import Status

#: at most this many members (each is a process with its own solver)
MAX_MEMBERS = 64


def check_members(k) -> int:
    if isinstance(k, bool) or not isinstance(k, int) or not 1 <= k <= MAX_MEMBERS:
        raise InputError(f"expected a number of seeds from 1 to {MAX_MEMBERS}, got {k!r}", "portfolio")
    return k


#: Linux's prctl option: the signal the kernel sends a process when its parent dies
_PR_SET_PDEATHSIG = 1
#: seconds a race waits past its time limit for a member's answer (the polish and the floor
#: are not bounded by the limit) before it counts the member as lost
SLACK_SECONDS = 300.0


def _die_with_parent() -> None:
    try:
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):  # not Linux: the race's own stop still applies
        pass


def _member(conn, scenario: Scenario, seed: int, kwargs: dict) -> None:
    """One member, in its own process group (so that stopping it stops Spot's child too),
    killed by the kernel should the race's process die. Sends api.solve's row, or
    ("raised", infrastructural?, message) when api.solve raised."""
    os.setpgid(0, 0)
    _die_with_parent()
    from . import api
    try:
        answer = api.solve(scenario, seed=seed, **kwargs)
    except Exception as exc:  # noqa: BLE001 - reported to the race
        answer = ("raised", infrastructural(exc),
                  f"seed {seed}: {type(exc).__name__}: {exc}"[:300])
    conn.send(answer)
    conn.close()


def _stop(proc) -> None:
    """SIGKILL to the member's process group (its Spot child too), alive or not."""
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except OSError:  # the group is gone
        if proc.is_alive():
            proc.kill()
    proc.join()


def _best(rows: list[dict]) -> dict:
    """The row a race without a proof returns: the lowest objective among the verified plans
    (a limit's best plan), else the first row that is not an error, else the first row."""
    verified = [r for r in rows if r.get("plan_ok") and r.get("objective") is not None]
    if verified:
        return min(verified, key=lambda r: r["objective"])
    fine = [r for r in rows if r["status"] not in (Status.ERROR, Status.INFRA_ERROR)]
    return (fine or rows)[0]


def race(scenario: Scenario, seeds: list[int], **kwargs) -> dict:
    """Solve ``scenario`` with each solver seed in ``seeds`` at once, one process each;
    ``kwargs`` go to :func:`footstep_ltl.api.solve` (encoding, formulation, solver,
    time_limit, ...). Returns the winner's row, whose ``solver_seed`` is the first seed (a
    suite's run sets it to the run's round). The row also has ``portfolio`` (k),
    ``portfolio_seeds``, the winning seed (``portfolio_winner``), each member's end
    (``portfolio_statuses``: its status, "raised", "died", "lost" or "stopped") and
    ``portfolio_wall_seconds`` (from the start of the race to its answer). Raises
    InfrastructureError when no member returned a row and one of them died or failed for the
    machine's sake, RuntimeError when every member raised."""
    seeds = list(seeds)
    check_members(len(seeds))
    if len(set(seeds)) != len(seeds) or not all(isinstance(s, int) and s >= 0 for s in seeds):
        raise InputError(f"expected distinct seeds >= 0, got {seeds!r}"[:200], "portfolio")
    if mp.current_process().daemon:
        raise InputError("this process may not start children (a Dask worker is one); "
                         "run the portfolio in a local process", "portfolio")
    limit = kwargs.get("time_limit")
    patience = None if limit is None else float(limit) + SLACK_SECONDS
    ctx = mp.get_context("fork")
    t0 = time.perf_counter()
    members, rows, ends, failures = {}, {}, {}, []
    winner = None
    try:
        for s in seeds:
            parent, child = ctx.Pipe(duplex=False)
            proc = ctx.Process(target=_member, args=(child, scenario, s, kwargs))
            try:
                proc.start()
            except OSError as exc:
                raise InfrastructureError(f"portfolio: cannot start a member ({type(exc).__name__}: {exc})") from None
            child.close()
            members[parent] = (s, proc)
        pending = set(members)
        while pending and winner is None:
            left = None if patience is None else patience - (time.perf_counter() - t0)
            ready = wait(list(pending), timeout=left) if left is None or left > 0 else []
            if not ready:  # past the limit and its slack: the rest are lost
                for conn in pending:
                    ends[members[conn][0]] = "lost"
                    failures.append((members[conn][0], True, f"seed {members[conn][0]}: no answer within {patience:g} s"))
                break
            for conn in ready:
                pending.discard(conn)
                s, proc = members[conn]
                try:
                    answer = conn.recv()
                except EOFError:  # the member died without a word
                    proc.join()
                    answer = ("died", True, f"seed {s}: the member died (exit code {proc.exitcode})")
                if isinstance(answer, tuple):
                    ends[s] = answer[0]
                    failures.append((s, *answer[1:]))
                    continue
                rows[s] = answer
                ends[s] = str(answer["status"])
                if Status(answer["status"]).proven and winner is None:
                    winner = s
        wall = time.perf_counter() - t0
    finally:
        for conn, (s, proc) in members.items():
            _stop(proc)
            conn.close()
    if not rows:
        why = "; ".join(m for _, _, m in sorted(failures, key=lambda f: f[0]))  # in seed order, not arrival
        if any(infra for _, infra, _ in failures):
            raise InfrastructureError(f"portfolio: no member answered: {why}"[:500])
        raise RuntimeError(f"portfolio: every member raised: {why}"[:500])
    row = dict(rows[winner] if winner is not None else _best([rows[s] for s in seeds if s in rows]))
    return {**row, "solver_seed": seeds[0], "portfolio": len(seeds),
            "portfolio_seeds": ",".join(map(str, seeds)), "portfolio_winner": row.get("solver_seed"),
            "portfolio_statuses": ",".join(f"{s}:{ends.get(s, 'stopped')}" for s in seeds),
            "portfolio_wall_seconds": wall}
