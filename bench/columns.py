"""The results table's columns, declared once: each column's name, type, unit, the part of a
run that writes it and the table version since which it is written. A run's row is built
from this declaration (:func:`row`: an undeclared column or a value of the wrong type is an
error of the program, raised where the row is made), and a table written by an older version
is brought to the current one by one step in the reader (:func:`upgrade`), not recognised by
guesses in every module that reads it.

Table versions: 1, every table without a ``table_version`` column (settings as a Python
repr; some rows without the later key columns); 2, settings as JSON with sorted keys, every
key column written, ``table_version`` in every row.
"""
from __future__ import annotations

import ast
from dataclasses import dataclass
import json
import math
import numbers

import numpy as np
import pandas as pd

from .runs import canonical_name, instance_digest, settings_text

#: the version of the tables this code writes
TABLE_VERSION = 2

#: the types a column may declare, and what a row's value must be for each (None: empty)
TYPES = ("str", "int", "float", "bool", "json")


@dataclass(frozen=True)
class Column:
    """One column: ``type`` one of :data:`TYPES` (``json``: a list or dict, stored as JSON
    text); ``unit`` "s" (seconds), "cost" (the model's objective), "count", or "" (none);
    ``part`` the part of the run that writes it; ``since`` the first table version with it;
    ``retired`` the version that stopped writing it (older tables still hold it)."""

    name: str
    type: str
    unit: str
    part: str
    since: int = 1
    doc: str = ""
    retired: int | None = None


def _c(name, type_, unit, part, doc="", since=1, retired=None) -> Column:
    return Column(name, type_, unit, part, since, doc, retired)


