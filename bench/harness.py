"""The benchmark harness: suites (TOML data) expanded into runs, executed sequentially (default),
in local processes (``--jobs``) or on a Dask distributed scheduler (``--cluster``), each
finished row appended to the table at once.

A run is one (case, encoding, formulation, repeat): one solve of one instance, verified, with
every figure of ``compare`` plus where and how it was measured.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math
from pathlib import Path
import sys
import tomllib

from .. import api
from .. import solvers
from ..encodings.footstep import DEFAULT_FORMULATION
from ..errors import InputError
from ..scenario import from_dict, load
from .generators import GENERATORS
from .generators.base import as_list
from .runs import Run
from .table import CsvAppender, done_keys, machine, now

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


_SUITE_KEYS = {"name", "description", "encodings", "formulations", "repeat", "seeds", "time_limit", "solver",
               "solvers", "settings", "cases", "cross", "floor", "warm_starts"}
_CASE_KEYS = {"name", "scenario", "formula", "mission", "horizon", "horizons", "goal", "encodings",
              "formulations", "generator", "time_limit", "settings", "warm_starts"}


def _case_keys() -> set[str]:
    return _CASE_KEYS.union(*(g.keys for g in GENERATORS.values()))


def _within(where: str, exc: InputError) -> InputError:
    """A library error about a suite's value (one with a ``param``), named by the file."""
    return InputError(f"{where}: {exc}") if exc.param else exc


