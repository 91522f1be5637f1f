"""Cross-checking encodings on many formulas, like Spot's ltlcross for MIP encodings.

Formulas come from one of three named, reproducible sources:

* ``random``: Spot's ``randltl`` over the scenario's region propositions, from a seed, never
  passed through Spot's simplifier (its rules are for infinite words and change LTLf meaning);
* ``patterns``: one of Spot's pattern families (``spot.gen``): ``dac`` (Dwyer, Avrunin and
  Corbett's 55 specification patterns), ``eh`` (Etessami and Holzmann), ``sb`` (Somenzi and
  Bloem), ``p`` (Pelánek's BEEM patterns); their propositions p0, p1, ... become the scenario's
  regions in file order, p_i the (i mod n)-th of n regions;
* ``formulas``: a file, one formula per line (blank lines and lines starting with # skipped).

Every formula is solved by every encoding on the same instance; :func:`footstep_ltl.api.agree`
decides whether they agree.
"""
from __future__ import annotations

import contextlib
import dataclasses
from dataclasses import dataclass
import io
import re
import sys

import spot

from .. import api
from ..encodings.footstep import DEFAULT_FORMULATION
from ..errors import InputError
from ..formula import atoms, to_text
from ..solvers import DEFAULT_SOLVER, Status
from ..inputs import read_text_input
from ..limits import MAX_SEED
from . import columns
from .executor import ctrl_c_flag, executed, progress_bar
from .runs import Run
from .table import appender, done_keys, key_rows, prepare, read

#: randltl priorities: every LTL operator this project encodes (strong next comes from !X)
PRIORITIES = {"ap": 3, "false": 1, "true": 1, "not": 1, "F": 1, "G": 1, "X": 1, "equiv": 1,
              "implies": 1, "xor": 1, "R": 1, "U": 1, "W": 1, "M": 1, "and": 1, "or": 1}
#: Spot's pattern families by the names used here
PATTERN_FAMILIES = {"dac": "LTL_DAC_PATTERNS", "eh": "LTL_EH_PATTERNS", "sb": "LTL_SB_PATTERNS",
                    "p": "LTL_P_PATTERNS"}
#: limits of a cross-check's formula sources
MAX_RANDOM = 100_000
MAX_FORMULAS = 100_000


#: randltl's own atoms, made here once and in order and never freed: Spot keeps a formula's
#: identity only while it is alive, and randltl draws atoms in the order of their identities,
#: so atoms named after the regions would make the draw depend on what the process parsed
#: before (a region atom freed and made again moves behind the others). These do not.
_ATOMS: list = []


def _atoms(n: int) -> list:
    while len(_ATOMS) < n:
        _ATOMS.append(spot.formula.ap(f"__randltl{len(_ATOMS)}"))
    return _ATOMS[:n]


def random_formulas(props, k: int, seed: int, size=(5, 15)) -> list[str]:
    """k formulas of randltl over ``props``, the same for a seed whatever ran before."""
    if not 1 <= k <= MAX_RANDOM:
        raise InputError(f"the number of random formulas must be between 1 and {MAX_RANDOM}, got {k}", "random")
    if not 0 <= seed <= MAX_SEED:
        raise InputError(f"the seed must be between 0 and {MAX_SEED}, got {seed}", "seed")
    # Spot's priority parser writes into the string it is given (it tokenises the buffer in
    # place), so a shared constant string is corrupted after its first use: build a new one.
    priorities = ",".join(f"{op}={w}" for op, w in PRIORITIES.items())
    props = list(props)
    atoms = _atoms(len(props))
    names = spot.relabeling_map()
    for a, p in zip(atoms, props):
        names[a] = spot.formula.ap(p)
    gen = spot.randltl([str(a) for a in atoms], k, seed=seed, tree_size=tuple(size), simplify=0,
                       ltl_priorities=priorities)
    # when the sizes allow fewer distinct formulas than k, randltl stops early and writes a
    # warning of its own to stderr: callers say it in their words (see ``len`` of the result)
    spot_says = io.StringIO()
    with contextlib.redirect_stderr(spot_says):
        out = [to_text(spot.relabel_apply(f, names)) for f in gen]
    other = "".join(ln for ln in spot_says.getvalue().splitlines(True) if UNIQUE_WARNING not in ln)
    if other:
        sys.stderr.write(other)
    return out