#: every column of a run's row, in the order a new table writes them
COLUMNS: tuple[Column, ...] = (
    # what was run (the executor, from the Run)
    _c("suite", "str", "", "run", "the suite or cross-check that made the run"),
    _c("case", "str", "", "run", "the case's name in its suite (cross-checks: ENTRY#i)"),
    _c("repeat", "int", "count", "run", "the repetition of the same run"),
    _c("instance_digest", "str", "", "run", "SHA-256 (16 hex digits) of the scenario's content and semantics"),
    _c("machine", "str", "", "machine", "CPU model and core count"),
    _c("host", "str", "", "machine", "the host's name"),
    _c("cpu_model", "str", "", "machine", "the CPU model"),
    _c("cores", "int", "count", "machine", "the machine's cores"),
    _c("python_version", "str", "", "machine", "Python's version"),
    _c("spot_version", "str", "", "machine", "Spot's version"),
    _c("start_time", "str", "", "run", "when the run started (UTC, ISO 8601)"),
    _c("time_limit", "float", "s", "run", "the run's limit on the solver's clock (empty: none)"),
    _c("threads", "int", "count", "run", "the solver's threads"),
    _c("jobs", "str", "", "run", "local processes (a number) or dask:ADDRESS"),
    _c("seed", "int", "", "run", "the seed of a cross-check's random formulas"),
    _c("solver_seed", "int", "", "run", "the solver's random seeds (0: its default path; empty: not set)"),
    _c("portfolio", "int", "count", "run", "seeds raced, one process each (empty: one seed)"),
    _c("clock", "str", "", "run", "the clock of the limit and of solve_seconds: cpu or wall"),
    _c("solver_defaults", "str", "", "run", "the revision of the backend's own defaults (empty: r1)"),
    _c("solver_name", "str", "", "run", "the solver as the suite named it"),
    _c("settings", "str", "", "run", "solver settings in SCIP's parameter names, as JSON with sorted keys"),
    _c("settings_applied", "bool", "", "run", "the backend took the settings (false: not its dialect)"),
    _c("scenario_data", "json", "", "run", "the instance in the scenario file format"),
    _c("command", "str", "", "run", "the command that started the run"),
    _c("table_version", "int", "", "table", "the version of the table's format", since=2),
    # the instance and the model (api.solve and the build)
    _c("scenario", "str", "", "solve", "the scenario's name"),
    _c("formula", "str", "", "solve", "the specification (missions conjoined)"),
    _c("mission", "str", "", "solve", "the missions' label"),
    _c("horizon", "int", "count", "solve", "N, the number of footsteps"),
    _c("heading", "str", "", "solve", "fixed or free"),
    _c("encoding", "str", "", "solve", "the encoding of the specification"),
    _c("formulation", "str", "", "solve", "the footstep model's formulation (canonical name)"),
    _c("solver", "str", "", "solve", "the solver backend"),
    _c("semantics", "str", "", "solve", "ltlf or stutter"),
    _c("warm_start", "str", "", "solve", "the warm start's mode"),
    _c("setup_seconds", "float", "s", "solve", "wall time to begin the row and set the limits"),
    _c("binaries", "int", "count", "build", "binary variables of the model"),
    _c("continuous", "int", "count", "build", "continuous variables"),
    _c("constraints", "int", "count", "build", "rows"),
    _c("encoding_binaries", "int", "count", "build", "the encoding's own binaries"),
    _c("encoding_continuous", "int", "count", "build", "the encoding's own continuous variables"),
    _c("encoding_constraints", "int", "count", "build", "the encoding's own rows"),
    _c("auto_choice", "str", "", "build", "the encoding auto chose"),
    _c("auto_reason", "str", "", "build", "the tree's path to that choice"),
    _c("network_edges", "int", "count", "build", "Logic Network Flow's edges"),
    _c("automaton_states", "int", "count", "translation", "states of Spot's automaton"),
    _c("automaton_transitions", "int", "count", "translation", "its transitions"),
    _c("translate_seconds", "float", "s", "translation", "Spot's translation time (0 on a cache hit)"),
    _c("translate_wall_seconds", "float", "s", "translation", "its wall time with the bounded child"),
    _c("translation_cached", "bool", "", "translation", "the translation came from the process's cache"),
    _c("formula_length", "int", "count", "build", "the formula's length (Spot's printer)"),
    _c("formula_subformulas", "int", "count", "build", "its distinct subformulas"),
    _c("build_seconds", "float", "s", "build", "wall time of the build (the translation apart)"),
    # the warm start and the graph of convex sets' certificate
    _c("warmstart_seconds", "float", "s", "warm start", "its time, inside solve_seconds"),
    _c("warmstart_objective", "float", "cost", "warm start", "the plan it found"),
    _c("warmstart_profile", "str", "", "warm start", "the heading profile of that plan"),
    _c("warmstart_clock_bound", "bool", "", "warm start", "its restricted solves ran out of their share"),
    _c("gcs_bound", "float", "cost", "gcs", "the relaxation's bound"),
    _c("gcs_relaxation_status", "str", "", "gcs", "Clarabel's status"),
    _c("gcs_relaxation_seconds", "float", "s", "gcs", "the relaxation's time"),
    _c("gcs_rounding_seconds", "float", "s", "gcs", "the rounding's time"),
    _c("gcs_candidates", "int", "count", "gcs", "paths rounded"),
    _c("gcs_plans", "int", "count", "gcs", "verified plans among them"),
    _c("gcs_objective", "float", "cost", "gcs", "the best of them"),
    _c("gcs_gap", "float", "", "gcs", "its gap to the bound"),
    _c("gcs_certified", "bool", "", "gcs", "the gap within 1e-6: no MIP solve"),
    _c("gcs_edges", "int", "count", "gcs", "the graph's edges"),
    _c("gcs_vertices", "int", "count", "gcs", "its vertices"),
    _c("gcs_message", "str", "", "gcs", "why the stage stopped"),
    # the solve
    _c("presolved_vars", "int", "count", "effort", "variables after presolve"),
    _c("presolved_binaries", "int", "count", "effort", "binaries after presolve"),
    _c("presolved_integers", "int", "count", "effort", "integers after presolve"),
    _c("presolved_constraints", "int", "count", "effort", "rows after presolve"),
    _c("lp_iterations", "int", "count", "effort", "simplex iterations"),
    _c("root_lp_iterations", "int", "count", "effort", "those at the root"),
    _c("presolve_seconds", "float", "s", "effort", "presolve time"),
    _c("root_seconds", "float", "s", "effort", "time at the root"),
    _c("tree_seconds", "float", "s", "effort", "time in the tree"),
    _c("scip_primal_dual_integral", "float", "", "effort", "SCIP's primal-dual integral"),
    _c("dual_trace", "json", "", "effort", "[[t, dual bound], ...]"),
    _c("incumbent_trace", "json", "", "anytime", "[[t, objective], ...] of the improving solutions"),
    _c("improving_solutions", "int", "count", "anytime", "their number"),
    _c("first_plan_seconds", "float", "s", "anytime", "time of the first verified plan"),
    _c("first_plan_objective", "float", "cost", "anytime", "its objective"),
    _c("within_1pct_seconds", "float", "s", "anytime", "time to within 1 % of the final objective"),
    _c("primal_integral", "float", "", "anytime", "primal integral (Berthold 2013)"),
    _c("anytime_seconds", "float", "s", "anytime", "wall time of the incumbents' checks"),
    _c("load_seconds", "float", "s", "solve", "the search's wall time outside the solver's clock"),
    _c("status", "str", "", "solve", "optimal, infeasible, time_limit, ... (footstep_ltl.status)"),
    _c("objective", "float", "cost", "solve", "the solver's objective"),
    _c("dual_bound", "float", "cost", "solve", "its dual bound"),
    _c("gap", "float", "", "solve", "relative gap"),
    _c("solve_seconds", "float", "s", "solve", "the solver's time (with the warm start) on the row's clock"),
    _c("nodes", "int", "count", "solve", "branch-and-bound nodes"),
    _c("root_bound", "float", "cost", "solve", "the dual bound at the root"),
    _c("solver_version", "str", "", "solve", "the solver and its interface's versions"),
    _c("message", "str", "", "solve", "why the run ended as it did"),
    _c("solver_vars", "int", "count", "solve", "variables the solver got"),
    _c("solver_iterations", "int", "count", "solve", "a backend's iterations"),
    _c("solver_constraints", "int", "count", "solve", "rows the solver got"),
    # the plan, checked outside the solver
    _c("trace", "json", "", "verify", "the region of each footstep"),
    _c("feet", "json", "", "verify", "left or right per footstep"),
    _c("trace_ok", "bool", "", "verify", "the trace satisfies the formula (Spot)"),
    _c("plan_ok", "bool", "", "verify", "every constraint of the plan holds"),
    _c("footsteps", "json", "", "verify", "[[x, y, theta], ...]"),
    _c("objective_check", "float", "cost", "verify", "the cost recomputed from the footsteps"),
    _c("verify_seconds", "float", "s", "verify", "the checks' time"),
    _c("plan_residual", "float", "", "verify", "the plan's largest row violation"),
    _c("polish_ok", "bool", "", "polish", "the polished plan verified"),
    _c("objective_polished", "float", "cost", "polish", "the cost of the plan with its binaries fixed"),
    _c("polish_route", "str", "", "polish", "the route that solved the fixed QCQP"),
    _c("polish_status", "str", "", "polish", "each route's status"),
    _c("polish_message", "str", "", "polish", "why a route failed"),
    _c("polish_residual", "float", "", "polish", "the polished plan's residual"),
    _c("polish_sensitivity", "float", "", "polish", "the fixed QCQP's sensitivity to a row's slack"),
    _c("polish_seconds", "float", "s", "polish", "the polish's time"),
    _c("polish_reused", "bool", "", "polish", "the same plan was polished before in this process"),
    _c("discrete_plan", "str", "", "polish", "a digest of H, the sin/cos segments and the feet"),
    _c("footsteps_polished", "json", "", "polish", "the polished footsteps"),
    _c("objective_judged", "float", "cost", "judge", "the value the agreement judges the plan by"),
    _c("judged_by", "str", "", "judge", "polish:ROUTE or solver plan"),
    _c("judged_residual", "float", "", "judge", "its residual"),
    # the relaxation and the floor
    _c("relaxation_bound", "float", "cost", "relaxation", "the continuous relaxation's optimum"),
    _c("relaxation_status", "str", "", "relaxation", "its status"),
    _c("relaxation_seconds", "float", "s", "relaxation", "its time"),
    _c("relaxation_solver", "str", "", "relaxation", "its solver"),
    _c("relaxation_message", "str", "", "relaxation", "why it was not solved"),
    _c("relaxation_gap", "float", "", "relaxation", "(optimum - bound) / max(1, |optimum|)"),
    _c("root_gap", "float", "", "relaxation", "the same for the root bound"),
    _c("floor_seconds", "float", "s", "floor", "the time with every binary fixed at the plan's"),
    _c("floor_objective", "float", "cost", "floor", "that QCQP's optimum"),
    _c("floor_status", "str", "", "floor", "its status"),
    _c("portfolio_seeds", "str", "", "portfolio", "the seeds raced"),
    _c("portfolio_winner", "int", "", "portfolio", "the seed that answered first"),
    _c("portfolio_statuses", "str", "", "portfolio", "seed:status of each"),
    _c("portfolio_wall_seconds", "float", "s", "portfolio", "the race's wall time"),
    _c("run_seconds", "float", "s", "solve", "the run's CPU time"),
    _c("run_wall_seconds", "float", "s", "solve", "the run's wall time"),
    # a cross-check's verdict, written once all of a formula's runs are back
    _c("formula_index", "int", "", "cross", "the formula's index among the entry's"),
    _c("agree", "bool", "", "cross", "the formula's rows agree"),
    _c("verdict", "str", "", "cross", "agree, disagree or cannot judge"),
    _c("problems", "json", "", "cross", "why not"),
    # written by versions before 2 only
    _c("relaxation_vars", "int", "count", "relaxation", "the relaxed model's variables", retired=2),
    _c("relaxation_constraints", "int", "count", "relaxation", "its rows", retired=2),
    _c("polish_cached", "bool", "", "polish", "the polish came from a cache shared across rows", retired=2),
)

