"""The encoding study's figures and findings, from a saved table of the ``families`` generator
(its case names are ``FAMILY-kK-VARIANT-HEADING-NN``); nothing here solves.

* :func:`growth_figures`: per measure (added binaries, added rows, automaton states,
  translation, build and solve time, relaxation gap) one figure with a panel per family, a
  line per encoding against k, the fixed-heading model solid and the full (free-heading)
  model dashed; log scale where the measure grows.
* :func:`fastest_figure`: for each (family, k), which encoding was fastest and by what ratio
  over the runner-up.
* :func:`findings`: per family and model, the pairwise comparisons over the family's
  instances (:func:`footstep_ltl.bench.stats.pairwise`: ratio of shifted geometric means and
  Wilcoxon's signed-rank test over instances) and the sizes that explain them.

Times compared here are a run's total (translation + build + solve, :func:`with_total_time`):
the product encodings pay for Spot's translation, which the solve time alone hides.
"""
from __future__ import annotations

import math
import re

import matplotlib.pyplot as plt
from matplotlib.ticker import FormatStrFormatter, MaxNLocator, NullFormatter
import numpy as np
import pandas as pd

from ..status import Status
from . import stats
from .figstyle import WIDTH, clock_label, table_encodings, encoding_marker, save_figure
from .table import translation_charge

#: the case names of the ``families`` generator
CASE = re.compile(r"^(?P<family>.+)-k(?P<k>\d+)-(?P<variant>feasible|infeasible)-(?P<heading>fixed|free)-N(?P<N>\d+)$")
#: the measures drawn against k: column, axis label, log scale
MEASURES = (
    ("encoding_binaries", "binaries added by the encoding", True),
    ("encoding_constraints", "rows added by the encoding", True),
    ("automaton_states", "automaton states (minimal DFA)", True),
    ("translate_seconds", "translation time (s)", True),
    ("build_seconds", "build time (s)", True),
    ("solve_seconds", "solve time (s, {clock}; x: time limit)", True),
    ("relaxation_gap", "relaxation gap to the optimum", False),
)
HEADING_STYLE = {"fixed": "-", "free": "--"}
#: drawn at this floor on log axes (an automaton-free encoding's 0 s translation, 0 binaries)
FLOOR = {"encoding_binaries": 0.5, "encoding_constraints": 0.5, "translate_seconds": 1e-3,
         "build_seconds": 1e-3, "solve_seconds": 1e-2, "automaton_states": 0.5}


def parse(df: pd.DataFrame) -> pd.DataFrame | None:
    """The rows of ``df`` with family, k, variant, heading columns from their case names;
    None when no case is a ``families`` instance."""
    parts = df["case"].astype(str).str.extract(CASE)
    if parts["family"].isna().all():
        return None
    out = df[parts["family"].notna()].copy()
    parts = parts[parts["family"].notna()]
    for col in ("family", "variant", "heading"):
        out[col] = parts[col]
    out["k"] = parts["k"].astype(int)
    return out


def automaton_encodings() -> list[str]:
    """The encodings built on Spot's automaton (their class's variable group ``automaton``),
    every one registered whatever was imported before (the registry imports its providers)."""
    from ..encodings.base import ENCODINGS
    return [n for n, cls in ENCODINGS.items() if cls.group == "automaton"]


def product_translation(d: pd.DataFrame) -> pd.Series:
    """Per case, the time of Spot's translation of its formula (:func:`translation_charge`), the
    largest over the automaton encodings' rows."""
    prod = d[d["encoding"].isin(automaton_encodings())]
    return translation_charge(prod).groupby(prod["case"]).max()


def with_total_time(d: pd.DataFrame) -> pd.DataFrame:
    """``d`` with ``solve_seconds`` replaced by the run's total time, translation + build +
    solve (what a user waits for), the statistics' time from here on. An automaton encoding's
    row gets its case's translation (:func:`product_translation`), cached or not; any other
    row that translated (``auto``'s probe) its own, charged as :func:`translation_charge` says."""
    d = d.copy()
    prod = d["encoding"].isin(automaton_encodings())
    t = translation_charge(d).fillna(0.0).where(~prod, d["case"].map(product_translation(d)).fillna(0.0))
    d["solve_seconds"] = pd.to_numeric(d["solve_seconds"], errors="coerce").fillna(0.0) \
        + pd.to_numeric(d["build_seconds"], errors="coerce").fillna(0.0) + t
    return d


