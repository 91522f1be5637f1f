"""Figures drawn from a saved results table only (never by solving): column-width PNG and PDF."""
from __future__ import annotations

import os
from pathlib import Path
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..api import ENCODINGS  # noqa: E402
from ..scenario import from_dict  # noqa: E402
from ..solvers import Status  # noqa: E402
from .plot import draw_plan  # noqa: E402
from .table import read, read_checked  # noqa: E402

WIDTH = 3.5  # inches: one IEEE column
#: markers of the encodings, in registry order
MARKERS = ("o", "s", "^", "v", "D", "P", "X", "<", ">", "*")

plt.rcParams.update({"font.size": 7, "axes.labelsize": 7, "legend.fontsize": 6,
                     "xtick.labelsize": 6, "ytick.labelsize": 6, "axes.titlesize": 7})


def _marker(encoding: str) -> str:
    order = list(ENCODINGS)
    return MARKERS[order.index(encoding) % len(MARKERS)] if encoding in order else "."


def _configs(df) -> list[tuple[str, str]]:
    """The series of the figures: (configuration label, its encoding), in a stable order:
    encodings in registry order, then as they appear in the table."""
    enc = df.groupby("config", sort=False)["encoding"].first()
    order = list(ENCODINGS)
    seen = list(enc.index)

    def key(c):
        return order.index(enc[c]) if enc[c] in order else len(order), seen.index(c)
    return [(c, enc[c]) for c in sorted(seen, key=key)]


def with_configs(df):
    """Rows that carry an answer, each labelled by its configuration: the encoding, plus the
    formulation and the solver where the table has several of them."""
    df = df[df["status"].map(lambda s: Status(s).answered)].copy()
    parts = [df["encoding"].astype(str)]
    for col in ("formulation", "solver"):
        if col in df.columns and df[col].nunique() > 1:
            parts.append(df[col].astype(str))
    label = parts[0]
    for p in parts[1:]:
        label = label + " " + p
    df["config"] = label
    return df


def _save(fig, out: Path, name: str) -> list[Path]:
    paths = []
    fig.tight_layout()
    for ext in ("png", "pdf"):
        p = out / f"{name}.{ext}"
        fig.savefig(p, dpi=200)
        paths.append(p)
    plt.close(fig)
    return paths


def _finish(fig, ax, out, name, xlabel, ylabel, logx=False, logy=False):
    if logx:
        ax.set_xscale("log")
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend()
    ax.grid(alpha=0.3, which="both")
    return _save(fig, out, name)


def _series(df):
    """(family, rows) for the cases that form a horizon series: case names up to '-N<h>'
    with at least two horizons; otherwise every case as one family."""
    fam = df["case"].astype(str).str.replace(r"-N\d+$", "", regex=True)
    groups = [(f, d) for f, d in df.groupby(fam, sort=False) if d["horizon"].nunique() >= 2]
    return groups or [("all", df)]


def _versus_horizon(df, out, column, name, ylabel, logy):
    fig, ax = plt.subplots(figsize=(WIDTH, 2.4))
    series = _series(df)
    for j, (fam, d0) in enumerate(series):
        for e, enc in _configs(d0):
            d = d0[d0["config"] == e].groupby("horizon")[column].median()
            label = e if len(series) == 1 else f"{e} ({fam})"
            ax.plot(d.index, d.values, marker=_marker(enc), ms=3, lw=0.8,
                    ls=("-", "--", ":", "-.")[j % 4], label=label)
            if column == "solve_seconds":
                lim = d0[(d0["config"] == e) & (d0["status"] == Status.TIME_LIMIT)]
                if len(lim):
                    ax.plot(lim["horizon"], lim["solve_seconds"], "x", color="gray", ms=4)
    return _finish(fig, ax, out, name, "horizon N (footsteps)", ylabel, logy=logy)


def time_vs_horizon(df, out):
    return _versus_horizon(df, out, "solve_seconds", "time-vs-horizon", "solve time (s, CPU; x: time limit)", True)


def binaries_vs_horizon(df, out):
    return _versus_horizon(df, out, "binaries", "binaries-vs-horizon", "binary variables (total)", False)


def cactus(df, out):
    fig, ax = plt.subplots(figsize=(WIDTH, 2.4))
    proven = df["status"].map(lambda s: Status(s).proven)
    for e, _ in _configs(df):
        t = np.sort(df[(df["config"] == e) & proven]["solve_seconds"].to_numpy())
        if len(t):
            ax.step(t, np.arange(1, len(t) + 1), where="post", lw=0.9, label=e)
    return _finish(fig, ax, out, "cactus", "time limit (s, CPU)", "instances solved", logx=True)


