"""Figures drawn from a saved results table only (never by solving): column-width PNG and PDF."""
from __future__ import annotations

import os
from pathlib import Path
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from ..status import Status  # noqa: E402
from . import stats  # noqa: E402
from .stats import with_configs  # noqa: E402
from .table import read, read_checked, translation_charge  # noqa: E402
from .figstyle import MARKERS, WIDTH, clock_label, table_encodings, encoding_marker, save_figure  # noqa: E402,F401

def _configs(df, order: list[str] | None = None) -> list[tuple[str, str]]:
    """The series of the figures: (configuration label, its encoding), in a stable order:
    encodings in table order, then configurations as they appear."""
    enc = df.groupby("config", sort=False)["encoding"].first()
    order = order or table_encodings(df)
    seen = list(enc.index)

    def key(c):
        return order.index(enc[c]) if enc[c] in order else len(order), seen.index(c)
    return [(c, enc[c]) for c in sorted(seen, key=key)]


def _finish(fig, ax, out, name, xlabel, ylabel, logx=False, logy=False):
    if logx:
        ax.set_xscale("log")
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend()
    ax.grid(alpha=0.3, which="both")
    return save_figure(fig, out, name)


def _series(df):
    """(family, rows) for the cases that form a horizon series: case names up to '-N<h>'
    with at least two horizons; otherwise every case as one family."""
    fam = df["case"].astype(str).str.replace(r"-N\d+$", "", regex=True)
    groups = [(f, d) for f, d in df.groupby(fam, sort=False) if d["horizon"].nunique() >= 2]
    return groups or [("all", df)]


def _versus_horizon(df, out, column, name, ylabel, logy):
    fig, ax = plt.subplots(figsize=(WIDTH, 2.4))
    series = _series(df)
    order = table_encodings(df)
    for j, (fam, d0) in enumerate(series):
        for e, enc in _configs(d0, order):
            d = d0[d0["config"] == e].groupby("horizon")[column].median()
            label = e if len(series) == 1 else f"{e} ({fam})"
            ax.plot(d.index, d.values, marker=encoding_marker(enc, order), ms=3, lw=0.8,
                    ls=("-", "--", ":", "-.")[j % 4], label=label)
            if column == "solve_seconds":
                lim = d0[(d0["config"] == e) & (d0["status"] == Status.TIME_LIMIT)]
                if len(lim):
                    ax.plot(lim["horizon"], lim["solve_seconds"], "x", color="gray", ms=4)
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    if column == "binaries":
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    return _finish(fig, ax, out, name, "horizon N (footsteps)", ylabel, logy=logy)


def time_vs_horizon(df, out):
    return _versus_horizon(df, out, "solve_seconds", "time-vs-horizon", f"solve time (s, {clock_label(df)}; x: time limit)", True)


def binaries_vs_horizon(df, out):
    return _versus_horizon(df, out, "binaries", "binaries-vs-horizon", "binary variables (total)", False)


def cactus(df, out):
    fig, ax = plt.subplots(figsize=(WIDTH, 2.4))
    proven = df["status"].map(lambda s: Status(s).proven)
    for e, _ in _configs(df):
        t = np.sort(df[(df["config"] == e) & proven]["solve_seconds"].to_numpy())
        if len(t):
            ax.step(t, np.arange(1, len(t) + 1), where="post", lw=0.9, label=e)
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    return _finish(fig, ax, out, "cactus", f"time limit (s, {clock_label(df)})", "runs solved", logx=True)


#: the clock's resolution: times below it count as it in the performance profile's ratios
PROFILE_FLOOR = 0.01


def performance_profile(df, out):
    """Dolan and More's performance profile over the runs (instance x seed): for each
    configuration the fraction of runs it proved within a factor tau of the fastest
    configuration on that run; a run it did not prove never counts."""
    rn = stats.runs(df)
    wide = rn.pivot_table(index=list(stats.PAIR_BY), columns="config", values="time", aggfunc="median")
    solved = rn.pivot_table(index=list(stats.PAIR_BY), columns="config", values="solved", aggfunc="min")
    t = wide.clip(lower=PROFILE_FLOOR).where(solved.astype(bool))
    ratio = t.div(t.min(axis=1), axis=0)
    fig, ax = plt.subplots(figsize=(WIDTH, 2.4))
    finite = ratio.stack().dropna()
    top = max(2.0, float(finite.max()) * 1.2) if len(finite) else 2.0
    for e, enc in _configs(df):
        if e not in ratio.columns:
            continue
        r = np.sort(ratio[e].dropna().to_numpy())
        xs = np.concatenate([[1.0], r, [top]])
        ys = np.concatenate([[0.0], np.arange(1, len(r) + 1), [len(r)]]) / len(ratio)
        ax.step(xs, ys, where="post", lw=0.9, label=e, marker=encoding_marker(enc, table_encodings(df)), ms=2, markevery=[-1])
    ax.set_xscale("log", base=2)
    ax.set_ylim(0, 1.02)
    return _finish(fig, ax, out, "performance-profile", "tau: time within a factor of the fastest",
                   f"fraction of {len(ratio)} runs proved")