def families_in(d: pd.DataFrame) -> list[str]:
    from .families import FAMILIES
    seen = list(dict.fromkeys(d["family"]))
    return [f for f in FAMILIES if f in seen] + [f for f in seen if f not in FAMILIES]


def panel_grid(n: int):
    cols = min(4, n)
    rows = -(-n // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(WIDTH * cols / 1.5, 1.9 * rows), squeeze=False)
    for ax in axes.flat[n:]:
        ax.axis("off")
    return fig, axes


def growth_figures(df: pd.DataFrame, out) -> list:
    """One figure per measure of :data:`MEASURES`: a panel per family, medians over seeds of
    the feasible instances against k, a line per encoding, per heading model."""
    d = parse(df)
    if d is None:
        return []
    d = d[d["variant"] == "feasible"]
    fams, order = families_in(d), table_encodings(d)
    paths = []
    for col, label, log in MEASURES:
        if col not in d.columns or d[col].isna().all():
            continue
        fig, axes = panel_grid(len(fams))
        for ax, fam in zip(axes.flat, fams):
            f = d[d["family"] == fam]
            for j, enc in enumerate(order):
                for head, ls in HEADING_STYLE.items():
                    g = f[(f["encoding"] == enc) & (f["heading"] == head)]
                    if not len(g):
                        continue
                    med = g.groupby("k")[col].median()
                    y = med.clip(lower=FLOOR.get(col, 0)) if log else med
                    ax.plot(med.index, y.values, ls=ls, marker=encoding_marker(enc, order), ms=2.5, lw=0.8,
                            color=f"C{j}", label=f"{enc} ({head})")
                    if col == "solve_seconds":
                        lim = g[g["status"] == Status.TIME_LIMIT]
                        if len(lim):
                            ax.plot(lim["k"], lim["solve_seconds"], "x", color="gray", ms=3)
            ax.set_title(fam)
            ax.set_xlabel("k")
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
            if log:
                ax.set_yscale("log")
            ax.grid(alpha=0.3, which="both")
        label = label.format(clock=clock_label(d))
        axes.flat[0].set_ylabel(label)
        handles, labels = axes.flat[0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=5, frameon=False,
                   bbox_to_anchor=(0.5, 0.0))
        fig.suptitle(f"{label} against k (solid: fixed heading, dashed: full model)", fontsize=7)
        fig.tight_layout(rect=(0, 0.06, 1, 0.97))
        paths += save_figure(fig, out, f"study-{col.replace('_', '-')}", layout=False)
    return paths


def fastest(df: pd.DataFrame) -> pd.DataFrame:
    """Per (heading, family, k): each encoding's shifted geometric mean PAR1 time over the
    instances of that k that every encoding ran (feasible and infeasible, each the mean over
    its seeds), the fastest encoding and its ratio to the runner-up."""
    d = parse(df)
    if d is None:
        return pd.DataFrame()
    rn = stats.runs(with_total_time(d))
    inst = stats.instances(rn)
    meta = d.drop_duplicates("case").set_index("case")[["family", "k", "heading", "variant"]]
    inst = inst.join(meta, on="case")
    rows = []
    for (head, fam, k), g in inst.groupby(["heading", "family", "k"], sort=False):
        # over the instances every encoding ran (where Spot's translation exceeds the limit,
        # the product encodings ran the feasible instance only)
        common = set.intersection(*(set(c) for _, c in g.groupby(stats.CONFIG)["case"]))
        g = g[g["case"].isin(common)]
        t = g.groupby(stats.CONFIG)["time"].apply(lambda s: stats.shifted_geomean(s, stats.TIME_SHIFT))
        solved = g.groupby(stats.CONFIG)["solved"].sum()
        t = t.sort_values()
        best, second = t.index[0], (t.index[1] if len(t) > 1 else None)
        ratio = ((t.iloc[1] + stats.TIME_SHIFT) / (t.iloc[0] + stats.TIME_SHIFT)) if second else math.nan
        rows.append({"heading": head, "family": fam, "k": int(k), "fastest": best,
                     "runner_up": second, "ratio": float(ratio),
                     "instances": int(g["case"].nunique()),
                     **{f"time[{c}]": float(v) for c, v in t.items()},
                     **{f"solved[{c}]": int(v) for c, v in solved.items()}})
    return pd.DataFrame(rows)


def fastest_figure(df: pd.DataFrame, out) -> list:
    """Per model, a (family x k) grid coloured by the fastest encoding, with the ratio of the
    runner-up's shifted time to the fastest's (both + 1 s) written in each cell."""
    tab = fastest(df)
    if not len(tab):
        return []
    d = parse(df)
    order = table_encodings(d)
    fams = families_in(d)
    heads = [h for h in HEADING_STYLE if h in set(tab["heading"])]
    ks = sorted(tab["k"].unique())
    fig, axes = plt.subplots(1, len(heads), figsize=(WIDTH * len(heads) * 0.9, 0.5 + 0.22 * len(fams)),
                             squeeze=False)
    for ax, head in zip(axes.flat, heads):
        t = tab[tab["heading"] == head]
        grid = np.full((len(fams), len(ks)), np.nan)
        for r in t.itertuples():
            i, j = fams.index(r.family), ks.index(r.k)
            grid[i, j] = order.index(r.fastest) if r.fastest in order else np.nan
            ax.text(j, i, f"{r.ratio:.1f}" if math.isfinite(r.ratio) else "", ha="center", va="center", fontsize=4.5)
        cmap = plt.get_cmap("tab10", 10)
        ax.imshow(grid, cmap=cmap, vmin=-0.5, vmax=9.5, aspect="auto", alpha=0.55)
        ax.set_xticks(range(len(ks)), ks)
        ax.set_yticks(range(len(fams)), fams, fontsize=5)
        ax.set_xlabel("k")
        ax.set_title(f"{head} heading: fastest (runner-up / fastest)")
    handles = [plt.Rectangle((0, 0), 1, 1, color=plt.get_cmap("tab10")(i), alpha=0.55) for i in range(len(order))]
    fig.legend(handles, order, loc="lower center", ncol=len(order), fontsize=5, frameon=False)
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    return save_figure(fig, out, "study-fastest", layout=False)


def findings(df: pd.DataFrame) -> pd.DataFrame:
    """Per (heading, family): every pair of encodings over the family's instances (all k,
    both variants), with the ratio, Wilcoxon's p and Holm's p within the family's pairs."""
    d = parse(df)
    if d is None:
        return pd.DataFrame()
    out = []
    for (head, fam), g in with_total_time(d).groupby(["heading", "family"], sort=False):
        pw = stats.pairwise(stats.runs(g))
        pw.insert(0, "family", fam)
        pw.insert(0, "heading", head)
        out.append(pw)
    return pd.concat(out, ignore_index=True) if out else pd.DataFrame()


#: the study's question, stated before the run: the strongest direct encoding against the
#: strongest product encoding (the two without added binaries)
HEADLINE = ("direct-tight", "product-relaxed")


def headline(df: pd.DataFrame, pair=HEADLINE, fnd: pd.DataFrame | None = None,
             fast: pd.DataFrame | None = None) -> pd.DataFrame:
    """Per model and family, ``pair`` = (a, b) over the family's instances: the ratio of b's
    shifted geometric mean time over a's (above 1: a is faster), Wilcoxon's p, Holm's p over the
    model's families (one test per family: the family of tests the Findings draw on), the
    faster one where Holm's p < 0.05, and the k at which each was the fastest of all encodings.
    ``fnd`` and ``fast``: :func:`findings` and :func:`fastest` of ``df`` when the caller has them."""
    fnd = findings(df) if fnd is None else fnd
    if not len(fnd):
        return pd.DataFrame()
    a, b = pair
    fast = fastest(df) if fast is None else fast
    rows = []
    for (head, fam), f in fnd.groupby(["heading", "family"], sort=False):
        hit = f[((f["a"] == a) & (f["b"] == b)) | ((f["a"] == b) & (f["b"] == a))]
        if not len(hit):
            continue
        r = hit.iloc[0]
        ratio = r["ratio"] if r["a"] == a else 1.0 / r["ratio"]
        wins = fast[(fast["heading"] == head) & (fast["family"] == fam)]
        rows.append({"heading": head, "family": fam, "instances": int(r["instances"]),
                     "ratio": float(ratio), "p": float(r["p"]),
                     **{f"fastest_k[{e}]": ",".join(str(k) for k in wins.loc[wins["fastest"] == e, "k"])
                        for e in pair}})
    if not rows:  # the table did not run both of the pair
        return pd.DataFrame()
    out = pd.DataFrame(rows)
    out["p_holm"] = np.nan
    for head, g in out.groupby("heading"):
        out.loc[g.index, "p_holm"] = stats.holm(g["p"].to_numpy())
    out["faster"] = [(a if r.ratio > 1 else b) if r.p_holm < 0.05 else "neither"
                     for r in out.itertuples()]
    return out


def seed_noise(df: pd.DataFrame) -> pd.DataFrame:
    """Per instance run by every encoding with the same two or more seeds: the fastest encoding
    on the mean over its seeds (shifted geometric mean), its lead (the runner-up's time over
    its own, both + 1 s) and its seeds' spread (its slowest seed's time over its fastest, both
    + 1 s). A lead below the spread is one that the encoding's own seeds exceed: which encoding
    is fastest on that instance is within SCIP's run-to-run variability."""
    d = parse(df)
    if d is None:
        return pd.DataFrame()
    rn = stats.runs(with_total_time(d))
    meta = d.drop_duplicates("case").set_index("case")[["family", "k", "heading", "variant"]]
    rows = []
    for case, g in rn.groupby("case", sort=False):
        seeds = g.groupby(stats.CONFIG)["solver_seed"].apply(frozenset)
        if len(seeds) < 2 or len(set(seeds)) > 1 or len(seeds.iloc[0]) < 2:
            continue
        mean = g.groupby(stats.CONFIG)["time"].apply(lambda x: stats.shifted_geomean(x, stats.TIME_SHIFT))
        mean = mean.sort_values()
        best = g[g[stats.CONFIG] == mean.index[0]]["time"] + stats.TIME_SHIFT
        rows.append({"case": case, **meta.loc[case].to_dict(), "seeds": len(seeds.iloc[0]),
                     "fastest": mean.index[0], "runner_up": mean.index[1],
                     "lead": float((mean.iloc[1] + stats.TIME_SHIFT) / (mean.iloc[0] + stats.TIME_SHIFT)),
                     "spread": float(best.max() / best.min())})
    return pd.DataFrame(rows)


def noise_figure(df: pd.DataFrame, out) -> list:
    """Per model, one point per instance (:func:`seed_noise`): the fastest encoding's lead
    against its own seeds' spread, log-log, with the diagonal; below it the lead is within
    the seeds' variability."""
    tab = seed_noise(df)
    if not len(tab):
        return []
    heads = [h for h in HEADING_STYLE if h in set(tab["heading"])]
    fig, axes = plt.subplots(1, len(heads), figsize=(WIDTH * 0.8 * len(heads), WIDTH * 0.8), squeeze=False)
    order = table_encodings(parse(df))
    for ax, head in zip(axes.flat, heads):
        t = tab[tab["heading"] == head]
        for enc, g in t.groupby("fastest", sort=False):
            j = order.index(enc) if enc in order else 9
            ax.plot(g["spread"], g["lead"], encoding_marker(enc, order), ms=2.5, ls="none", color=f"C{j}", label=enc,
                    alpha=0.7)
        hi = max(t["spread"].max(), t["lead"].max()) * 1.1
        ax.plot([1, hi], [1, hi], color="0.4", lw=0.6)
        ticks = [v for v in (1, 1.25, 1.5, 2, 3, 4, 6, 8, 12, 16, 32, 64) if v <= hi]
        for axis, scale in ((ax.xaxis, ax.set_xscale), (ax.yaxis, ax.set_yscale)):
            scale("log")
            axis.set_ticks(ticks)
            axis.set_major_formatter(FormatStrFormatter("%g"))
            axis.set_minor_formatter(NullFormatter())
        ax.set_xlim(0.98, hi)
        ax.set_ylim(0.98, hi)
        ax.set_xlabel("spread: its slowest seed / fastest seed")
        ax.set_ylabel("lead: runner-up / fastest encoding")
        ax.set_title(f"{head} heading: lead < spread on {int((t['lead'] < t['spread']).sum())} of {len(t)}"
                     " instances", fontsize=6)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=4.5)
    return save_figure(fig, out, "study-noise")


