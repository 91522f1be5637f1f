"""A self-contained Markdown report of one saved results table, for a paper's appendix: how
the runs were made (commands, machine, versions, settings), the statistics over instances
(seeds reduced per instance first) and the pairwise tests, a per-instance table of the spread over seeds, the figures
(performance profile, variability, cactus, anytime), and the method.

It reads the table only: no solver, no Spot, nothing re-solved, so anyone can regenerate it
(``footstep-ltl report TABLE``) on a machine where none of them is installed.
"""
from __future__ import annotations

from pathlib import Path
import shlex

import pandas as pd

from . import figures, stats
from .figstyle import clock_label
from .summary import cell_text, statistics
from .table import read

#: the figures of a report, in order
REPORT_FIGURES = (figures.performance_profile, figures.variability, figures.cactus, figures.anytime_plots)


def _values(df, col) -> list[str]:
    if col not in df.columns:
        return []
    return [str(v) for v in dict.fromkeys(df[col].dropna())]


def _one(df, col, default="-") -> str:
    vals = _values(df, col)
    return ", ".join(vals) if vals else default


def setup(raw: pd.DataFrame, table: str, command: str) -> list[str]:
    """How the table was measured, from its own columns."""
    seeds = sorted({int(s) for s in raw["solver_seed"].dropna()}) if "solver_seed" in raw.columns else [0]
    starts = pd.to_datetime(raw["start_time"], utc=True) if "start_time" in raw.columns else None
    lines = ["## How this was measured", "",
             f"- Table: `{table}`, {len(raw)} rows; this report: `{command}`.",
             "- Produced by: " + "; ".join(f"`{c}`" for c in _values(raw, "command")) if _values(raw, "command")
             else "- Produced by: (not recorded in the table)",
             f"- Suite: {_one(raw, 'suite')}; instances: {raw['case'].nunique()}; "
             f"encodings: {_one(raw, 'encoding')}.",
             f"- Formulation: {_one(raw, 'formulation')}; semantics: {_one(raw, 'semantics')}.",
             f"- Solver: {_one(raw, 'solver_version')} ({_one(raw, 'solver')}), {_one(raw, 'threads')} thread(s), "
             f"settings {_one(raw, 'settings')}.",
             f"- Seeds: {', '.join(map(str, seeds))} (seed 0 is SCIP's default path; seed s >= 1 sets "
             "`randomization/randomseedshift` and `randomization/permutationseed` to s and permutes "
             "constraints and variables); clock repeats: "
             f"{int(raw['repeat'].max()) + 1 if 'repeat' in raw.columns else 1}.",
             f"- Time limit: {_one(raw, 'time_limit')} s ({clock_label(raw)} time: SCIP's `timing/clocktype`, the rows' `clock`); "
             f"jobs: {_one(raw, 'jobs')}.",
             f"- Machine: {_one(raw, 'machine')}; Python {_one(raw, 'python_version')}; "
             f"Spot {_one(raw, 'spot_version')}."]
    if starts is not None and starts.notna().any():
        lines.append(f"- Runs started between {starts.min().isoformat()} and {starts.max().isoformat()}.")
    return lines


def per_instance(raw: pd.DataFrame, per_case: bool = True) -> list[str]:
    """Per instance and configuration: the spread over seeds (without ``per_case``, a table
    of more than figures.PER_CASE_LIMIT instances gets a line saying how to list them)."""
    if figures.per_case_skipped(raw, per_case):
        return ["## Per instance: the spread over seeds", "",
                f"Left out: the table has {raw['case'].nunique()} instances, more than {figures.PER_CASE_LIMIT} "
                "(`report --per-case` lists each instance's spread)."]
    rn = stats.runs(raw)
    lines = ["## Per instance: the spread over seeds", "",
             "Median over seeds, with the smallest and largest in brackets; time PAR1.", "",
             "| instance | configuration | solved | time s | nodes | first plan s | primal integral s |",
             "|---|---|---|---|---|---|---|"]

    def spread(s, spec):
        s = s.dropna()
        if not len(s):
            return "-"
        return f"{cell_text(s.median(), spec)} [{cell_text(s.min(), spec)}, {cell_text(s.max(), spec)}]"

    for (case, conf), d in rn.groupby(["case", stats.CONFIG], sort=False):
        lines.append(f"| {case} | {conf} | {int(d['solved'].sum())}/{len(d)} | {spread(d['time'], '.2f')} | "
                     f"{spread(d['nodes'], '.0f')} | {spread(d['first_plan_seconds'], '.2f')} | "
                     f"{spread(d['primal_integral_best'], '.2f')} |")
    return lines