def variability(df, out):
    """Per instance, the spread over seeds: each seed's time and nodes as a point, per encoding
    side by side (x: time limit reached)."""
    cases = list(dict.fromkeys(df["case"]))
    configs = _configs(df)
    many = len(cases) > PER_CASE_LIMIT  # then no tick per instance, and a figure of bounded width
    fig, axes = plt.subplots(2, 1, figsize=(WIDTH * min(max(1.0, len(cases) / 5), 8.0), 4.0), sharex=True)
    where = {c: i for i, c in enumerate(cases)}
    width = 0.8 / max(1, len(configs))
    for j, (e, enc) in enumerate(configs):
        d = df[df["config"] == e]
        x = np.array([where[c] for c in d["case"]]) - 0.4 + (j + 0.5) * width
        lim = ~d["status"].map(lambda s: Status(s).proven).to_numpy()
        for ax, col in zip(axes, ("solve_seconds", "nodes")):
            y = d[col].to_numpy(dtype=float)
            ax.plot(x[~lim], y[~lim], encoding_marker(enc, table_encodings(df)), ms=2.5, ls="none", color=f"C{j}",
                    label=e if col == "solve_seconds" else None, alpha=0.8)
            ax.plot(x[lim], y[lim], "x", ms=3, color=f"C{j}")
    for ax, lab in zip(axes, (f"solve time (s, {clock_label(df)})", "nodes")):
        ax.set_yscale("log")
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3, which="both", axis="y")
    if many:
        axes[1].set_xlabel(f"the {len(cases)} instances, in the table's order")
    else:
        axes[1].set_xticks(range(len(cases)), cases, rotation=35, ha="right")
    axes[0].legend(ncol=2, fontsize=5)
    axes[0].set_title("one point per seed (x: stopped at the time limit)")
    return save_figure(fig, out, "variability")


def _steps(trace, end):
    """A trace as a step function up to ``end``: (times, values)."""
    ts = [float(t) for t, _ in trace] + [end]
    vs = [float(v) for _, v in trace]
    return ts, vs + vs[-1:]


def anytime_plots(df, out):
    """Per case, the incumbent (solid) and the dual bound (dashed) over time, one colour per
    encoding, from the stored traces of seed 0 (the first clock repeat)."""
    if "incumbent_trace" not in df.columns:
        return []
    paths = []
    seed0 = df[df.get("solver_seed", pd.Series(0, index=df.index)).fillna(0).astype(int) == 0]
    seed0 = seed0[seed0["repeat"] == seed0["repeat"].min()] if len(seed0) else seed0
    for case, d in seed0.groupby("case", sort=False):
        if not any(isinstance(tr, list) and tr for tr in d["incumbent_trace"]):
            continue
        fig, ax = plt.subplots(figsize=(WIDTH, 2.4))
        positive = True
        for j, (e, _) in enumerate(_configs(d)):
            r = d[d["config"] == e].iloc[0]
            for col, ls in (("incumbent_trace", "-"), ("dual_trace", "--")):
                tr = r.get(col)
                if isinstance(tr, list) and tr:
                    ts, vs = _steps(tr, float(r["solve_seconds"]))
                    positive &= min(vs) > 0
                    ax.step(ts, vs, where="post", ls=ls, lw=0.9, color=f"C{j}",
                            label=e if col == "incumbent_trace" else None)
        ax.set_title(f"{case}: incumbent (solid) and dual bound (dashed), seed 0")
        paths += _finish(fig, ax, out, f"anytime-{case}", f"time (s, {clock_label(df)})", "objective", logy=positive)
    return paths


