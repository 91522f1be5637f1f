"""Markdown summaries of a saved results table (never re-solves): per case and configuration
the median solve time over repeats, the ratio to a reference configuration measured in the
same run, the floor, and the sizes; and the statistics over instances x seeds (``stats``)."""
from __future__ import annotations

import math

import pandas as pd

from ..status import DEFAULT_SOLVER, Status
from . import stats


def cell_text(v, spec=".2f"):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    return format(v, spec)


def configurations(df: pd.DataFrame) -> pd.DataFrame:
    """One row per (case, encoding, formulation, warm start, solver settings, solver): medians
    over repeats."""
    from .columns import current
    df = current(df).copy()
    for col in ("floor_seconds", "relaxation_gap", "root_gap", "translate_seconds"):
        if col not in df.columns:  # parts a run may leave out
            df[col] = float("nan")
    df["warm_start"] = df["warm_start"].fillna("off").astype(str)
    df["settings_label"] = stats.settings_label(df)  # rows that differ only in solver settings are two
    keys = ["case", "encoding", "formulation", "warm_start", "settings_label", "solver"]
    g = df.groupby(keys, sort=False)
    out = g.agg(runs=("status", "size"),
                status=("status", lambda s: "/".join(sorted(set(s)))),
                objective=("objective", "min"),
                gap=("gap", "max"),
                solve_seconds=("solve_seconds", "median"),
                nodes=("nodes", "median"),
                floor_seconds=("floor_seconds", "median"),
                binaries=("binaries", "first"),
                encoding_binaries=("encoding_binaries", "first"),
                constraints=("constraints", "first"),
                relaxation_gap=("relaxation_gap", "median"),
                root_gap=("root_gap", "median"),
                translate_seconds=("translate_seconds", "median"),
                message=("message", lambda s: next((m for m in s if isinstance(m, str) and m), ""))).reset_index()
    return out