BY_NAME: dict[str, Column] = {c.name: c for c in COLUMNS}
#: the columns this version writes
CURRENT = tuple(c.name for c in COLUMNS if c.retired is None)
#: the columns stored as JSON text, parsed into lists and dicts by the reader
JSON_COLUMNS = tuple(c.name for c in COLUMNS if c.type == "json")
#: the columns that hold numbers
NUMERIC_COLUMNS = tuple(c.name for c in COLUMNS if c.type in ("int", "float"))


def _ok(type_: str, v) -> bool:
    if v is None:
        return True
    if type_ == "str":
        return isinstance(v, str)
    if type_ == "bool":
        return isinstance(v, (bool, np.bool_))
    if type_ == "int":
        return isinstance(v, numbers.Integral) and not isinstance(v, bool)
    if type_ == "float":
        return isinstance(v, numbers.Real) and not isinstance(v, bool)
    return isinstance(v, (list, tuple, dict))


def row(values: dict) -> dict:
    """The row of ``values`` in declaration order. A column this version does not declare,
    or a value not of its column's type, raises ValueError naming it: a part of the program
    writing something no table reader knows of is a bug, caught by the first test that runs
    it."""
    bad = sorted(k for k in values if k not in BY_NAME or BY_NAME[k].retired is not None)
    if bad:
        raise ValueError(f"undeclared result column(s) {', '.join(bad)} (declare them in bench/columns.py)")
    out = {}
    for name in CURRENT:
        if name in values:
            v = values[name]
            c = BY_NAME[name]
            if not _ok(c.type, v):
                raise ValueError(f"result column {name} is {c.type}, got {type(v).__name__} {v!r:.60}")
            out[name] = v
    out["table_version"] = TABLE_VERSION
    return out