def time_breakdown(df, out):
    cases = list(dict.fromkeys(df["case"]))
    encs = [c for c, _ in _configs(df)]
    cols = min(len(cases), 6)  # wrapped into rows of six panels
    rows = -(-len(cases) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(WIDTH * cols / 1.6, 2.4 * rows), squeeze=False)
    for ax in axes.flat[len(cases):]:
        ax.axis("off")
    df = df.assign(translate_seconds=translation_charge(df))  # a cached translation at its cost
    for ax, case in zip(axes.flat, cases):
        d = df[df["case"] == case].groupby("config")[["translate_seconds", "build_seconds", "solve_seconds"]].median()
        d = d.reindex([e for e in encs if e in d.index]).fillna(0.0)
        bottom = np.zeros(len(d))
        for col, lab in (("translate_seconds", "translation"), ("build_seconds", "build"), ("solve_seconds", "solve")):
            ax.bar(range(len(d)), d[col], bottom=bottom, label=lab)
            bottom += d[col].to_numpy()
        ax.set_xticks(range(len(d)), d.index, rotation=35, ha="right")
        ax.set_title(case)
        ax.set_ylabel(f"seconds ({clock_label(df)})")
    axes.flat[0].legend()
    return save_figure(fig, out, "time-breakdown")


def times_per_case(df, out):
    """Tables of missions: every case's solve time per encoding on one chart, a row per case
    (time limits hollow at the limit, answers below 0.01 s drawn at 0.01 s)."""
    if "mission" not in df.columns or not df["mission"].map(lambda m: isinstance(m, str)).any():
        return []
    cases = list(dict.fromkeys(df["case"]))
    fig, ax = plt.subplots(figsize=(WIDTH * 1.3, 0.6 + 0.13 * len(cases)))
    for j, (e, enc) in enumerate(_configs(df)):
        d = df[df["config"] == e].groupby("case")[["solve_seconds"]].median().reindex(cases)
        lim = set(df[(df["config"] == e) & (df["status"] == Status.TIME_LIMIT)]["case"])
        y = np.arange(len(cases)) + (j - 1.5) * 0.12
        t = d["solve_seconds"].clip(lower=0.01).to_numpy()
        full = np.array([c not in lim for c in cases])
        ax.plot(t[full], y[full], encoding_marker(enc, table_encodings(df)), ms=3, ls="none", label=e, color=f"C{j}")
        ax.plot(t[~full], y[~full], encoding_marker(enc, table_encodings(df)), ms=3, ls="none", mfc="none", color=f"C{j}")
    ax.set_yticks(range(len(cases)), cases, fontsize=5)
    ax.invert_yaxis()
    ax.set_xscale("log")
    ax.set_xlabel(f"solve time (s, {clock_label(df)}; hollow: time limit; under 0.01 s drawn at 0.01 s)")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.6 / (0.6 + 0.13 * len(cases)) - 0.02), ncol=4, frameon=False)
    ax.grid(alpha=0.3, which="both", axis="x")
    return save_figure(fig, out, "times-per-case")


def relaxation_gaps(df, out):
    if "relaxation_gap" not in df.columns:
        return []
    cases = list(dict.fromkeys(df["case"]))
    configs = _configs(df)
    encs = [c for c, _ in configs]
    fig, ax = plt.subplots(figsize=(min(WIDTH * max(1.0, len(cases) / 2), 4 * WIDTH), 3.0))
    width = 0.8 / (2 * len(encs))
    for j, e in enumerate(encs):
        d = df[df["config"] == e].groupby("case")[["relaxation_gap", "root_gap"]].median().reindex(cases)
        x = np.arange(len(cases)) + (2 * j) * width - 0.4 + width / 2
        ax.bar(x, d["relaxation_gap"], width, label=f"{e}: relaxation", color=f"C{j}")
        ax.bar(x + width, d["root_gap"], width, label=f"{e}: root", color=f"C{j}", alpha=0.45)
    ax.set_xticks(range(len(cases)), cases, **({"rotation": 60, "ha": "right"} if len(cases) > 6 else {}))
    ax.set_ylabel("gap to optimum (relative)")
    ax.legend(ncol=4, loc="upper center", bbox_to_anchor=(0.5, -0.12), fontsize=5, frameon=False)
    ax.grid(alpha=0.3, axis="y")
    paths = save_figure(fig, out, "relaxation-gaps")
    fig, ax = plt.subplots(figsize=(WIDTH, 2.4))
    order = table_encodings(df)
    for e, enc in configs:
        d = df[(df["config"] == e) & (df["status"] == Status.OPTIMAL)]
        ax.plot(d["relaxation_gap"], d["solve_seconds"], encoding_marker(enc, order), ms=4, label=e, alpha=0.8)
        ax.plot(d["root_gap"], d["solve_seconds"], encoding_marker(enc, order), ms=4, mfc="none", alpha=0.6,
                color=ax.lines[-1].get_color())
    ax.set_yscale("log")
    ax.set_xlabel("gap to optimum (filled: relaxation, hollow: root)")
    ax.set_ylabel(f"solve time (s, {clock_label(df)})")
    ax.legend()
    ax.grid(alpha=0.3, which="both")
    return paths + save_figure(fig, out, "time-vs-relaxation-gap")