def load_suite(spec: str, repeat: int | None = None, time_limit: float | None = None,
               seeds: int | None = None, command: str = "") -> Suite:
    """A suite by name (bench/suites/NAME.toml) or path, expanded into runs: each repeated
    with solver seeds 0..seeds-1 (the suite's ``seeds``, default 1) and ``repeat`` times
    (clock repeats of the same path); ``command`` is recorded in every row."""
    p = Path(spec)
    if not p.exists():
        p = suite_dir() / f"{spec}.toml"
    if not p.exists():
        names = ", ".join(sorted(q.stem for q in suite_dir().glob("*.toml")))
        raise InputError(f"{spec}: no such suite (shipped: {names})")
    where = str(p)
    try:
        data = tomllib.loads(p.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{where}: invalid TOML: {exc}") from None
    unknown = sorted(set(data) - _SUITE_KEYS)
    if unknown:
        raise InputError(f"{where}: unknown key(s): {', '.join(unknown)}")
    name = data.get("name", p.stem)
    if "cross" in data:
        return Suite(name, data.get("description", ""), [], "cross", data["cross"])
    reps = repeat if repeat is not None else int(data.get("repeat", 1))
    nseeds = seeds if seeds is not None else int(data.get("seeds", 1))
    if nseeds < 1:
        raise InputError(f"{where}: seeds must be at least 1, got {nseeds}")
    tl = time_limit if time_limit is not None else data.get("time_limit")
    chosen, skipped = _solvers(data, where)
    runs = []
    for i, case in enumerate(data.get("cases", [])):
        try:
            runs += _case_runs(name, data, case, f"{where}: cases[{i}]", (reps, nseeds), tl, chosen)
        except InputError as exc:
            raise _within(f"{where}: cases[{i}]", exc) from None
    if not runs:
        raise InputError(f"{where}: the suite has no cases")
    for r in runs:
        r.command = command
    return Suite(name, data.get("description", ""), runs, skipped_solvers=skipped)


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


def _case_runs(suite: str, data: dict, case: dict, where: str, rounds: tuple[int, int], tl,
               chosen) -> list[Run]:
    """The runs of one [[cases]] entry, ``rounds`` = (repeats, seeds); repeats and seeds
    outermost, so configurations are measured side by side in every round."""
    reps, nseeds = rounds
    unknown = sorted(set(case) - _case_keys())
    if unknown:
        raise InputError(f"{where}: unknown key(s): {', '.join(unknown)}")
    encs = case.get("encodings", data.get("encodings", list(api.ENCODINGS)))
    forms = case.get("formulations", data.get("formulations", [DEFAULT_FORMULATION]))
    for e in encs:
        api.check_encoding(e)
    for form in forms:
        api.check_formulation(form)
    warms = case.get("warm_starts", data.get("warm_starts", ["auto"]))
    if not isinstance(warms, list) or not warms:
        raise InputError(f"warm_starts: expected a list of auto, on, off, got {warms!r}")
    for ws in warms:
        api.check_warm_start(ws)
    settings = {**data.get("settings", {}), **case.get("settings", {})}
    return [Run(suite=suite, case=cname, encoding=e, formulation=form, repeat=rep, solver=solver,
                scenario_data=sc.to_dict(), time_limit=case.get("time_limit", tl), settings=dict(settings),
                floor=bool(data.get("floor", False)), warm_start=ws, solver_seed=seed)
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


def execute(run: Run) -> dict:
    """One run: solve and verify; returns the table row. Top-level so processes and Dask
    workers can call it."""
    sc = from_dict(run.scenario_data, run.case)
    start = now()
    settings = run.settings or None
    if not solvers.accepts_settings(run.solver, SETTINGS_DIALECT):
        settings = None  # SCIP parameters mean nothing to this backend
    row = api.solve(sc, run.encoding, run.formulation, run.solver, run.time_limit,
                    settings=settings, floor=run.floor, semantics=run.semantics,
                    warm_start=run.warm_start, seed=run.solver_seed)
    meta = {"suite": run.suite, "case": run.case, "repeat": run.repeat}
    meta.update(machine())
    meta.update(start_time=start, time_limit=run.time_limit, threads=1, jobs=run.jobs, seed=run.seed,
                solver_name=run.solver, settings=str(run.settings or {}), scenario_data=run.scenario_data,
                command=run.command)
    return {**meta, **row}


def _progress(total: int, quiet: bool):
    from tqdm import tqdm
    return tqdm(total=total, disable=quiet or not sys.stderr.isatty(), unit="run",
                dynamic_ncols=True, file=sys.stderr)


def run_runs(runs: list[Run], out: str | Path, jobs: int = 1, cluster: str | None = None,
             resume: bool = False, quiet: bool = False) -> list[dict]:
    """Execute runs, appending each finished row to ``out``; returns the rows of this call."""
    if resume:
        have = done_keys(out)
        runs = [r for r in runs if r.key() not in have]
    for r in runs:
        r.jobs = jobs if cluster is None else f"dask:{cluster}"
    table = CsvAppender(out)
    rows = []
    bar = _progress(len(runs), quiet)

    def finish(row):
        table.append(row)
        rows.append(row)
        bar.set_postfix_str(f"{row['case']} {row['encoding']}: {row['status']}")
        bar.update(1)

    try:
        if cluster is not None:
            from dask.distributed import Client, as_completed
            with Client(cluster) as client:
                futures = client.map(execute, runs, pure=False)
                for fut in as_completed(futures):
                    finish(fut.result())
        elif jobs > 1:
            from concurrent.futures import ProcessPoolExecutor, as_completed as done
            with ProcessPoolExecutor(jobs) as pool:
                futs = {pool.submit(execute, r): r for r in runs}
                for fut in done(futs):
                    finish(fut.result())
        else:
            for r in runs:
                bar.set_description_str(f"{r.case} {r.encoding}")
                finish(execute(r))
    finally:
        bar.close()
    return rows


def group_agreement(rows: list[dict], by=("suite", "case")) -> list[tuple]:
    """(group key, problems) for each group of rows that disagree: every encoding, formulation,
    solver and repeat of one case must give the same answer."""
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        groups.setdefault(tuple(r.get(k) for k in by), []).append(r)
    bad = []
    for key, rs in groups.items():
        for r in rs:  # rows read back from CSV carry NaN for missing numbers
            for k in ("objective", "gap"):
                if isinstance(r.get(k), float) and math.isnan(r[k]):
                    r[k] = None
        ok, problems = api.agree(rs)
        if not ok:
            bad.append((key, problems))
    return bad
