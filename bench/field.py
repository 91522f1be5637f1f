"""The field's claims, tested on a saved table (never re-solves): Logic Network Flow against
the Logic Tree, the region hull against big-M, logarithmic regions against one binary per
region, from a table that ran them side by side on the same instances (the suite
``encoding-field``).

The configurations, named as the table's rows name them (:func:`label`):

* ``LT``: ``direct-tight`` in the default formulation, the Logic Tree in its two-sided form;
* ``LNF``: ``lnf``; ``LNF+LT``: ``lnf-lt``;
* ``big-M``: ``direct`` in the default formulation; ``hull``, ``log``: ``direct`` with the lever.

Per claim:

* **relaxation** (:func:`bounds`): per instance the continuous relaxation's bound of each
  configuration (Clarabel, integrality dropped; +inf when the relaxation is infeasible) and
  SCIP's root bound; a pair's bounds are *equal* within BOUND_RTOL relative (Clarabel's
  accuracy is about 1e-8), else one is *tighter*;
* **gap closed** (:func:`gap_closed`): on instances with a proven optimum z*, the share of
  the baseline's relaxation gap that the other configuration's bound closes,
  (b_new - b_base) / (z* - b_base);
* **size and time** (:func:`sizes`, :func:`tests`): rows, binaries and (for LNF) the network's
  edges per instance; the pairwise time ratio over instances with Wilcoxon's test
  (:func:`footstep_ltl.bench.stats.pairwise`) per base model, Holm's adjustment over the
  planned comparisons of the table.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..encodings.footstep import DEFAULT_FORMULATION
from ..encodings.lnf import MAX_EDGES
from ..tolerances import RELAXATION_BOUND_RTOL as BOUND_RTOL  # two bounds this close (relative) are equal
from . import stats

#: the planned comparisons: (baseline, challenger)
PAIRS = (("LT", "LNF"), ("LT", "LNF+LT"), ("big-M", "hull"), ("big-M", "log"))
CONFIGS = ("big-M", "LT", "LNF", "LNF+LT", "hull", "log")


#: the columns the claims read beyond every results table's own
COLUMNS = ("relaxation_bound", "root_bound", "binaries", "encoding_binaries", "continuous", "constraints",
           "encoding_constraints", "objective", "solve_seconds")


def label(encoding: str, formulation: str) -> str | None:
    """The claim's name of a row's configuration, or None for a row the claims do not use."""
    if formulation == DEFAULT_FORMULATION:
        return {"direct": "big-M", "direct-tight": "LT", "lnf": "LNF", "lnf-lt": "LNF+LT"}.get(encoding)
    if encoding == "direct" and formulation.startswith(DEFAULT_FORMULATION + "+"):
        extra = formulation[len(DEFAULT_FORMULATION) + 1:]
        return extra if extra in ("hull", "log") else None
    return None


def parse(df: pd.DataFrame) -> pd.DataFrame:
    """The rows the claims use, with ``config``, ``model`` (fixed / free heading), family, k
    and variant from the case name (family-kK-VARIANT-HEADING-NN, the families generator)."""
    d = df[df["status"] != "infra_error"].copy()  # a run lost to the machine: --resume ran it again
    d["config"] = [label(e, f) for e, f in zip(d["encoding"], d["formulation"])]
    d = d[d["config"].notna()].copy()
    parts = d["case"].str.extract(r"^(?P<family>.+)-k(?P<k>\d+)-(?P<variant>[a-z]+)-(?P<model>fixed|free)-N\d+$")
    d = pd.concat([d, parts], axis=1)
    d = d[d["family"].notna()].copy()
    d["k"] = d["k"].astype(int)
    if "solver_seed" not in d.columns:
        d["solver_seed"] = 0
    d["solver_seed"] = d["solver_seed"].fillna(0).astype(int)
    return d


def _first_seed(d: pd.DataFrame) -> pd.DataFrame:
    """The rows of the table's first solver seed (bounds and sizes do not depend on the seed)."""
    return d[d["solver_seed"] == d["solver_seed"].min()]


def _bound(v) -> float:
    return math.nan if v is None or (isinstance(v, float) and math.isnan(v)) else float(v)