#: the row's timed parts, in the order a run spends them (the warm start is inside the solve)
TIME_PARTS = ("setup_seconds", "translate_seconds", "build_seconds", "solve_seconds", "load_seconds", "anytime_seconds",
              "verify_seconds", "polish_seconds", "relaxation_seconds")


def time_breakdown(raw: pd.DataFrame) -> list[str]:
    """Where the rows' wall time went, per configuration and in total: each timed part's sum
    and its share of ``run_wall_seconds``, and what no part holds (the harness's overhead:
    the wall time minus the parts, never below 0 per row). The parts are timed on the solver's
    clock or in CPU time; on a loaded machine a row's wall time exceeds them."""
    if "run_wall_seconds" not in raw.columns:
        return []
    d = stats.with_configs(raw)
    if "translate_wall_seconds" in d.columns:  # the translation's wall time, where the row has it
        d = d.assign(translate_seconds=pd.to_numeric(d["translate_wall_seconds"], errors="coerce")
                     .fillna(pd.to_numeric(d.get("translate_seconds"), errors="coerce")))
    parts = [c for c in TIME_PARTS if c in d.columns]
    num = d[parts + ["run_wall_seconds"]].apply(pd.to_numeric, errors="coerce").fillna(0.0)
    miss = num["run_wall_seconds"] - num[parts].sum(axis=1)  # what no part holds, per row
    num["outside"] = miss.clip(lower=0.0)
    cols = parts + ["outside"]
    head = [c.removesuffix("_seconds") for c in parts] + ["in no column"]
    lines = ["## Where the wall time went", "",
             "Seconds summed over the rows, and each part's share of the rows' wall time "
             "(`run_wall_seconds`); \"in no column\" is the wall time no part holds.", "",
             "| configuration | runs | wall s | " + " | ".join(head) + " |",
             "|---|---|---|" + "---|" * len(head)]
    groups = list(num.groupby(d[stats.CONFIG], sort=False)) + [("all", num)]
    for conf, g in groups:
        wall = g["run_wall_seconds"].sum()
        cells = [f"{g[c].sum():.1f} ({g[c].sum() / wall:.0%})" if wall > 0 else f"{g[c].sum():.1f}" for c in cols]
        lines.append(f"| {conf} | {len(g)} | {wall:.1f} | " + " | ".join(cells) + " |")
    wall = num["run_wall_seconds"]
    off = miss.abs() > ROW_SHARE * wall
    outside = wall.sum() - num["solve_seconds"].sum() if "solve_seconds" in num else float("nan")
    lines += ["", f"Outside `solve_seconds`: {outside:.1f} s, {outside / wall.sum():.1%} of the rows' wall time. "
              f"Rows whose parts miss their wall time by more than {ROW_SHARE:.0%}: {int(off.sum())} of {len(num)}."
              if wall.sum() > 0 else ""]
    return lines + [""]


#: a row's timed parts should sum to its wall time within this share of it
ROW_SHARE = 0.05


