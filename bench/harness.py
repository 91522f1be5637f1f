"""The benchmark harness: a suite's runs (:mod:`.suites`) executed by :mod:`.executor` (in
this process, in local processes with ``--jobs``, or on a Dask distributed scheduler with
``--cluster``), each finished row appended to the table at once; the verdicts of a table's
groups of runs are :mod:`.verdicts`. The names of both are here too, for the API's users.

A run is one (case, encoding, formulation, repeat): one solve of one instance, verified, with
every figure of ``compare`` plus where and how it was measured.
"""
from __future__ import annotations

import contextlib
from pathlib import Path

from ..status import Status
from .executor import ctrl_c_flag, executed, progress_bar
from .runs import Run
from .suites import Suite, load_suite, suite_dir  # noqa: F401  (the API's names)
from .table import appender, done_keys, drop_status
from .verdicts import group_agreement, group_verdicts, infra_failures  # noqa: F401


def run_runs(runs: list[Run], out: str | Path, jobs: int = 1, cluster: str | None = None,
             resume: bool = False, quiet: bool = False) -> list[dict]:
    """Execute runs (:func:`executor.executed`), appending each finished row to ``out`` (here,
    in this process, whatever ran them); returns the rows of this call. With ``resume`` the
    runs already in the table are skipped, and those that failed for the machine's sake
    (infra_error) run again, their old rows dropped."""
    table = appender(out)  # before any run: an --out that cannot be written is bad input
    if resume:
        drop_status(out, Status.INFRA_ERROR)
        have = done_keys(out)
        runs = [r for r in runs if r.key() not in have]
    rows = []
    bar = progress_bar(len(runs), quiet)
    with ctrl_c_flag() as stop, contextlib.closing(bar):
        # Ctrl-C (here or in a worker): no queued run starts, none in flight is written, the
        # finished rows are on disk
        for _, row in executed(runs, jobs, cluster, stop):
            table.append(row)
            rows.append(row)
            bar.set_postfix_str(f"{row['case']} {row['encoding']}: {row['status']}")
            bar.update(1)
    return rows