STUDY_FIGURES = (growth_figures, fastest_figure, noise_figure)


def sizes(df: pd.DataFrame) -> pd.DataFrame:
    """Per (family, k): the formula's size (Spot's length, distinct subformulas) and the
    minimal DFA's states, from the table's rows (the largest over the family's instances)."""
    d = parse(df)
    cols = [c for c in ("formula_length", "formula_subformulas", "automaton_states") if c in d.columns]
    return d.groupby(["family", "k"], sort=False)[cols].max().reset_index()


def _pivot_md(tab: pd.DataFrame, fams, ks, fmt) -> list[str]:
    lines = ["| family | " + " | ".join(f"k = {k}" for k in ks) + " |",
             "|---|" + "---|" * len(ks)]
    for fam in fams:
        cells = []
        for k in ks:
            r = tab[(tab["family"] == fam) & (tab["k"] == k)]
            cells.append(fmt(r.iloc[0]) if len(r) else "")
        lines.append(f"| {fam} | " + " | ".join(cells) + " |")
    return lines


def markdown(df: pd.DataFrame) -> str:
    """The study in tables: sizes against k, the fastest encoding per (family, k) and model,
    and per family and model the pairwise comparisons over its instances."""
    d = parse(df)
    if d is None:
        return "No instance of the families generator in the table.\n"
    fams, ks = families_in(d), sorted(d["k"].unique())
    out = ["## Sizes", "", "Distinct subformulas / minimal DFA states (blank: Spot's translation did "
           "not finish within the time limit).", ""]
    sz = sizes(df)
    out += _pivot_md(sz, fams, ks, lambda r: f"{int(r['formula_subformulas'])} / "
                     + ("" if pd.isna(r.get("automaton_states")) else f"{int(r['automaton_states'])}"))
    tab = fastest(df)
    for head in [h for h in HEADING_STYLE if h in set(tab["heading"])]:
        t = tab[tab["heading"] == head]
        out += ["", f"## Fastest encoding, {head} heading", "",
                "The encoding with the least shifted geometric mean PAR1 total time (translation + build + "
                "solve) over the "
                "(family, k)'s instances (each the mean over its seeds), and the runner-up's time "
                "over it (both + 1 s).", ""]
        out += _pivot_md(t, fams, ks, lambda r: f"{r['fastest']} {r['ratio']:.2f}")
    fnd = findings(df)
    hl = headline(df, fnd=fnd, fast=tab)
    a, b = HEADLINE
    out += [] if not len(hl) else ["", f"## {a} against {b}", "",
            f"Per family, over its instances (all k, both variants; each the mean over its seeds): "
            f"{b}'s shifted geometric mean time over {a}'s (above 1: {a} is faster), Wilcoxon's "
            f"signed-rank p, Holm's p over the model's families, the faster where Holm's p < 0.05, "
            f"and the k at which each was the fastest of all encodings.", "",
            f"| model | family | instances | ratio | p | Holm p | faster | {a} fastest at k | "
            f"{b} fastest at k |", "|---|---|---|---|---|---|---|---|---|"]
    for r in hl.to_dict("records"):
        out.append(f"| {r['heading']} | {r['family']} | {r['instances']} | {r['ratio']:.2f} | "
                   f"{r['p']:.2g} | {r['p_holm']:.2g} | {r['faster']} | {r[f'fastest_k[{a}]']} | "
                   f"{r[f'fastest_k[{b}]']} |")
    out += ["", "## Pairs per family", "",
            "Over the family's instances (all k, both variants; each the mean over its seeds): ratio "
            "of shifted geometric mean times (b over a: above 1, a is faster), Wilcoxon's signed-rank "
            "p, Holm's p within the table's pairs of that model.", "",
            "| model | family | a | b | instances | ratio | p | Holm p |", "|---|---|---|---|---|---|---|---|"]
    for head in [h for h in HEADING_STYLE if h in set(fnd["heading"])]:
        f = fnd[fnd["heading"] == head].copy()
        f["p_holm"] = stats.holm(f["p"].to_numpy())
        for r in f.itertuples():
            out.append(f"| {head} | {r.family} | {r.a} | {r.b} | {r.instances} | {r.ratio:.2f} | "
                       f"{r.p:.2g} | {r.p_holm:.2g} |")
    noise = seed_noise(df)
    if len(noise):
        out += ["", "## Encodings against seeds", "",
                "Per instance run by every encoding with the same seeds: the fastest encoding's lead (the "
                "runner-up's time over its own, means over the seeds, both + 1 s) and the spread of the "
                "fastest encoding's own seeds (slowest over fastest, both + 1 s). Where the lead is below "
                "the spread, which encoding wins the instance is within SCIP's run-to-run variability.", "",
                "| model | instances | seeds | median lead | median spread | lead < spread |",
                "|---|---|---|---|---|---|"]
        for head, g in noise.groupby("heading", sort=False):
            out.append(f"| {head} | {len(g)} | {g['seeds'].max()} | {g['lead'].median():.2f} | "
                       f"{g['spread'].median():.2f} | {int((g['lead'] < g['spread']).sum())} |")
    return "\n".join(out) + "\n"