# ---------------------------------------------------------------- reading older tables

#: the key columns a version-1 table may lack, with their value then: every run of such a
#: table was one solver seed alone (no portfolio), under the first revision of the backends'
#: own defaults, and the first had no warm start
DEFAULTED = {"portfolio": "", "solver_defaults": "", "warm_start": "off"}
#: the key columns a version-1 table may lack that its rows give: from which columns
DERIVED = {"instance_digest": ("scenario_data",), "clock": ("settings",)}
#: SCIP reports an unbounded dual bound as +-1e20 (its infinity), which version-1 tables may
#: hold (and a gap computed from it); an infeasible relaxation's bound is written as inf. The
#: reader empties both in every version: neither is a finite bound to compare
INFINITE_BOUND = 1e19
BOUND_GAPS = {"root_bound": "root_gap", "relaxation_bound": "relaxation_gap", "dual_bound": None}


def _empty(v) -> bool:
    return v is None or (isinstance(v, float) and math.isnan(v)) or (isinstance(v, str) and not v)


def _v1_settings(s) -> str:
    """A version-1 settings cell (a Python repr, or empty) as version 2 writes it."""
    if isinstance(s, dict):
        return settings_text(s)
    if _empty(s):
        return settings_text({})
    try:
        d = json.loads(s)
    except ValueError:
        try:
            d = ast.literal_eval(_with_infinities(ast.parse(s, mode="eval")))
        except (ValueError, SyntaxError, TypeError):
            return s  # not settings at all: kept as it is, for the key to say so
    return settings_text(d) if isinstance(d, dict) else s


