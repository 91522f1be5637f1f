"""Markdown summaries of a saved results table (never re-solves): per case and configuration
the median solve time over repeats, the ratio to a reference configuration measured in the
same run, the floor, and the sizes; and the statistics over instances x seeds (``stats``)."""
from __future__ import annotations

import math

import pandas as pd

from ..status import DEFAULT_SOLVER, Status
from . import stats


def _fmt(v, spec=".2f"):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    return format(v, spec)


def configurations(df: pd.DataFrame) -> pd.DataFrame:
    """One row per (case, encoding, formulation, solver): medians over repeats."""
    df = df.copy()
    for col in ("floor_seconds", "relaxation_gap", "root_gap", "translate_seconds"):
        if col not in df.columns:
            df[col] = float("nan")
    keys = ["case", "encoding", "formulation", "solver"]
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
    lines = ["| case | encoding | formulation | solver | status | objective | gap | solve s (median) | ratio | nodes | floor s | MIP/floor | binaries (+enc) | rows | relax gap | root gap |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for case, d in conf.groupby("case", sort=False):
        ref, ref_limited = None, False
        if reference:
            m = d
            for k, v in reference.items():
                m = m[m[k] == v]
            m = m[m["solver"] == DEFAULT_SOLVER] if "solver" not in reference else m
            if len(m):
                ref = m.iloc[0]["solve_seconds"]
                ref_limited = Status.TIME_LIMIT in m.iloc[0]["status"].split("/")
        for _, r in d.iterrows():
            if r["status"] == Status.LICENCE_LIMIT:
                lines.append(f"| {case} | {r['encoding']} | {r['formulation']} | {r['solver']} | over licence limit | - | - | - | - | - | - | - | - | - | - | - |")
                continue
            limited = Status.TIME_LIMIT in r["status"].split("/")
            if ref is None or not r["solve_seconds"] or (limited and ref_limited):
                ratio = "-"
            else:  # a time-limited time is a lower bound on the real one
                bound = ">=" if ref_limited else ("<=" if limited else "")
                ratio = f"{bound}{ref / r['solve_seconds']:.2f}x"
            floor = r["floor_seconds"]
            mf = "-" if floor is None or math.isnan(floor) or floor <= 0 else f"{r['solve_seconds'] / floor:.0f}"
            lines.append(
                f"| {case} | {r['encoding']} | {r['formulation']} | {r['solver']} | {r['status']} | "
                f"{_fmt(r['objective'], '.6f')} | {_fmt(r['gap'], '.1e')} | {_fmt(r['solve_seconds'])} | {ratio} | "
                f"{_fmt(r['nodes'], '.0f')} | {_fmt(floor)} | {mf} | {int(r['binaries'])} (+{int(r['encoding_binaries'])}) | "
                f"{int(r['constraints'])} | {_fmt(r['relaxation_gap'], '.3f')} | {_fmt(r['root_gap'], '.3f')} |")
    if reference:
        lines.append("")
        lines.append("ratio = median solve time of the reference configuration ("
                     + ", ".join(f"{k} {v}" for k, v in reference.items())
                     + ", SCIP) over this configuration's, same case, same run: above 1 is faster; "
                     + "'>=' where the reference stopped at its time limit (its real time is longer), "
                     + "'-' where both did.")
    return "\n".join(lines) + "\n"


def _ci(v: tuple, spec: str) -> str:
    return "-" if any(math.isnan(x) for x in v) else f"[{v[0]:{spec}}, {v[1]:{spec}}]"


def statistics(df: pd.DataFrame) -> str:
    """Per configuration over instances x seeds, and every pair of configurations tested, in
    Markdown (conventions in :mod:`footstep_ltl.bench.stats`)."""
    rn = stats.runs(df)
    conf = stats.per_configuration(rn)
    cases, seeds = rn["case"].nunique(), rn["solver_seed"].nunique()
    lines = [f"Over {cases} instances x {seeds} seeds; time is PAR1 (a run that proved nothing counts at its "
             f"time limit); sgm = shifted geometric mean (shift {stats.TIME_SHIFT:g} s, nodes "
             f"{stats.NODE_SHIFT:g}), 95 % bootstrap interval in brackets.", "",
             "| configuration | runs | solved | time s (sgm) | 95 % interval | nodes (sgm) | 95 % interval "
             "| first plan s (sgm) | primal integral s (sgm) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for _, r in conf.iterrows():
        lines.append(f"| {r['config']} | {r['runs']} | {r['solved']} | {_fmt(r['time_sgm'])} | "
                     f"{_ci(r['time_ci'], '.2f')} | {_fmt(r['nodes_sgm'], '.0f')} | {_ci(r['nodes_ci'], '.0f')} | "
                     f"{_fmt(r['first_plan_sgm'])} | {_fmt(r['primal_integral_sgm'])} |")
    pw = stats.pairwise(rn)
    if len(pw):
        lines += ["", "Pairs, matched by (instance, seed): ratio = sgm time of B over A (above 1: A is faster); "
                  "Wilcoxon signed-rank test, two-sided, on the paired log(time + 1 s); zero differences dropped.",
                  "", "| A | B | pairs | nonzero | ratio B/A | p | p (Holm) | result |", "|---|---|---|---|---|---|---|---|"]
        for _, r in pw.iterrows():
            lines.append(f"| {r['a']} | {r['b']} | {r['pairs']} | {r['nonzero']} | {r['ratio']:.2f} | "
                         f"{_fmt(r['p'], '.2g')} | {_fmt(r['p_holm'], '.2g')} | {stats.verdict(r)} |")
    return "\n".join(lines) + "\n"