def plans(df, out):
    from ..scenario import from_dict  # Spot parses the formula: the report draws no plans
    from .plot import draw_plan
    paths = []
    have = df[df["footsteps"].notna()] if "footsteps" in df.columns else df.iloc[0:0]
    for case, d in have.groupby("case", sort=False):
        d = d.sort_values("objective")
        r = d.iloc[0]
        sc = from_dict(r["scenario_data"], case)
        feet = r["feet"] if "feet" in r.index and isinstance(r["feet"], list) else None
        fig = draw_plan(sc, r["footsteps"], r["trace"], feet=feet,
                        title=f"{case}: {sc.mission_label or sc.formula}\n{r['encoding']}, cost {r['objective']:.4f} ({r['status']})")
        paths += save_figure(fig, out, f"plan-{case}")
    return paths


FIGURES = (time_vs_horizon, binaries_vs_horizon, cactus, time_breakdown, relaxation_gaps, times_per_case, plans,
           performance_profile, variability, anytime_plots)


#: the figures of :data:`FIGURES` that summarise a whole table (not one per case)
STUDY_TABLE_FIGURES = (cactus, performance_profile, variability)
#: the figures of :data:`FIGURES` drawn per case (a figure, a panel or a bar group each)
PER_CASE_FIGURES = (time_breakdown, relaxation_gaps, times_per_case, plans, anytime_plots)
#: a table of more cases than this gets its per-case figures only on request (``per_case``):
#: the grid campaign's 1,000 formulas would be 1,000 plans and anytime plots
PER_CASE_LIMIT = 40


def per_case_skipped(df, per_case: bool) -> bool:
    """Whether the per-case figures are left out: more than PER_CASE_LIMIT cases, not asked for."""
    return not per_case and df["case"].nunique() > PER_CASE_LIMIT


def default_reference(df) -> dict:
    """Ratios against the paper formulation when the table has several, else against direct."""
    if df["formulation"].nunique() > 1 and "paper" in set(df["formulation"]):
        return {"formulation": "paper"}
    return {"encoding": "direct"}


def draw_all(table: str | Path, out: str | Path, reference: dict | None = None,
             per_case: bool = False) -> list[Path]:
    """Every figure of a saved table into ``out``, and summary.md; returns the files written.
    A table of more than PER_CASE_LIMIT cases gets its per-case figures only with ``per_case``."""
    from .summary import markdown, patterns_markdown, statistics

    raw = read_checked(table)
    df = with_configs(raw)
    out = Path(out)
    # drawn into a folder beside the output and moved in at the end: a failure writes nothing
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=out.parent, prefix=".figures-") as tmp:
        stage = Path(tmp)
        from . import study
        is_study = study.parse(df) is not None
        # a study table has hundreds of cases: its figures are per family, not per case
        skip = per_case_skipped(df, per_case)
        for fig in (STUDY_TABLE_FIGURES + study.STUDY_FIGURES) if is_study else FIGURES:
            if not (skip and fig in PER_CASE_FIGURES):
                fig(df, stage)
        if is_study:
            (stage / "study.md").write_text(f"The encoding study, from `{table}`\n\n" + study.markdown(raw))
        (stage / "summary.md").write_text(f"Summary of `{table}` (medians over repeats and seeds)\n\n"
                                          + markdown(raw, reference or default_reference(raw))
                                          + "\n## Statistics\n\n" + statistics(raw))
        if "mission" in raw.columns and raw["mission"].map(lambda m: isinstance(m, str)).any():
            (stage / "patterns.md").write_text(f"Per pattern, from `{table}`\n\n" + patterns_markdown(raw))
        out.mkdir(parents=True, exist_ok=True)
        paths = []
        for f in sorted(stage.iterdir()):
            os.replace(f, out / f.name)
            paths.append(out / f.name)
    md = [p for p in paths if p.suffix == ".md"]
    return [p for p in paths if p.suffix != ".md"] + md