def bounds(d: pd.DataFrame) -> pd.DataFrame:
    """One row per instance: each configuration's relaxation bound and SCIP root bound
    (seed 0), the proven optimum (or infeasible), family, k, model."""
    d0 = _first_seed(d)
    keys = ["case", "model", "family", "k", "variant"]
    # every instance, also one whose bounds are all missing (a model refused at build)
    every = pd.MultiIndex.from_frame(d0[keys].drop_duplicates())
    rel = d0.pivot_table(index=keys, columns="config", values="relaxation_bound", aggfunc="first").reindex(every)
    root = d0.pivot_table(index=keys, columns="config", values="root_bound", aggfunc="first").reindex(every)
    out = rel.add_prefix("relax_").join(root.add_prefix("root_"))
    proven = d0[d0["status"].isin(["optimal", "infeasible"])]
    opt = proven.groupby(keys).apply(
        lambda g: math.inf if (g["status"] == "infeasible").all() else g.loc[g["status"] == "optimal", "objective"].min(),
        include_groups=False)
    out["optimum"] = opt
    return out.reset_index()


def compare_bounds(b: pd.DataFrame, base: str, new: str, kind: str = "relax") -> pd.Series:
    """Per instance: 'tighter', 'equal' or 'weaker' (``new`` against ``base``), NaN where either is missing."""
    x, y = b[f"{kind}_{base}"].map(_bound), b[f"{kind}_{new}"].map(_bound)

    def one(a, c):
        if math.isnan(a) or math.isnan(c):
            return None
        if a == c or (math.isfinite(a) and math.isfinite(c) and abs(c - a) <= BOUND_RTOL * max(1.0, abs(a))):
            return "equal"
        return "tighter" if c > a else "weaker"
    return pd.Series([one(a, c) for a, c in zip(x, y)], index=b.index)


def bound_verdicts(b: pd.DataFrame) -> pd.DataFrame:
    """Counts of tighter / equal / weaker per model for each planned pair, relaxation and root."""
    rows = []
    for base, new in PAIRS:
        for kind in ("relax", "root"):
            if f"{kind}_{base}" not in b or f"{kind}_{new}" not in b:
                continue
            v = compare_bounds(b, base, new, kind)
            for model, g in v.groupby(b["model"]):
                c = g.value_counts()
                rows.append({"pair": f"{new} vs {base}", "bound": "relaxation" if kind == "relax" else "SCIP root",
                             "model": model, "instances": int(g.notna().sum()),
                             "tighter": int(c.get("tighter", 0)), "equal": int(c.get("equal", 0)),
                             "weaker": int(c.get("weaker", 0))})
    return pd.DataFrame(rows)


def gap_closed(b: pd.DataFrame, base: str, new: str, kind: str = "relax") -> pd.DataFrame:
    """On instances with a finite proven optimum and a finite baseline gap: the share of the
    baseline's gap the new bound closes, per model: instances, median and mean share, the
    largest, and the baseline's median relative gap."""
    rows = []
    for model, g in b.groupby("model"):
        z, lo, hi = g["optimum"].astype(float), g[f"{kind}_{base}"].map(_bound), g[f"{kind}_{new}"].map(_bound)
        ok = np.isfinite(z) & np.isfinite(lo) & np.isfinite(hi) & (z - lo > BOUND_RTOL * np.maximum(1.0, z.abs()))
        share = ((hi - lo) / (z - lo))[ok]
        rel_gap = ((z - lo) / np.maximum(1.0, z.abs()))[ok]
        rows.append({"pair": f"{new} vs {base}", "model": model, "instances": int(ok.sum()),
                     "median_closed": float(share.median()) if ok.any() else math.nan,
                     "mean_closed": float(share.mean()) if ok.any() else math.nan,
                     "max_closed": float(share.max()) if ok.any() else math.nan,
                     "base_median_gap": float(rel_gap.median()) if ok.any() else math.nan})
    return pd.DataFrame(rows)


def sizes(d: pd.DataFrame) -> pd.DataFrame:
    """Per model and configuration, medians over instances: binaries, of them the encoding's
    and the region choice's, continuous variables, rows, and LNF's network edges (max too)."""
    d0 = _first_seed(d)
    out = d0.groupby(["model", "config"]).agg(
        instances=("case", "nunique"), binaries=("binaries", "median"),
        encoding_binaries=("encoding_binaries", "median"), continuous=("continuous", "median"),
        rows=("constraints", "median"), encoding_rows=("encoding_constraints", "median"),
        size_limit=("status", lambda s: int((s == "size_limit").sum())))
    if "network_edges" in d0.columns:
        out["network_edges_median"] = d0.groupby(["model", "config"])["network_edges"].median()
        out["network_edges_max"] = d0.groupby(["model", "config"])["network_edges"].max()
    return out.reset_index()