def _with_infinities(tree: ast.Expression) -> ast.Expression:
    """A Python repr's ``inf`` and ``nan`` (as ``repr(float('inf'))`` writes them) as constants,
    which :func:`ast.literal_eval` takes; no other name is."""
    class Names(ast.NodeTransformer):
        def visit_Name(self, node):
            if node.id in ("inf", "nan"):
                return ast.copy_location(ast.Constant(float(node.id)), node)
            return node
    return ast.fix_missing_locations(Names().visit(tree))


def _clock_of(settings_json: str) -> str:
    """The clock of a version-1 row without one: SCIP's CPU clock (those versions' setting)
    unless its settings name ``timing/clocktype`` 2."""
    try:
        d = json.loads(settings_json)
    except ValueError:
        d = {}
    return "wall" if isinstance(d, dict) and str(d.get("timing/clocktype", 1)) == "2" else "cpu"


def _digest_of(data, semantics) -> str:
    if isinstance(data, str) and data:
        data = json.loads(data)
    if not isinstance(data, dict):
        return ""
    return instance_digest(data, semantics if isinstance(semantics, str) and semantics else "ltlf")


def version_of(df: pd.DataFrame) -> pd.Series:
    """Each row's table version (1 where the column is missing or empty). A version that is
    not one, or one newer than this code's, is an InputError: a newer table is read by a
    newer footstep-ltl, not guessed at."""
    from ..errors import InputError
    if "table_version" not in df.columns:
        return pd.Series(1, index=df.index)
    given = df["table_version"].map(lambda v: not _empty(v))
    v = pd.to_numeric(df["table_version"], errors="coerce")
    bad = given & (v.isna() | (v != v.round()) | (v < 1))
    if bad.any():
        raise InputError(f"table_version {str(df['table_version'][bad].iloc[0])!r} is not a table version")
    v = v.fillna(1).astype(int)
    if len(v) and v.max() > TABLE_VERSION:
        raise InputError(f"table version {v.max()} is newer than this footstep-ltl's ({TABLE_VERSION}): "
                         "read it with a newer footstep-ltl")
    return v


