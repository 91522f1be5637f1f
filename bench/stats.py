"""Statistics of a saved results table, the way MIP benchmarks report them (never re-solves).

* A *configuration* is an encoding (with its formulation and solver where the table has
  several); a *run* is one (instance, seed) of it, the median over clock repeats when there
  are several. An *instance* is a case of one content (its instance digest).
* The instance is the statistical unit. Solver seeds change the solver's path, not the
  instance, so a configuration's runs on one instance are first reduced to their shifted
  geometric mean over seeds; every mean, interval and test below is over instances.
* Time limits, PAR1: a run that did not prove its answer (time limit, or an error) counts at
  its time limit; its node count is the nodes explored by then (a lower bound).
* Shifted geometric means (Achterberg's convention as in the MIPLIB reports, T. Koch et al.,
  "MIPLIB 2010", Math. Prog. Comp. 3, 2011; A. Gleixner et al., "MIPLIB 2017", Math. Prog.
  Comp. 13, 2021): exp(mean(log(x + s))) - s, shift s = 1 s for time and 100 for nodes.
* 95 % intervals: percentile bootstrap over the instances (each drawn with all its seeds, as
  its mean over them), 2000 resamples, a fixed seed, so a summary is the same every time.
* Pairs of configurations: their common (instance, seed) runs, reduced per instance; the
  ratio of their shifted geometric means; Wilcoxon's signed-rank test (two-sided) on the
  instances' paired differences of log(time + 1 s). Zero differences (both at the time limit,
  or equal times) are dropped (scipy's ``zero_method="wilcox"``); with no nonzero difference
  there is nothing to test. A difference is called significant at p < 0.05; Holm's adjustment
  over all pairs of the table is shown beside it.
* First plan and primal integral (T. Berthold, "Measuring the impact of primal heuristics",
  Oper. Res. Letters 41, 2013): on instances where some run of the table found a verified
  plan, a run that found none is censored at its (PAR1) time, the limit: its first-plan time is
  the limit and its primal gap is 1 throughout; the number of such runs is shown. Integrals
  are recomputed from each run's incumbent trace against the best value any run of the table
  found for the instance.
* The seed-to-seed spread is reported on its own (:func:`seed_spread`): the ratio of the
  slowest seed's shifted time to the fastest's, per instance.
"""
from __future__ import annotations

import json
import itertools
import math

import numpy as np
import pandas as pd

from .. import anytime
from ..status import Status
from ..tolerances import TIE_EPS

TIME_SHIFT = 1.0
NODE_SHIFT = 100.0
BOOTSTRAP = 2000
BOOTSTRAP_SEED = 20130101
ALPHA = 0.05
#: what identifies a configuration and a run within it
CONFIG = "config"
PAIR_BY = ("case", "solver_seed")


def shifted_geomean(x, shift: float) -> float:
    x = np.asarray(x, dtype=float)
    if not len(x):
        return math.nan
    return float(np.exp(np.mean(np.log(x + shift))) - shift)


def bootstrap_interval(x, shift: float, n: int = BOOTSTRAP, seed: int = BOOTSTRAP_SEED) -> tuple[float, float]:
    """The 95 % percentile bootstrap interval of the shifted geometric mean of ``x``."""
    x = np.asarray(x, dtype=float)
    if len(x) < 2:
        return (math.nan, math.nan)
    rng = np.random.default_rng(seed)
    logs = np.log(x + shift)
    means = logs[rng.integers(0, len(x), size=(n, len(x)))].mean(axis=1)
    lo, hi = np.percentile(means, [2.5, 97.5])
    return float(np.exp(lo) - shift), float(np.exp(hi) - shift)