def time_breakdown(df, out):
    cases = list(dict.fromkeys(df["case"]))
    encs = [c for c, _ in _configs(df)]
    fig, axes = plt.subplots(1, len(cases), figsize=(WIDTH * max(1, len(cases)) / 1.6, 2.4), squeeze=False)
    for ax, case in zip(axes[0], cases):
        d = df[df["case"] == case].groupby("config")[["translate_seconds", "build_seconds", "solve_seconds"]].median()
        d = d.reindex([e for e in encs if e in d.index]).fillna(0.0)
        bottom = np.zeros(len(d))
        for col, lab in (("translate_seconds", "translation"), ("build_seconds", "build"), ("solve_seconds", "solve")):
            ax.bar(range(len(d)), d[col], bottom=bottom, label=lab)
            bottom += d[col].to_numpy()
        ax.set_xticks(range(len(d)), d.index, rotation=35, ha="right")
        ax.set_title(case)
        ax.set_ylabel("seconds (CPU)")
    axes[0][0].legend()
    return _save(fig, out, "time-breakdown")


def relaxation_gaps(df, out):
    if "relaxation_gap" not in df.columns:
        return []
    cases = list(dict.fromkeys(df["case"]))
    configs = _configs(df)
    encs = [c for c, _ in configs]
    fig, ax = plt.subplots(figsize=(WIDTH * max(1.0, len(cases) / 2), 3.0))
    width = 0.8 / (2 * len(encs))
    for j, e in enumerate(encs):
        d = df[df["config"] == e].groupby("case")[["relaxation_gap", "root_gap"]].median().reindex(cases)
        x = np.arange(len(cases)) + (2 * j) * width - 0.4 + width / 2
        ax.bar(x, d["relaxation_gap"], width, label=f"{e}: relaxation", color=f"C{j}")
        ax.bar(x + width, d["root_gap"], width, label=f"{e}: root", color=f"C{j}", alpha=0.45)
    ax.set_xticks(range(len(cases)), cases)
    ax.set_ylabel("gap to optimum (relative)")
    ax.legend(ncol=4, loc="upper center", bbox_to_anchor=(0.5, -0.12), fontsize=5, frameon=False)
    ax.grid(alpha=0.3, axis="y")
    paths = _save(fig, out, "relaxation-gaps")
    fig, ax = plt.subplots(figsize=(WIDTH, 2.4))
    for e, enc in configs:
        d = df[(df["config"] == e) & (df["status"] == Status.OPTIMAL)]
        ax.plot(d["relaxation_gap"], d["solve_seconds"], _marker(enc), ms=4, label=e, alpha=0.8)
        ax.plot(d["root_gap"], d["solve_seconds"], _marker(enc), ms=4, mfc="none", alpha=0.6,
                color=ax.lines[-1].get_color())
    ax.set_yscale("log")
    ax.set_xlabel("gap to optimum (filled: relaxation, hollow: root)")
    ax.set_ylabel("solve time (s, CPU)")
    ax.legend()
    ax.grid(alpha=0.3, which="both")
    return paths + _save(fig, out, "time-vs-relaxation-gap")


def plans(df, out):
    paths = []
    have = df[df["footsteps"].notna()] if "footsteps" in df.columns else df.iloc[0:0]
    for case, d in have.groupby("case", sort=False):
        d = d.sort_values("objective")
        r = d.iloc[0]
        sc = from_dict(r["scenario_data"], case)
        feet = r["feet"] if "feet" in r.index and isinstance(r["feet"], list) else None
        fig = draw_plan(sc, r["footsteps"], r["trace"], feet=feet,
                        title=f"{case}: {sc.formula}\n{r['encoding']}, cost {r['objective']:.4f} ({r['status']})")
        paths += _save(fig, out, f"plan-{case}")
    return paths


FIGURES = (time_vs_horizon, binaries_vs_horizon, cactus, time_breakdown, relaxation_gaps, plans)


def default_reference(df) -> dict:
    """Ratios against the paper formulation when the table has several, else against direct."""
    if df["formulation"].nunique() > 1 and "paper" in set(df["formulation"]):
        return {"formulation": "paper"}
    return {"encoding": "direct"}


def draw_all(table: str | Path, out: str | Path, reference: dict | None = None) -> list[Path]:
    """Every figure of a saved table into ``out``, and summary.md; returns the files written."""
    from .summary import markdown

    raw = read_checked(table)
    df = with_configs(raw)
    out = Path(out)
    # drawn into a folder beside the output and moved in at the end: a failure writes nothing
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=out.parent, prefix=".figures-") as tmp:
        stage = Path(tmp)
        for fig in FIGURES:
            fig(df, stage)
        (stage / "summary.md").write_text(f"Summary of `{table}` (medians over repeats)\n\n"
                                          + markdown(raw, reference or default_reference(raw)))
        out.mkdir(parents=True, exist_ok=True)
        paths = []
        for f in sorted(stage.iterdir()):
            os.replace(f, out / f.name)
            paths.append(out / f.name)
    return [p for p in paths if p.name != "summary.md"] + [out / "summary.md"]
