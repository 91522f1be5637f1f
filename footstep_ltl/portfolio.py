"""A portfolio of solver seeds: one instance solved with k seeds at once, one process each.
The first member that proves its answer (optimal or infeasible) wins, and the others are
stopped.

A MIP solver's time on one instance varies widely with its random seed (on this footstep
model, N = 12, five seeds gave 6.1 s to 26.9 s), so a race over k seeds takes about the
fastest of k draws. This is how one hard instance uses more than one core. Its times are
wall-clock times on k cores, so they are reported apart from the one-thread figures.

Every member is a whole :func:`footstep_ltl.api.solve`: its plan is verified in its own
process, and the winner's row is returned as it was verified. When no member proves anything
within the limit, the row with the best objective is returned with its own status (never
optimal)."""
from __future__ import annotations

import multiprocessing as mp
from multiprocessing.connection import wait
import os
import signal
import time

from .errors import InfrastructureError, InputError
from .scenario import Scenario
from .status import Status

#: at most this many members (each is a process with its own solver)
MAX_MEMBERS = 64


def check_members(k) -> int:
    if isinstance(k, bool) or not isinstance(k, int) or not 1 <= k <= MAX_MEMBERS:
        raise InputError(f"portfolio: expected a number of seeds from 1 to {MAX_MEMBERS}, got {k!r}",
                         "portfolio")
    return k


def _member(conn, scenario: Scenario, seed: int, kwargs: dict) -> None:
    """One member, in its own process group (so that stopping it stops Spot's child too)."""
    os.setpgid(0, 0)
    from . import api
    try:
        row = api.solve(scenario, seed=seed, **kwargs)
    except Exception as exc:  # noqa: BLE001 - reported as the member's row
        row = {"status": Status.ERROR, "message": f"{type(exc).__name__}: {exc}"[:500], "solver_seed": seed}
    conn.send(row)
    conn.close()


def _stop(proc) -> None:
    if proc.is_alive():
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except OSError:  # not yet its own group, or already gone
            proc.kill()
    proc.join()


def _best(rows: list[dict]) -> dict:
    """The row a race without a proof returns: the lowest objective among the rows with a plan,
    else the first row."""
    with_plan = [r for r in rows if r.get("objective") is not None]
    return min(with_plan, key=lambda r: r["objective"]) if with_plan else rows[0]


def race(scenario: Scenario, seeds: list[int], **kwargs) -> dict:
    """Solve ``scenario`` with each solver seed in ``seeds`` at once, one process each;
    ``kwargs`` go to :func:`footstep_ltl.api.solve` (encoding, formulation, solver,
    time_limit, ...). Returns the winner's row. The row's ``solver_seed`` is the first seed,
    which names the race. It also has ``portfolio`` (k), ``portfolio_seeds``, the winning seed
    (``portfolio_winner``), each member's end (``portfolio_statuses``: its status, or "stopped")
    and ``portfolio_wall_seconds`` (from the start of the race to its answer)."""
    seeds = list(seeds)
    check_members(len(seeds))
    if len(set(seeds)) != len(seeds) or not all(isinstance(s, int) and s >= 0 for s in seeds):
        raise InputError(f"portfolio: expected distinct seeds >= 0, got {seeds!r}"[:200], "portfolio")
    if mp.current_process().daemon:
        raise InputError("portfolio: this process may not start children (a Dask worker is one); "
                         "run the portfolio in a local process", "portfolio")
    ctx = mp.get_context("fork")
    t0 = time.perf_counter()
    members = {}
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
        rows, ended, winner = {}, {}, None
        while members.keys() - rows.keys() and winner is None:
            for conn in wait([c for c in members if c not in rows]):
                s, proc = members[conn]
                try:
                    rows[conn] = conn.recv()
                except EOFError:  # the member died without a word
                    rows[conn] = {"status": Status.INFRA_ERROR, "solver_seed": s,
                                  "message": f"portfolio member (seed {s}) died (exit code {proc.exitcode})"}
                ended[s] = str(rows[conn]["status"])
                if Status(rows[conn]["status"]).proven and winner is None:
                    winner = conn
        wall = time.perf_counter() - t0
    finally:
        for s, proc in members.values():
            _stop(proc)
    row = dict(rows[winner] if winner is not None else _best(list(rows.values())))
    return {**row, "solver_seed": seeds[0], "portfolio": len(seeds),
            "portfolio_seeds": ",".join(map(str, seeds)), "portfolio_winner": row.get("solver_seed"),
            "portfolio_statuses": ",".join(f"{s}:{ended.get(s, 'stopped')}" for s in seeds),
            "portfolio_wall_seconds": wall}
