"""How tight the graph of convex sets is on a table's instances: product-gcs's relaxation
(the ``gcs`` method's bound: every flow in [0, 1], solved by Clarabel on one thread) beside
the optimum and the relaxation bounds the table's rows carry (``relaxation_bound``, each
encoding's own model relaxed). The instances come from the rows' ``scenario_data`` and
formula, so nothing of the table is solved again but the one relaxation per instance.

Gaps are (optimum - bound) / max(1, |optimum|), the tables' convention; the share of the
gap closed is 1 - gcs gap / the best other bound's gap.
"""
from __future__ import annotations

import math

import pandas as pd

from .. import api, gcs, solvers
from ..encodings.footstep import DEFAULT_FORMULATION
from ..errors import EncodingTooLarge, InputError, TranslationTimeout
from ..scenario import from_dict
from ..solvers.base import relative_gap
from ..tolerances import MIP_GAP, RELAXATION_BOUND_RTOL


def instances(df: pd.DataFrame) -> pd.DataFrame:
    """One row per (instance, semantics) of the default formulation's optimal runs: the judged
    optimum (the median over its rows) and each encoding's relaxation bound."""
    need = {"instance_digest", "scenario_data", "formulation", "encoding", "status", "objective_judged",
            "relaxation_bound"}
    missing = sorted(need - set(df.columns))
    if missing:
        raise InputError(f"no column {', '.join(missing)} (a table of bench runs with relaxation rows)")
    d = df[(df.formulation == DEFAULT_FORMULATION) & (df.status == "optimal")].copy()
    if "semantics" not in d.columns:
        d["semantics"] = "ltlf"
    out = []
    for (digest, sem), g in d.groupby(["instance_digest", "semantics"], sort=True):
        row = {"instance_digest": digest, "semantics": sem, "case": g["case"].iloc[0] if "case" in g else "",
               "scenario_data": g["scenario_data"].iloc[0], "optimum": float(g["objective_judged"].median())}
        for enc, ge in g.groupby("encoding"):
            row[f"relaxation_{enc}"] = float(pd.to_numeric(ge["relaxation_bound"], errors="coerce").median())
        out.append(row)
    return pd.DataFrame(out)


def bound(scenario_data, semantics: str, time_limit: float | None = None) -> dict:
    """product-gcs's relaxation on one instance: bound, Clarabel's status, seconds, edges."""
    sc = from_dict(scenario_data)
    try:
        inst = api.build(sc, gcs.ENCODING, DEFAULT_FORMULATION, semantics=semantics)
    except (EncodingTooLarge, TranslationTimeout) as exc:
        return {"gcs_bound": None, "gcs_status": f"not built: {exc}", "gcs_seconds": None, "gcs_edges": None}
    res = solvers.clarabel.solve(inst.model, time_limit=time_limit, relax=True, settings=gcs.RELAXATION_SETTINGS)
    return {"gcs_bound": res.dual_bound, "gcs_status": res.extra.get("clarabel_status", str(res.status)),
            "gcs_seconds": res.solve_seconds, "gcs_edges": inst.facts.get("gcs_edges")}


def each_bound(inst: pd.DataFrame, time_limit: float | None = None):
    """One finished row per instance of :func:`instances`, as it is done (so that an
    interrupted run keeps the rows it finished), with every gap."""
    others = [c for c in inst.columns if c.startswith("relaxation_")]
    for _, r in inst.iterrows():
        row = {k: v for k, v in r.items() if k != "scenario_data"}
        row.update(bound(r["scenario_data"], r["semantics"], time_limit))
        vals = [row[c] for c in others if row.get(c) is not None and not math.isnan(row[c])]
        row["best_other_bound"] = max(vals) if vals else None
        row["gcs_gap"] = relative_gap(row["optimum"], row["gcs_bound"])
        row["best_other_gap"] = relative_gap(row["optimum"], row["best_other_bound"])
        yield row


def gcs_bounds(df: pd.DataFrame, time_limit: float | None = None, progress=None) -> pd.DataFrame:
    """:func:`instances` of the table with product-gcs's bound and every gap."""
    rows = []
    for row in each_bound(instances(df), time_limit):
        rows.append(row)
        if progress:
            progress(1)
    return pd.DataFrame(rows)


def summary(out: pd.DataFrame) -> str:
    """The findings in a few lines (solved bounds only)."""
    ok = out[out.gcs_status == "Solved"]
    lines = [f"{len(out)} instances, {len(ok)} with a bound Clarabel calls solved"]
    bounded = out[pd.to_numeric(out.gcs_bound, errors="coerce").notna()]
    above = bounded[bounded.gcs_gap.astype(float) < -RELAXATION_BOUND_RTOL]  # a bound is never above the optimum
    lines.append(f"bound above the table's optimum (by more than {RELAXATION_BOUND_RTOL:g}, a disagreement) on "
                 f"{len(above)} of the {len(bounded)} bounded" + (f": {', '.join(map(str, above.case))}" if len(above) else ""))
    if len(ok):
        g, o = ok.gcs_gap.astype(float), ok.best_other_gap.astype(float)
        closed = [1 - a / b for a, b in zip(g, o) if b and b > RELAXATION_BOUND_RTOL]
        lines.append(f"gcs gap: median {g.median():.4f}, max {g.max():.4f}; best other relaxation's gap: "
                     f"median {o.median():.4f}, max {o.max():.4f}")
        eq = RELAXATION_BOUND_RTOL
        lines.append(f"gcs bound above the best other on {(g < o - eq).sum()} of {len(ok)}, equal (within {eq:g}) "
                     f"on {((g - o).abs() <= eq).sum()}, below on {(g > o + eq).sum()}; tight (gap <= {MIP_GAP:g}) on "
                     f"{(g <= MIP_GAP).sum()}")
        if closed:
            s = pd.Series(closed)
            lines.append(f"share of the best other gap closed: median {s.median():.3f}, mean {s.mean():.3f} "
                         f"(over the {len(s)} instances whose best other gap is above {RELAXATION_BOUND_RTOL:g})")
    return "\n".join(lines)