def with_configs(df: pd.DataFrame) -> pd.DataFrame:
    """Rows that carry an answer, each labelled by its configuration: the encoding, plus the
    formulation, the warm start, the solver, the clock, the backend's defaults and the portfolio where the table has
    several of them."""
    from .columns import current
    df = current(df)
    df = df[df["status"].map(lambda s: Status(s).answered)].copy()
    parts = [df["encoding"].astype(str)]
    for col in ("formulation", "warm_start", "solver", "clock"):
        if col in df.columns and df[col].nunique() > 1:
            parts.append(("warm start " if col == "warm_start" else "")
                         + df[col].astype(str) + (" clock" if col == "clock" else ""))
    settings = settings_label(df)
    if (settings != "").any():
        parts.append(settings)
    if "portfolio" in df.columns and df["portfolio"].nunique(dropna=False) > 1:  # k cores, not one
        parts.append(df["portfolio"].map(lambda v: f"portfolio {int(v)}" if pd.notna(v) else "one seed"))
    label = parts[0]
    for q in parts[1:]:  # a part empty on some rows (settings of one solver only) adds nothing there
        label = label + q.map(lambda s: " " + s if s else "")
    df[CONFIG] = label
    return df


def settings_label(df: pd.DataFrame) -> pd.Series:
    """Per row, what sets its solver's settings apart from the table's other rows: the
    parameters that differ (:func:`setting_labels`), and the revision of the backend's own
    defaults where rows of one solver differ in it ("" or NaN: its first, ``r1``, or a table
    written before the column existed); "" where nothing does."""
    out = setting_labels(df["settings"]) if "settings" in df.columns else pd.Series("", index=df.index)
    if "solver_defaults" in df.columns:
        rev = df["solver_defaults"].map(lambda v: v if isinstance(v, str) and v else "r1")
        solver = df["solver"].astype(str) if "solver" in df.columns else pd.Series("", index=df.index)
        differs = solver.map(rev.groupby(solver).nunique() > 1)
        out = out.where(~differs, (out + " defaults " + rev).str.strip())
    return out


def setting_labels(settings: pd.Series) -> pd.Series:
    """Per row, the solver settings that differ between the rows, as ``name=value`` (the last
    two parts of the parameter's name; "default" where a row leaves one unset); "" where none
    differ."""
    def parsed(s):  # JSON (a table read by table.read is of the current version)
        if isinstance(s, dict):
            return s
        try:
            d = json.loads(s) if isinstance(s, str) and s else {}
        except ValueError:
            d = {}
        return d if isinstance(d, dict) else {}
    ds = [parsed(s) for s in settings]
    names = sorted({k for d in ds for k in d})
    varying = [k for k in names if len({repr(d.get(k)) for d in ds}) > 1]
    return pd.Series([" ".join(f"{'/'.join(k.split('/')[-2:])}={d[k] if k in d else 'default'}" for k in varying)
                      for d in ds], index=settings.index)


def par_time(r) -> float:
    if Status(r["status"]).proven:
        return float(r["solve_seconds"])
    limit = r.get("time_limit")
    return float(limit) if limit is not None and not pd.isna(limit) else float(r["solve_seconds"])


def runs(df: pd.DataFrame) -> pd.DataFrame:
    """One row per (configuration, instance, seed): PAR1 time, nodes, solved, the first-plan
    time and the recomputed primal integral (censored where the run found no plan, ``no_plan``)
    and the anytime times; medians over clock repeats."""
    df = with_configs(df)
    if "solver_seed" not in df.columns:
        df["solver_seed"] = 0
    df["solver_seed"] = df["solver_seed"].fillna(0).astype(int)
    df = _instances_named(df, list(df["instance_digest"]))
    df["time"] = [par_time(r) for r in df.to_dict("records")]
    df["solved"] = df["status"].map(lambda s: Status(s).proven)
    best = _best_known(df)
    df["primal_integral_best"] = [_integral(r, best.get(r["case"])) for r in df.to_dict("records")]
    for col in ("first_plan_seconds", "within_1pct_seconds", "nodes"):
        if col not in df.columns:
            df[col] = math.nan
    planned = _verified(df)
    df["no_plan"] = df["case"].isin(best) & ~planned & (df["status"] != Status.INFEASIBLE)
    df["first_plan"] = df["first_plan_seconds"].where(~df["no_plan"], df["time"])
    df.loc[~df["case"].isin(best), "first_plan"] = math.nan
    keys = [CONFIG, *PAIR_BY]
    agg = {"time": "median", "nodes": "median", "solved": "min", "primal_integral_best": "median",
           "first_plan_seconds": "median", "first_plan": "median", "no_plan": "max",
           "within_1pct_seconds": "median", "encoding": "first"}
    return df.groupby(keys, sort=False).agg(agg).reset_index()