def growth(d: pd.DataFrame) -> pd.DataFrame:
    """Per family and k (fixed heading, feasible variant): LNF's network edges beside the
    Logic Tree's encoding rows, the ratio, and whether LNF hit its size cap."""
    d0 = _first_seed(d)
    d0 = d0[d0["model"] == "fixed"]
    lnf = d0[d0["config"] == "LNF"].groupby(["family", "k"]).agg(
        edges=("network_edges", "max"), size_limit=("status", lambda s: bool((s == "size_limit").any())))
    lt = d0[d0["config"] == "LT"].groupby(["family", "k"])["encoding_constraints"].max().rename("lt_rows")
    out = lnf.join(lt)
    out["edges_per_lt_row"] = out["edges"] / out["lt_rows"]
    return out.reset_index()


def tests(df: pd.DataFrame, d: pd.DataFrame) -> pd.DataFrame:
    """The planned pairs' time ratios (challenger over baseline's shifted geometric mean: below
    1, the challenger is faster) and Wilcoxon p over instances, per model; Holm over all of them."""
    out = []
    for model in sorted(d["model"].unique()):
        sub = df.loc[d.index[d["model"] == model]].copy()
        sub["encoding"] = d.loc[sub.index, "config"]  # the claims' names as the configurations
        sub["formulation"] = "-"
        rn = stats.runs(sub)
        pw = stats.pairwise(rn)
        for base, new in PAIRS:
            hit = pw[((pw["a"] == base) & (pw["b"] == new)) | ((pw["a"] == new) & (pw["b"] == base))]
            if not len(hit):
                continue
            r = hit.iloc[0]
            ratio = r["ratio"] if r["a"] == base else 1.0 / r["ratio"]
            out.append({"pair": f"{new} vs {base}", "model": model, "instances": int(r["instances"]),
                        "time_ratio": float(ratio), "p": float(r["p"])})
    res = pd.DataFrame(out, columns=["pair", "model", "instances", "time_ratio", "p"])
    res["p_holm"] = stats.holm(res["p"].to_numpy()) if len(res) else []
    return res


def _md(t: pd.DataFrame, fmt: dict | None = None) -> list[str]:
    fmt = fmt or {}
    cols = list(t.columns)
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for _, r in t.iterrows():
        cells = []
        for c in cols:
            v = r[c]
            if c in fmt and isinstance(v, (int, float, np.floating)) and not pd.isna(v):
                cells.append(format(v, fmt[c]))
            else:
                cells.append(str(v))
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def markdown(df: pd.DataFrame, table: str = "", command: str = "") -> str:
    """The claims' tables as Markdown (the study page's section, and ``footstep-ltl field``)."""
    d = parse(df)
    b = bounds(d)
    lines = [f"# The field's claims on {table or 'the table'}", ""]
    if command:
        lines += [f"Made by `{command}` from the saved table; every number below is computed from it.", ""]
    lines += ["## Relaxation bounds, pair by pair", "",
              f"Per instance, the challenger's bound against the baseline's: equal within {BOUND_RTOL:g} relative.", ""]
    lines += _md(bound_verdicts(b)) + [""]
    lines += ["## Share of the baseline's relaxation gap closed", "",
              "On instances with a proven optimum z*: (b_new - b_base) / (z* - b_base).", ""]
    gc = pd.concat([gap_closed(b, base, new) for base, new in PAIRS], ignore_index=True)
    lines += _md(gc, {"median_closed": ".3f", "mean_closed": ".3f", "max_closed": ".3f", "base_median_gap": ".3f"}) + [""]
    lines += ["## Sizes (medians over instances)", ""]
    lines += _md(sizes(d), {"binaries": ".0f", "encoding_binaries": ".0f", "continuous": ".0f", "rows": ".0f",
                           "encoding_rows": ".0f", "network_edges_median": ".0f", "network_edges_max": ".0f"}) + [""]
    lines += ["## LNF's network against the Logic Tree's rows (fixed heading, per family and k)", ""]
    lines += _md(growth(d), {"edges": ".0f", "lt_rows": ".0f", "edges_per_lt_row": ".2f"}) + [""]
    lines += ["## Time: shifted geometric mean ratio (challenger / baseline) and Wilcoxon over instances", "",
              "Below 1 the challenger is faster; Holm's adjustment over the rows of this table.", ""]
    lines += _md(tests(df, d), {"time_ratio": ".3f", "p": ".3g", "p_holm": ".3g"}) + [""]
    return "\n".join(lines)