def markdown(df: pd.DataFrame, reference: dict | None = None) -> str:
    """A markdown table; ``reference`` (e.g. {"formulation": "paper"}) names the configuration
    every ratio is taken against, within the same case."""
    conf = configurations(df)
    # the reference is looked up in each case by the columns as they are, before the labels
    # below decorate the formulation
    matches = pd.Series(bool(reference), index=conf.index)
    for k, v in (reference or {}).items():
        matches &= conf[k] == v
    if reference and "solver" not in reference:
        matches &= conf["solver"] == DEFAULT_SOLVER
    if conf["warm_start"].nunique() > 1:  # the warm start is part of the configuration
        conf["formulation"] = conf["formulation"] + ", warm start " + conf["warm_start"]
    if (conf["settings_label"] != "").any():  # so are the solver settings that differ
        conf["formulation"] = conf["formulation"] + (", " + conf["settings_label"]).where(conf["settings_label"] != "", "")
    lines = ["| case | encoding | formulation | solver | status | objective | gap | solve s (median) | ratio | nodes | floor s | MIP/floor | binaries (+enc) | rows | relax gap | root gap |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for case, d in conf.groupby("case", sort=False):
        refs = d[matches.loc[d.index]]
        for _, r in d.iterrows():
            ref, ref_limited = None, False
            if len(refs):  # of several references (two revisions, two settings), the row's own
                same = refs[refs["settings_label"] == r["settings_label"]]
                m = (same if len(same) else refs).iloc[0]
                ref, ref_limited = m["solve_seconds"], Status.TIME_LIMIT in m["status"].split("/")
            if r["status"] == Status.LICENCE_LIMIT:
                lines.append(f"| {case} | {r['encoding']} | {r['formulation']} | {r['solver']} | over licence limit | - | - | - | - | - | - | - | - | - | - | - |")
                continue
            limited = Status.TIME_LIMIT in r["status"].split("/")
            solve = r["solve_seconds"]
            if ref is None or not solve or solve != solve or (limited and ref_limited):  # none, 0 or NaN
                ratio = "-"
            else:  # a time-limited time is a lower bound on the real one
                bound = ">=" if ref_limited else ("<=" if limited else "")
                ratio = f"{bound}{ref / r['solve_seconds']:.2f}x"
            floor = r["floor_seconds"]
            mf = "-" if floor is None or math.isnan(floor) or floor <= 0 else f"{r['solve_seconds'] / floor:.0f}"
            lines.append(
                f"| {case} | {r['encoding']} | {r['formulation']} | {r['solver']} | {r['status']} | "
                f"{cell_text(r['objective'], '.6f')} | {cell_text(r['gap'], '.1e')} | {cell_text(r['solve_seconds'])} | {ratio} | "
                f"{cell_text(r['nodes'], '.0f')} | {cell_text(floor)} | {mf} | {cell_text(r['binaries'], '.0f')} "
                f"(+{cell_text(r['encoding_binaries'], '.0f')}) | "  # no model: the translation hit the limit
                f"{cell_text(r['constraints'], '.0f')} | {cell_text(r['relaxation_gap'], '.3f')} | {cell_text(r['root_gap'], '.3f')} |")
    if reference:
        lines.append("")
        lines.append("ratio = median solve time of the reference configuration ("
                     + ", ".join(f"{k} {v}" for k, v in reference.items())
                     + ", SCIP; of several such rows in a case, the one with this row's settings) over "
                     + "this configuration's, same case, same run: above 1 is faster; "
                     + "'>=' where the reference stopped at its time limit (its real time is longer), "
                     + "'-' where both did.")
    return "\n".join(lines) + "\n"


def _pattern_of(data) -> str:
    """The pattern(s) of a row's scenario (its missions), '-' for a plain formula."""
    missions = data.get("mission", []) if isinstance(data, dict) else []
    return " & ".join(m["pattern"] for m in missions) or "-"


def _seconds(r) -> str:
    limited = Status(r["status"]) == Status.TIME_LIMIT
    return (">" if limited else "") + cell_text(r["solve_seconds"], ".2f")


def _automaton(rows: pd.DataFrame) -> str:
    """States (and transitions) of the product encodings' automaton; 'empty' when no word
    over the planner's letters is accepted."""
    aut = rows.dropna(subset=["automaton_states"]) if "automaton_states" in rows.columns else rows.iloc[0:0]
    if not len(aut):
        return "-"
    r = aut.iloc[0]
    return "empty" if r["automaton_transitions"] == 0 else f"{int(r['automaton_states'])} ({int(r['automaton_transitions'])})"


#: below this every proof is instant, and the fastest one is noise
INSTANT = 0.1


def _fastest(proven: pd.DataFrame) -> tuple[str, str | None]:
    """The cell naming the encoding that proved the answer fastest, and that encoding (None
    when nothing was proven, or every proof took less than INSTANT seconds)."""
    if not len(proven):
        return "none (time limit)", None
    if proven["solve_seconds"].max() < INSTANT:
        return f"all under {INSTANT} s", None
    e = proven["solve_seconds"].idxmin()
    return f"{e} ({proven.loc[e, 'solve_seconds']:.2f} s)", e


def _pattern_line(case: str, d: pd.DataFrame, encodings: list[str]) -> tuple[str, str | None]:
    """One markdown row of the per-pattern table, and the encoding that proved it fastest."""
    from ..api import agree
    by = d.groupby("encoding", sort=False).agg(status=("status", "first"), solve_seconds=("solve_seconds", "median"),
                                              encoding_binaries=("encoding_binaries", "first"))
    by = by.reindex([e for e in encodings if e in by.index])
    cell, fastest = _fastest(by[by["status"].map(lambda s: Status(s).proven)])
    rows = [{k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in r.items()}
            for r in d.to_dict("records")]
    opt = d.loc[d["status"] == Status.OPTIMAL, "objective"]
    r0 = d.iloc[0]
    label = r0["mission"] if isinstance(r0.get("mission"), str) else r0["formula"]
    cells = [_pattern_of(r0["scenario_data"]), case, label, str(int(r0["horizon"])),
             "/".join(sorted(set(by["status"]))), cell_text(opt.min() if len(opt) else None, ".6f"), _automaton(d),
             " / ".join(str(int(v)) for v in by["encoding_binaries"]),
             " / ".join(_seconds(r) for _, r in by.iterrows()), cell,
             {"agree": "yes", "disagree": "**no**"}.get(agree(rows).verdict, "cannot judge")]
    return "| " + " | ".join(cells) + " |", fastest


def patterns_markdown(df: pd.DataFrame) -> str:
    """The per-pattern table of a suite whose cases are missions: per case the pattern, its
    answer, the automaton's size, the binaries each encoding adds, the solve times (median over
    repeats; '>' marks a time limit), the encoding that proved the answer fastest and whether
    the encodings agree (as ``compare`` checks it); then how often each encoding was the
    fastest."""
    df = df[df["status"].map(lambda s: Status(s).answered)]
    encodings = list(dict.fromkeys(df["encoding"]))
    names = " / ".join(encodings)
    lines = [f"| pattern | case | mission | N | answer | optimum | automaton states (transitions) | "
             f"added binaries: {names} | solve s: {names} | fastest proof | agree |",
             "|---" * 11 + "|"]
    wins = dict.fromkeys(encodings, 0)
    for case, d in df.groupby("case", sort=False):
        line, fastest = _pattern_line(case, d, encodings)
        lines.append(line)
        if fastest:
            wins[fastest] += 1
    totals = df.groupby("encoding")["solve_seconds"].sum()
    setup = ", ".join(f"{col} {'/'.join(map(str, dict.fromkeys(df[col])))}" for col in ("formulation", "solver"))
    lines += ["", f"fastest proof (cases where some proof took {INSTANT} s or more): "
              + ", ".join(f"{e} {n}" for e, n in wins.items())
              + "; total solve seconds: " + ", ".join(f"{e} {totals[e]:.1f}" for e in encodings)
              + f" ({setup})"]
    return "\n".join(lines) + "\n"


def _ci(v: tuple, spec: str) -> str:
    return "-" if any(math.isnan(x) for x in v) else f"[{v[0]:{spec}}, {v[1]:{spec}}]"


def statistics(df: pd.DataFrame) -> str:
    """Per configuration over instances (seeds reduced per instance first), every pair of
    configurations tested over instances, and the spread over seeds, in Markdown (conventions
    in :mod:`footstep_ltl.bench.stats`)."""
    rn = stats.runs(df)
    conf = stats.per_configuration(rn)
    cases, seeds = rn["case"].nunique(), rn["solver_seed"].nunique()
    lines = [f"Over {cases} instances x {seeds} seeds, the instance the unit: each configuration's runs on an "
             f"instance are first reduced to their shifted geometric mean over seeds. Time is PAR1 (a run that "
             f"proved nothing counts at its time limit); sgm = shifted geometric mean over instances (shift "
             f"{stats.TIME_SHIFT:g} s, nodes {stats.NODE_SHIFT:g}), 95 % bootstrap interval over instances in "
             "brackets. First plan and primal integral: a run that found no plan (where another did) is "
             "censored at its time limit; their number is in the last column.", "",
             "| configuration | instances | runs | solved | time s (sgm) | 95 % interval | nodes (sgm) | 95 % interval "
             "| first plan s (sgm) | primal integral s (sgm) | runs without a plan |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for _, r in conf.iterrows():
        lines.append(f"| {r['config']} | {r['instances']} | {r['runs']} | {r['solved']} | {cell_text(r['time_sgm'])} | "
                     f"{_ci(r['time_ci'], '.2f')} | {cell_text(r['nodes_sgm'], '.0f')} | {_ci(r['nodes_ci'], '.0f')} | "
                     f"{cell_text(r['first_plan_sgm'])} | {cell_text(r['primal_integral_sgm'])} | {r['no_plan']} |")
    pw = stats.pairwise(rn)
    if len(pw):
        lines += ["", "Pairs, over the instances both ran (each the mean over the seeds both ran): ratio = sgm "
                  "time of B over A (above 1: A is faster); Wilcoxon signed-rank test, two-sided, on the "
                  "instances' paired log(time + 1 s); zero differences dropped.",
                  "", "| A | B | instances | nonzero | ratio B/A | p | p (Holm) | result |",
                  "|---|---|---|---|---|---|---|---|"]
        for _, r in pw.iterrows():
            lines.append(f"| {r['a']} | {r['b']} | {r['instances']} | {r['nonzero']} | {r['ratio']:.2f} | "
                         f"{cell_text(r['p'], '.2g')} | {cell_text(r['p_holm'], '.2g')} | {stats.verdict(r)} |")
    spread = stats.seed_spread(rn)
    if len(spread):
        lines += ["", "Spread over seeds (the solver's performance variability, not a property of the "
                  "configuration): per instance the slowest seed's time over the fastest's, both + 1 s.", "",
                  "| configuration | instances | seeds | median ratio | largest ratio | on | its range s |",
                  "|---|---|---|---|---|---|---|"]
        for _, r in spread.iterrows():
            lines.append(f"| {r['config']} | {r['instances']} | {r['seeds']} | {r['median_ratio']:.2f} | "
                         f"{r['max_ratio']:.2f} | {r['widest']} | {r['widest_min']:.2f} to {r['widest_max']:.2f} |")
    return "\n".join(lines) + "\n"