def _instances_named(df: pd.DataFrame, digests: list[str]) -> pd.DataFrame:
    """A case that holds instances of different content (an edited scenario under the same
    name) is one instance per content: its name gets the digest's first digits."""
    df["instance_digest"] = digests
    many = df.groupby("case")["instance_digest"].transform("nunique") > 1
    df.loc[many, "case"] = df.loc[many, "case"] + " [" + df.loc[many, "instance_digest"].str[:8] + "]"
    return df


def _verified(df) -> pd.Series:
    if "plan_ok" not in df.columns:
        return df["status"] == Status.OPTIMAL
    return df["plan_ok"].map(lambda v: v is True or v == 1 or str(v).lower() == "true")


def _best_known(df) -> dict:
    """The best objective any verified plan of the table reached, per instance."""
    ok = df[df["objective"].notna() & _verified(df)]
    return ok.groupby("case")["objective"].min().to_dict()


def _integral(r, best) -> float:
    if best is None or r["status"] == Status.INFEASIBLE:
        return math.nan
    trace = r.get("incumbent_trace")
    if not isinstance(trace, list):
        if Status(r["status"]).has_plan:
            return math.nan  # a backend that reports no incumbents
        trace = []
    return anytime.primal_integral(trace, best, par_time(r))


def instances(rn: pd.DataFrame) -> pd.DataFrame:
    """One row per (configuration, instance): the shifted geometric means over its seeds of
    time, nodes, censored first-plan time and primal integral; seeds, solved, runs without a plan."""
    def sgm(shift):
        return lambda s: shifted_geomean(s.dropna(), shift)
    return rn.groupby([CONFIG, "case"], sort=False).agg(
        seeds=("time", "size"), solved=("solved", "sum"), no_plan=("no_plan", "sum"),
        time=("time", sgm(TIME_SHIFT)), nodes=("nodes", sgm(NODE_SHIFT)),
        first_plan=("first_plan", sgm(TIME_SHIFT)),
        primal_integral_best=("primal_integral_best", sgm(TIME_SHIFT))).reset_index()


def per_configuration(rn: pd.DataFrame) -> pd.DataFrame:
    """Per configuration over its instances (each the mean over its seeds): instances, runs,
    solved runs, shifted geometric means of time and nodes with bootstrap intervals over the
    instances, and of the censored first-plan time and primal integral, with the runs censored."""
    out = []
    for conf, d in instances(rn).groupby(CONFIG, sort=False):
        t, nodes = d["time"].to_numpy(), d["nodes"].dropna().to_numpy()
        pi, fp = d["primal_integral_best"].dropna().to_numpy(), d["first_plan"].dropna().to_numpy()
        out.append({CONFIG: conf, "instances": len(d), "runs": int(d["seeds"].sum()),
                    "solved": int(d["solved"].sum()),
                    "time_sgm": shifted_geomean(t, TIME_SHIFT), "time_ci": bootstrap_interval(t, TIME_SHIFT),
                    "nodes_sgm": shifted_geomean(nodes, NODE_SHIFT),
                    "nodes_ci": bootstrap_interval(nodes, NODE_SHIFT),
                    "first_plan_sgm": shifted_geomean(fp, TIME_SHIFT),
                    "primal_integral_sgm": shifted_geomean(pi, TIME_SHIFT),
                    "no_plan": int(d["no_plan"].sum())})
    return pd.DataFrame(out)


