"""Suites: TOML files (``suites/NAME.toml`` or a path) checked key by key and expanded into
runs; the random suites give cross-check entries instead."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
import tomllib

from .. import api
from .. import solvers
from .. import warmstart
from ..encodings.footstep import DEFAULT_FORMULATION
from ..errors import InputError
from ..inputs import read_text_input
from ..scenario import from_dict, load
from .generators import GENERATORS
from .generators.base import as_list
from . import schema
from .runs import Run
from .executor import SETTINGS_DIALECT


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
                    entry["reference"] = api.check_formulation(entry["reference"])
                except InputError as exc:
                    raise InputError(f"reference: {exc.message} (or \"none\")") from None
            for e in entry["encodings"]:
                api.check_encoding(e)
            entry["formulation"] = api.check_formulation(entry["formulation"])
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
    forms = list(dict.fromkeys(api.check_formulation(form) for form in forms))  # one name per model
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