#: randltl's warning when it runs out of distinct formulas
UNIQUE_WARNING = "could not generate a new unique formula"


def pattern_formulas(family: str, regions) -> list[str]:
    """Every formula of a ``spot.gen`` family, its propositions mapped onto ``regions``."""
    import spot.gen as sg
    if family not in PATTERN_FAMILIES:
        raise InputError(f"unknown pattern family {family!r} ({', '.join(PATTERN_FAMILIES)})", "patterns")
    pid = getattr(sg, PATTERN_FAMILIES[family])
    out = []
    for i in range(1, sg.ltl_pattern_max(pid) + 1):
        f = sg.ltl_pattern(pid, i)
        names = sorted(atoms(f), key=_natural)
        ren = {a: regions[j % len(regions)] for j, a in enumerate(names)}
        out.append(to_text(_rename(f, ren)))
    return out


def _natural(name: str):
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", name)]


def _rename(f, ren):
    if f.kind() == spot.op_ap:
        return spot.formula.ap(ren[f.ap_name()])
    return f.map(lambda g: _rename(g, ren))


def file_formulas(path) -> list[str]:
    """One formula per line of a text file (blank lines and # comments skipped)."""
    text = read_text_input(path, "formula file")
    out = [ln.strip() for ln in text.splitlines() if ln.strip() and not ln.strip().startswith("#")]
    if not out:
        raise InputError(f"{path}: the formula file has no formula")
    if len(out) > MAX_FORMULAS:
        raise InputError(f"{path}: more than {MAX_FORMULAS} formulas")
    return out


def random_goal(scenario, goal_seed: int, index: int) -> tuple[float, float, float]:
    """The goal of formula ``index`` under ``goal_seed``: a point drawn uniformly from a
    region drawn uniformly from the map, and a heading in [-pi/8, pi/8] (numpy's generator
    seeded by (goal_seed, index): the same goal for a formula whatever else runs). Goals that
    move make the optimum depend on the formula: with one goal, most formulas a random draw
    gives are met by the same unconstrained plan."""
    import numpy as np
    rng = np.random.default_rng([int(goal_seed), int(index)])
    region = scenario.regions[int(rng.integers(len(scenario.regions)))]
    xmin, xmax, ymin, ymax = region.bbox()
    while True:
        x, y = rng.uniform(xmin, xmax), rng.uniform(ymin, ymax)
        if region.contains(x, y, 0.0):
            return (round(float(x), 4), round(float(y), 4), round(float(rng.uniform(-0.3927, 0.3927)), 4))


def entry_formulas(entry: dict) -> list[str]:
    """The formulas of a cross-check suite's entry (its ``patterns``, ``formulas`` file or
    ``random`` draw over the scenario's propositions), in order."""
    sc = entry["scenario_obj"]
    if "patterns" in entry:
        return pattern_formulas(entry["patterns"], sc.region_names)
    if "formulas" in entry:
        return file_formulas(entry["formulas"])
    props = sc.propositions if sc.contact_ordering else sc.region_names
    return random_formulas(props, entry["random"], entry["seed"], tuple(entry["size"]))