def pairwise(rn: pd.DataFrame) -> pd.DataFrame:
    """Every pair of configurations on their common instances (each the shifted geometric
    mean over the seeds both ran): the ratio of shifted geometric mean times (B over A: above
    1, A is faster), Wilcoxon's p over the instances, Holm's p."""
    from scipy.stats import wilcoxon

    wide = rn.pivot_table(index=list(PAIR_BY), columns=CONFIG, values="time", aggfunc="median")
    confs = list(dict.fromkeys(rn[CONFIG]))
    out = []
    for a, b in itertools.combinations(confs, 2):
        d = wide[[a, b]].dropna()
        logs = np.log(d + TIME_SHIFT).groupby(level="case", sort=False).mean()
        la, lb = logs[a].to_numpy(), logs[b].to_numpy()
        diff = la - lb
        nonzero = int(np.sum(np.abs(diff) > TIE_EPS))
        p = math.nan
        if nonzero:
            p = float(wilcoxon(diff, zero_method="wilcox", alternative="two-sided").pvalue)
        ratio = math.nan
        if len(d):  # sgm of B over sgm of A, each over the instances
            ratio = float((np.exp(lb.mean()) - TIME_SHIFT) / (np.exp(la.mean()) - TIME_SHIFT))
        out.append({"a": a, "b": b, "instances": len(logs), "runs": len(d), "nonzero": nonzero,
                    "ratio": ratio, "p": p})
    res = pd.DataFrame(out, columns=["a", "b", "instances", "runs", "nonzero", "ratio", "p"])
    res["p_holm"] = holm(res["p"].to_numpy()) if len(res) else []
    return res


def seed_spread(rn: pd.DataFrame) -> pd.DataFrame:
    """Per configuration, how far its seeds lie apart on one instance: over the instances run
    with two seeds or more, the median and the largest ratio of the slowest seed's time to the
    fastest's (both shifted by 1 s, the scale of the means), and where the largest is."""
    out = []
    for conf, d in rn.groupby(CONFIG, sort=False):
        g = d.groupby("case", sort=False)["time"].agg(["size", "min", "max"])
        g = g[g["size"] > 1]
        if not len(g):
            continue
        ratio = (g["max"] + TIME_SHIFT) / (g["min"] + TIME_SHIFT)
        widest = ratio.idxmax()
        out.append({CONFIG: conf, "instances": len(g), "seeds": int(g["size"].max()),
                    "median_ratio": float(ratio.median()), "max_ratio": float(ratio.max()),
                    "widest": widest, "widest_min": float(g.loc[widest, "min"]),
                    "widest_max": float(g.loc[widest, "max"])})
    return pd.DataFrame(out)


def holm(p) -> np.ndarray:
    """Holm's step-down adjustment of a family of p-values (NaN left out of the family)."""
    p = np.asarray(p, dtype=float)
    out = np.full(len(p), math.nan)
    idx = [i for i in np.argsort(p) if not math.isnan(p[i])]
    m, running = len(idx), 0.0
    for k, i in enumerate(idx):
        running = max(running, min(1.0, (m - k) * p[i]))
        out[i] = running
    return out


def verdict(r) -> str:
    """The pair's result in words, the faster-looking configuration first (ratio >= 1): who
    is faster and by how much, or no significant difference."""
    if math.isnan(r["p"]):
        return f"no difference to test between {r['a']} and {r['b']} ({r['instances']} instances, all tied)"
    fast, slow, ratio = (r["a"], r["b"], r["ratio"]) if r["ratio"] >= 1 else (r["b"], r["a"], 1 / r["ratio"])
    if r["p"] >= ALPHA:
        return f"no significant difference between {fast} and {slow} (ratio {ratio:.2f}, p = {r['p']:.2g})"
    return f"{fast} is faster than {slow} (ratio {ratio:.2f}, p = {r['p']:.2g})"