def figures(df: pd.DataFrame, out) -> list:
    """``field-network`` (LNF's edges and the Logic Tree's rows against k, per family, fixed
    heading, feasible instances), ``field-bounds`` (each challenger's relaxation bound against
    its baseline's, per instance, as a share of the optimum) and ``field-time`` (median solve
    time against k per family and configuration, fixed heading): drawn from the table."""
    from pathlib import Path
    from matplotlib.ticker import MaxNLocator
    from .figstyle import WIDTH, save_figure, plt
    from .study import families_in, panel_grid
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    d = parse(df)
    d0 = _first_seed(d)
    paths = []
    fixed = d0[(d0["model"] == "fixed") & (d0["variant"] == "feasible")]
    fams = families_in(fixed)
    if len(fams) and "network_edges" in fixed.columns:
        fig, axes = panel_grid(len(fams))
        for ax, fam in zip(axes.flat, fams):
            f = fixed[fixed["family"] == fam]
            lnf = f[f["config"] == "LNF"].groupby("k")["network_edges"].max()
            lt = f[f["config"] == "LT"].groupby("k")["encoding_constraints"].max()
            ax.plot(lnf.index, lnf.clip(lower=1).values, "o-", ms=2.5, lw=0.8, label="LNF edges")
            ax.plot(lt.index, lt.clip(lower=1).values, "s--", ms=2.5, lw=0.8, label="LT rows")
            capped = f[(f["config"] == "LNF") & (f["status"] == "size_limit")]
            if len(capped):
                ax.plot(capped["k"], [MAX_EDGES] * len(capped), "x", color="gray", ms=4, label="size cap")
            ax.set_yscale("log")
            ax.set_title(fam)
            ax.set_xlabel("k")
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
            ax.grid(alpha=0.3, which="both")
        handles, labels = axes.flat[0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=6, frameon=False)
        fig.suptitle("LNF's network edges and the Logic Tree's rows against k (fixed heading)", fontsize=7)
        fig.tight_layout(rect=(0, 0.05, 1, 0.97))
        paths += save_figure(fig, out, "field-network", layout=False)
    b = bounds(d)
    pairs = [p for p in PAIRS if f"relax_{p[0]}" in b and f"relax_{p[1]}" in b]
    if pairs:
        fig, axes = plt.subplots(1, len(pairs), figsize=(WIDTH * len(pairs) / 1.6, 2.0), squeeze=False)
        for ax, (base, new) in zip(axes.flat, pairs):
            z = b["optimum"].astype(float)
            ok = np.isfinite(z) & (z > 0)
            for model, mk in (("fixed", "o"), ("free", "^")):
                g = b[ok & (b["model"] == model)]
                ax.plot(g[f"relax_{base}"] / g["optimum"], g[f"relax_{new}"] / g["optimum"], mk, ms=2.5,
                        alpha=0.7, label=f"{model} heading")
            ax.plot([0, 1], [0, 1], color="gray", lw=0.6)
            ax.set_xlabel(f"{base} bound / optimum")
            ax.set_ylabel(f"{new} bound / optimum")
            ax.set_title(f"{new} vs {base}")
            ax.grid(alpha=0.3)
        axes.flat[0].legend(fontsize=5)
        fig.suptitle("Continuous relaxation bounds per instance (above the diagonal: tighter)", fontsize=7)
        fig.tight_layout(rect=(0, 0, 1, 0.93))
        paths += save_figure(fig, out, "field-bounds", layout=False)
    fixed_all = d0[d0["model"] == "fixed"]
    if len(fams):
        fig, axes = panel_grid(len(fams))
        for ax, fam in zip(axes.flat, fams):
            f = fixed_all[fixed_all["family"] == fam]
            for j, conf in enumerate(CONFIGS):
                g = f[f["config"] == conf]
                if len(g):
                    med = g.groupby("k")["solve_seconds"].median()
                    ax.plot(med.index, med.clip(lower=1e-2).values, marker="osv^DP"[j], ms=2.5, lw=0.8,
                            color=f"C{j}", label=conf)
            ax.set_yscale("log")
            ax.set_title(fam)
            ax.set_xlabel("k")
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
            ax.grid(alpha=0.3, which="both")
        axes.flat[0].set_ylabel("median solve s")
        handles, labels = axes.flat[0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="lower center", ncol=6, fontsize=6, frameon=False)
        fig.suptitle("Median solve time against k (fixed heading, feasible and infeasible instances)", fontsize=7)
        fig.tight_layout(rect=(0, 0.05, 1, 0.97))
        paths += save_figure(fig, out, "field-time", layout=False)
    return paths