@dataclass
class CrossCheck:
    """What a cross-check compares. The formulas: ``formulas`` (with ``part`` = (first, end),
    only those of index first <= i < end, named by their index in the whole list), else ``k``
    random ones from ``seed`` of tree sizes ``size``. The configurations: ``encodings``
    (default: every registered one) in ``formulation``, or ``configurations`` ("ENCODING" or
    "ENCODING/FORMULATION", as compare names its rows: so levers can be cross-checked beside
    encodings), and with ``reference`` (a formulation other than ``formulation``) every
    formula once more by api.REFERENCE_ENCODING in it, so that a fault of the shared footstep
    model shows as a disagreement. How each run solves: ``solver``, ``settings``,
    ``solver_seed``, ``time_limit``, ``semantics``, ``warm_start``; with ``goal_seed`` every
    formula gets its own goal (:func:`random_goal`). The rows are named ``suite`` and
    ``NAME#i`` (``name``: the scenario's by default)."""

    k: int | None = None
    seed: int | None = None
    size: tuple[int, int] = (5, 15)
    formulas: list[str] | None = None
    part: tuple[int, int] | None = None
    encodings: list[str] | None = None
    configurations: list[str] | None = None
    formulation: str = DEFAULT_FORMULATION
    reference: str | None = api.REFERENCE_FORMULATION
    solver: str = DEFAULT_SOLVER
    settings: dict | None = None
    solver_seed: int | None = None
    time_limit: float | None = None
    semantics: str = "ltlf"
    warm_start: str = "auto"
    goal_seed: int | None = None
    name: str | None = None
    suite: str = "cross"

    @classmethod
    def of_entry(cls, entry: dict, formulas: list[str], suite: str, time_limit: float | None = None,
                 part: tuple[int, int] | None = None) -> "CrossCheck":
        """A cross-check suite's ``[[cross]]`` entry (as :func:`suites.load_suite` checked it) on
        its ``formulas``; ``time_limit`` (the command line's) over the entry's own; ``part``
        over the entry's."""
        if part is None and "part" in entry:
            part = tuple(entry["part"])
        return cls(formulas=formulas, seed=None if ("patterns" in entry or "formulas" in entry) else entry["seed"],
                   encodings=entry["encodings"], formulation=entry["formulation"], solver=entry["solver"],
                   time_limit=time_limit or entry["time_limit"], semantics=entry["semantics"],
                   settings=entry["settings"], part=part, reference=entry.get("reference"),
                   name=entry["name"], suite=suite, goal_seed=entry.get("goal_seed"),
                   configurations=entry.get("configurations"))


@dataclass
class Execution:
    """Where a cross-check's rows go and how its runs run: appended to ``out`` (none: kept in
    memory) as each formula finishes; with ``resume`` the runs already there are skipped
    (their rows count in the totals); with ``fresh`` an existing table is refused unless
    ``resume`` or ``overwrite`` (which replaces it, once every input has been checked),
    without it the caller has decided; in this process, on ``jobs`` local processes, or on
    the Dask scheduler at ``cluster`` (:func:`executor.executed`)."""

    out: str | None = None
    resume: bool = False
    overwrite: bool = False
    fresh: bool = True
    jobs: int = 1
    cluster: str | None = None
    quiet: bool = False