METHOD = """## Method

- A configuration is an encoding (with its formulation and solver where the table has several); a
  run is one (instance, seed) of it, the median over clock repeats where there are several.
- The instance is the unit of every mean, interval and test: a configuration's runs on one
  instance are first reduced to their shifted geometric mean over seeds, so seeds never count as
  independent samples (as MIP benchmarks report them: Achterberg's MIPLIB convention, and
  Lodi and Tramontani below on why seeds are not instances).
- Solver seeds change SCIP's path (its random seeds and the order of constraints and variables),
  not the model; runs with several seeds measure the solver's performance variability
  (A. Lodi and A. Tramontani, "Performance variability in mixed-integer programming", INFORMS
  Tutorials in Operations Research, 2013).
- Time limits count as PAR1: a run that proved nothing counts at its time limit.
- Shifted geometric means, exp(mean(log(x + s))) - s with s = {ts:g} s for time and {ns:g} for nodes,
  as the MIPLIB reports use them (T. Koch et al., "MIPLIB 2010", Mathematical Programming
  Computation 3, 2011; A. Gleixner et al., "MIPLIB 2017", Mathematical Programming Computation 13,
  2021).
- 95 % intervals: percentile bootstrap over the instances, each drawn with all its seeds (as its
  mean over them), {nb} resamples, a fixed random seed.
- Pairs: the runs both configurations made (instance, seed), reduced per instance; ratio of
  shifted geometric means over the instances; Wilcoxon's signed-rank test, two-sided, on the
  instances' paired differences of log(time + 1 s), zero differences dropped (scipy's
  `zero_method="wilcox"`): its sample size is the number of instances. "Faster" means p < {alpha:g}; Holm's adjustment over all pairs of the
  table is given beside it.
- Performance profile (E. D. Dolan and J. J. More, "Benchmarking optimization software with
  performance profiles", Mathematical Programming 91, 2002): for each configuration, the fraction
  of runs it proved within a factor tau of the fastest configuration on that run (times below
  {floor:g} s count as {floor:g} s).
- Anytime: time to the first plan that passes the verifier, time to within 1 % of the run's final
  objective, and the primal integral (T. Berthold, "Measuring the impact of primal heuristics",
  Operations Research Letters 41, 2013), recomputed from each run's incumbent trace against the
  best value any run of the table found for the instance. On instances where some run found a
  verified plan, a run that found none is censored at its time limit (PAR1): first plan at the
  limit, primal gap 1 throughout; the statistics count them. Times are SCIP's clock from the start
  of the solve, presolve included.
- The spread over seeds is a finding of its own, kept out of the means: per instance the slowest
  seed's time over the fastest's (both + 1 s), and the per-instance table and variability figure.
""".format(ts=stats.TIME_SHIFT, ns=stats.NODE_SHIFT, nb=stats.BOOTSTRAP, alpha=stats.ALPHA,
           floor=figures.PROFILE_FLOOR)


def write_report(table: str | Path, out: str | Path, command: str | None = None,
                 per_case: bool = False) -> list[Path]:
    """``out``/report.md and its figures, from the table alone; returns the files written. A
    table of more than figures.PER_CASE_LIMIT cases gets its anytime plots and its per-instance
    table only with ``per_case``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    command = command or f"footstep-ltl report {shlex.quote(str(table))} --out {shlex.quote(str(out))}"
    raw = read(table)
    df = stats.with_configs(raw)
    paths = []
    skip = figures.per_case_skipped(df, per_case)
    for fig in REPORT_FIGURES:
        if not (skip and fig in figures.PER_CASE_FIGURES):
            paths += fig(df, out)
    suite = _one(raw, "suite", "results")
    md = [f"# Benchmark report: {suite}", ""] + setup(raw, str(table), command) + [""]
    md += ["## Statistics over instances", "", statistics(raw)]
    md += time_breakdown(raw)
    md += per_instance(raw, per_case) + ["", "## Figures", ""]
    md += [f"![{p.stem}]({p.name})" for p in paths if p.suffix == ".png"]
    if skip:
        md += ["", f"The per-case anytime plots are left out: the table has {df['case'].nunique()} cases, "
               f"more than {figures.PER_CASE_LIMIT} (`report --per-case` draws them)."]
    md += ["", METHOD]
    report = out / "report.md"
    report.write_text("\n".join(md))
    return paths + [report]