def upgrade(df: pd.DataFrame, text: bool = False) -> pd.DataFrame:
    """A table as version :data:`TABLE_VERSION` writes it, from a table whose JSON columns
    are not yet parsed: its rows of older versions are upgraded, one step per version, and a
    key column the table lacks altogether (it predates the column, whatever its rows claim)
    is supplied. A frame without ``table_version`` (an older table, or one made by hand) is of
    version 1. With ``text`` the table was read with ``dtype=str`` (resume's keys: empty
    cells are "") and stays text; else with pandas' types (the reports). Returns a new frame."""
    df = df.copy()
    empty = "" if text else float("nan")
    old = version_of(df) < 2
    lacking = pd.Series(False, index=df.index)
    for col in (*DEFAULTED, *DERIVED):
        if col not in df.columns:
            df[col] = DEFAULTED.get(col) or ("" if col in DERIVED else empty)
            lacking = lacking | (col in DERIVED)
    df = _upgrade_1_to_2(df, old, old | lacking, empty)
    for bound, gap in BOUND_GAPS.items():  # every version: no finite bound is no bound
        if bound in df.columns:
            inf = pd.to_numeric(df[bound], errors="coerce").abs() >= INFINITE_BOUND
            df.loc[inf, bound] = empty
            if gap and gap in df.columns:
                df.loc[inf, gap] = empty
    if "formulation" in df.columns:  # one name per model, whatever order a table was written in
        names = {v: canonical_name(v) for v in df["formulation"].dropna().unique()}
        df["formulation"] = df["formulation"].map(lambda v: names.get(v, v))
    df["table_version"] = str(TABLE_VERSION) if text else TABLE_VERSION
    return df


def _upgrade_1_to_2(df: pd.DataFrame, old: pd.Series, derive: pd.Series, empty) -> pd.DataFrame:
    """Version 1 to 2: settings as sorted JSON; the key columns version 1 could leave empty
    derived from the row (``derive``: those rows, and every row of a table lacking the
    column)."""
    if "settings" in df.columns and old.any():
        df.loc[old, "settings"] = df.loc[old, "settings"].map(_v1_settings)
    miss = derive & df["clock"].map(_empty).astype(bool)
    if miss.any():
        settings = df.loc[miss, "settings"] if "settings" in df.columns else pd.Series("{}", index=df.index[miss])
        df.loc[miss, "clock"] = settings.map(lambda s: _clock_of(_v1_settings(s)))
    if "scenario_data" in df.columns:
        miss = derive & df["instance_digest"].map(_empty).astype(bool)
        if miss.any():
            sem = df.loc[miss, "semantics"] if "semantics" in df.columns else pd.Series("ltlf", index=df.index[miss])
            df.loc[miss, "instance_digest"] = [_digest_of(d, s) for d, s in zip(df.loc[miss, "scenario_data"], sem)]
    return df


def current(df: pd.DataFrame) -> pd.DataFrame:
    """``df`` as this version's table: itself when every row is of this version (as
    :func:`table.read` leaves them), else upgraded (a frame made by hand is of version 1)."""
    return df if (version_of(df) == TABLE_VERSION).all() and "table_version" in df.columns else upgrade(df)


def missing_keys(header, key) -> list[str]:
    """The key columns a table's header lacks that :func:`upgrade` cannot supply."""
    return [c for c in key if c not in header and c not in DEFAULTED
            and not all(d in header for d in DERIVED.get(c, ("-",)))]


def reference() -> str:
    """The column reference (docs/reference/columns.md), written from :data:`COLUMNS`."""
    lines = ["# The results table's columns", "",
             f"Written by `python -m footstep_ltl.bench.columns` from the declaration in "
             f"`bench/columns.py`; a test compares the two. Tables of this version carry "
             f"`table_version` {TABLE_VERSION}; the table reader upgrades the rows of older versions "
             "(a table without the column is of version 1: settings as a Python repr, some key "
             "columns missing) one step per version, so that every reader sees this version's "
             "columns. Units: s (seconds, on the row's `clock` where the solver counts them), cost "
             "(the model's objective), count.", "",
             "| column | type | unit | written by | since | meaning |", "|---|---|---|---|---|---|"]
    for c in COLUMNS:
        since = f"{c.since}" + (f", retired in {c.retired}" if c.retired else "")
        lines.append(f"| `{c.name}` | {c.type} | {c.unit} | {c.part} | {since} | {c.doc} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(reference(), end="")