def cross(scenario, k: int | None = None, seed: int | None = None, check: CrossCheck | None = None,
          execution: Execution | None = None, **fields) -> dict:
    """Run the cross-check ``check`` on ``scenario`` as ``execution`` says (each defaulted, and
    any of their fields given by name: ``cross(sc, 20, seed=1, encodings=[...], out=...)``);
    returns {'rows', 'disagreements', 'counts', 'formulas', 'diversity'}. A run is one
    instance (the scenario's content, :attr:`Run.instance_digest`) and configuration. The
    result's 'diversity' counts the distinct optimal traces and discrete plans the check
    compared. A formula's rows are judged and written once all its runs are back."""
    check, execution = _parameters(check, execution, k, seed, fields)
    k, seed, size, formulas, part = check.k, check.seed, check.size, check.formulas, check.part
    encodings, configurations, formulation, reference = (check.encodings, check.configurations,
                                                         check.formulation, check.reference)
    solver, settings, solver_seed, time_limit = check.solver, check.settings, check.solver_seed, check.time_limit
    semantics, warm_start, goal_seed, name, suite = (check.semantics, check.warm_start, check.goal_seed,
                                                     check.name, check.suite)
    out, resume, overwrite, fresh = execution.out, execution.resume, execution.overwrite, execution.fresh
    jobs, cluster, quiet = execution.jobs, execution.cluster, execution.quiet
    encodings = api.default_encodings() if encodings is None else list(encodings)
    for e in encodings:
        api.check_encoding(e)
    formulation = api.check_formulation(formulation)
    api.check_semantics(semantics)
    if formulas is None:  # with contact ordering the feet are propositions too
        props = scenario.propositions if scenario.contact_ordering else scenario.region_names
        formulas = random_formulas(props, k, seed, size)
    name = name or scenario.name
    first, end = part or (0, len(formulas))
    index = range(first, min(end, len(formulas)))
    if reference is not None:
        reference = api.check_formulation(reference)
    configs = ([(e, formulation) for e in encodings] if configurations is None
               else api.parse_configurations(configurations, formulation))
    ref = (api.REFERENCE_ENCODING, reference)
    if reference is not None and reference != formulation and ref not in configs:
        configs.append(ref)
    groups = [[Run(suite=suite, case=f"{name}#{i}", encoding=e, formulation=form, repeat=0,
                   solver=solver, scenario_data=sc.to_dict(), time_limit=time_limit, seed=seed,
                   semantics=semantics, settings=dict(settings or {}), relaxation=False, jobs=jobs,
                   warm_start="off" if (e, form) == ref else warm_start, solver_seed=solver_seed)
               for e, form in configs]
              for i, sc in ((i, scenario.with_(formula=formulas[i], goal=None if goal_seed is None
                                                 else random_goal(scenario, goal_seed, i))) for i in index)]
    if out and fresh and str(out) != "/dev/null":
        prepare(out, resume, overwrite)
    table = appender(out) if out else None  # before any run
    have = done_keys(out) if (out and resume) else set()
    old = _old_rows(out) if have else {}
    state = _state()
    todo = []
    for i, g in zip(index, groups):
        missing = [r for r in g if r.key() not in have]
        done = [old[r.key()] for r in g if r.key() in old]
        if missing:
            todo.append((i, missing, done))
        else:
            _tally(state, formulas[i], done)
    runs = [r for _, missing, _ in todo for r in missing]
    slot = {id(r): (i, k) for i, missing, _ in todo for k, r in enumerate(missing)}
    pending = {i: ([None] * len(missing), done) for i, missing, done in todo}
    bar = progress_bar(len(todo), quiet)
    with ctrl_c_flag() as stop, contextlib.closing(bar):
        for run, row in executed(runs, jobs, cluster, stop, batch_of=lambda r: r.case):
            i, k = slot.pop(id(run))
            rows, done = pending[i]
            rows[k] = row  # in the order of the configurations, whatever order they finish in
            if any(r is None for r in rows):
                continue
            del pending[i]
            v = api.agree(done + rows)
            for j, r in enumerate(rows):
                rows[j] = r = columns.row({**r, "formula": formulas[i], "agree": v.agree, "verdict": v.verdict,
                                           "problems": v.lines(), "formula_index": i})
                if table:
                    table.append(r)
            _tally(state, formulas[i], done + rows, v)
            bar.set_description_str(f"formula {i + 1}: {formulas[i][:40]}")
            bar.update(1)
    return {**state, "formulas": [formulas[i] for i in index], "diversity": diversity(state["rows"])}


def _parameters(check, execution, k, seed, fields) -> tuple[CrossCheck, Execution]:
    """The cross-check's and execution's parameters, with the fields given by name put in."""
    check, execution = check or CrossCheck(), execution or Execution()
    mine = {f.name for f in dataclasses.fields(CrossCheck)}
    theirs = {f.name for f in dataclasses.fields(Execution)}
    unknown = sorted(set(fields) - mine - theirs)
    if unknown:
        raise TypeError(f"cross() got unexpected parameters: {', '.join(unknown)}")
    if k is not None:
        fields["k"] = k
    if seed is not None:
        fields["seed"] = seed
    check = dataclasses.replace(check, **{n: v for n, v in fields.items() if n in mine})
    execution = dataclasses.replace(execution, **{n: v for n, v in fields.items() if n in theirs})
    return check, execution


def _old_rows(out) -> dict:
    """The rows already in a table, by run key."""
    rows = read(out).to_dict("records")
    return {key: {k: (None if isinstance(v, float) and v != v else v) for k, v in rows[i].items()}
            for key, i in key_rows(out).items()}


def _state() -> dict:
    return {"rows": [], "disagreements": [], "unjudged": [],
            "counts": {"satisfiable": 0, "unsatisfiable": 0, "time_limit": 0, "disagree": 0, "cannot_judge": 0}}


def _tally(state, text, group, v=None) -> None:
    """Count one formula's verdict (judged here unless ``v`` is given)."""
    if v is None:
        v = api.agree(group)
    state["rows"] += group
    statuses = {api.status_of(r) for r in group}
    counts = state["counts"]
    if v.disagree:
        counts["disagree"] += 1
        state["disagreements"].append({"formula": text, "problems": v.problems, "rows": group})
        return
    if not v.agree:
        counts["cannot_judge"] += 1
        state["unjudged"].append({"formula": text, "reasons": v.reasons, "rows": group})
    if any(st.limited for st in statuses):
        counts["time_limit"] += 1
    elif statuses == {Status.OPTIMAL}:
        counts["satisfiable"] += 1
    elif statuses == {Status.INFEASIBLE}:
        counts["unsatisfiable"] += 1


def diversity(rows) -> dict:
    """How much a cross-check tested: the distinct optimal traces (region sequences, with the
    feet where they are chosen) and distinct discrete plans (H, sin/cos segments and feet of
    one footstep model) over its optimal rows, and the formulas with a plan."""
    traces, plans, formulas = set(), {}, set()
    for r in rows:
        if r.get("status") != Status.OPTIMAL or not r.get("trace"):
            continue
        t = r["trace"]
        t = tuple(t) if isinstance(t, list) else str(t)
        f = r.get("feet")
        traces.add((r.get("scenario"), t, tuple(f) if isinstance(f, list) else str(f)))
        if r.get("discrete_plan"):  # counted per formulation: each has its own fingerprints
            plans.setdefault(r.get("formulation"), set()).add(r["discrete_plan"])
        formulas.add((r.get("scenario"), r.get("semantics"), r.get("formula")))
    return {"optimal_traces": len(traces), "discrete_plans": max(map(len, plans.values()), default=0),
            "formulas_with_plan": len(formulas)}


def summary(path) -> list[dict]:
    """Per cross-check entry of a table: formulas, their verdicts and the time taken, with
    every formula's rows judged again by :func:`footstep_ltl.api.agree` (not read from the
    table's ``agree`` column)."""
    import pandas as pd
    df = read(path)
    df["entry"] = df["case"].str.rsplit("#", n=1).str[0]
    out = []
    for entry, rows in df.groupby("entry", sort=False):
        state = _state()
        for case, g in rows.groupby("case", sort=False):
            recs = [{k: (None if isinstance(v, float) and v != v else v) for k, v in r.items()}
                    for r in g.to_dict("records")]
            _tally(state, recs[0]["formula"], recs)
        start = pd.to_datetime(rows["start_time"], utc=True)
        out.append({"entry": entry, "semantics": rows["semantics"].iloc[0], "horizon": int(rows["horizon"].iloc[0]),
                    "formulation": rows["formulation"].iloc[0], "formulas": rows["case"].nunique(),
                    "runs": len(rows), **state["counts"],
                    "solve_cpu_s": float(rows["solve_seconds"].sum()),
                    "first_start": str(start.min()), "last_start": str(start.max()),
                    "disagreements": [d["formula"] for d in state["disagreements"]],
                    "unjudged": [(d["formula"], d["reasons"]) for d in state["unjudged"]],
                    **diversity(state["rows"])})
    return out
