"""The ``auto`` encoding's rule, fitted and measured as algorithm selectors are.

From a saved table (the encoding study's), per instance (a case) and encoding (every encoding
the table ran, ``auto`` aside: :func:`candidates`): the total time
of a run (translation + build + solve; PAR1: a run that proved nothing counts at its time
limit), its shifted geometric mean over the solver seeds (shift 1 s, as in
:mod:`footstep_ltl.bench.stats`), and the instance's features known before solving (the
formula's distinct subformulas, the minimal DFA's states and Spot's translation time, from
the product rows).

* the single best encoding (SBS): the one encoding with the least shifted geometric mean over
  the instances;
* the virtual best (VBS): on every instance, the fastest encoding's time;
* a rule (:func:`footstep_ltl.automata.selector.choose` with its parameters): on every instance
  the chosen encoding's time, plus the probe's translation when the rule translated and chose
  an automaton-free encoding; it closes ``(SBS - rule) / (SBS - VBS)`` of the gap.

:func:`fit` searches the rule's parameters on a grid and returns the best;
``footstep-ltl auto-fit TABLE`` prints it, with SBS, VBS and the gap closed, and what a
rule fitted on the table is worth elsewhere: on families it was not fitted on
(:func:`held_out_families`) and on a solver seed it was not fitted on (:func:`reproducible`).
"""
from __future__ import annotations

import itertools
import math

import numpy as np
import pandas as pd

from ..errors import InputError

from ..automata.selector import PROBE_SECONDS, TREE_FALLBACK, TREE_FEATURES, TREES, choose, tree_features
from .stats import TIME_SHIFT, par_time, shifted_geomean
from .study import CASE, automaton_encodings, product_translation, with_total_time

#: the encoding study's four encodings (a table's own are :func:`candidates`; the registry's
#: are ``footstep_ltl.encodings.base.ENCODINGS``)
STUDY_ENCODINGS = ("direct", "direct-tight", "product", "product-relaxed")
#: the grid of :func:`fit` (a choice the table did not run is skipped)
GRID = {"probe_seconds": (0.0, 0.5, 1.0, 2.0, 5.0),
        "feature": ("states", "transitions"),
        "per_subformula": (0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 5.0, 8.0, 12.0, 20.0, math.inf),
        "automaton_choice": ("product", "product-relaxed"),
        "fallback": ("direct", "direct-tight", "direct-tight-binary")}


def _registered(names) -> tuple[str, ...]:
    """The registered encodings among ``names``, ``auto`` (which repeats one of them) aside, in
    the registry's order."""
    from ..encodings.base import ENCODINGS
    names = set(names)
    return tuple(e for e in ENCODINGS if e in names and e != "auto")


def candidates(df: pd.DataFrame) -> tuple[str, ...]:
    """The encodings a table ran, ``auto`` aside, in the registry's order."""
    return _registered(df["encoding"])


def _encs(m: pd.DataFrame) -> list[str]:
    """The encodings among :func:`matrix`'s columns."""
    return list(_registered(m.columns))


def _single_and_virtual(m: pd.DataFrame, encs) -> tuple[dict, str, float]:
    """Over ``m``'s instances: each encoding's shifted geometric mean, the single best
    encoding (SBS) and the virtual best's time (VBS, the fastest encoding per instance)."""
    sgm = {e: shifted_geomean(m[e], TIME_SHIFT) for e in encs}
    return sgm, min(sgm, key=sgm.get), shifted_geomean(m[list(encs)].min(axis=1), TIME_SHIFT)


def _runs_on(m: pd.DataFrame, params: dict) -> bool:
    """Whether every encoding the rule with ``params`` can choose is among ``m``'s columns."""
    return params["fallback"] in m.columns and (params["probe_seconds"] <= 0
                                                or params["automaton_choice"] in m.columns)


def one_formulation(df: pd.DataFrame, where: str = "table") -> pd.DataFrame:
    """Each encoding's rows in one footstep formulation: the default one where an encoding ran
    in several (a study that adds levers, such as ``encoding-field``'s ``direct+hull``, would
    otherwise pool two models under one encoding); several others and no default: InputError."""
    from ..encodings.footstep import DEFAULT_FORMULATION
    if "formulation" not in df.columns:
        return df
    keep = pd.Series(True, index=df.index)
    for enc, g in df.groupby("encoding"):
        forms = set(g["formulation"])
        if len(forms) < 2:
            continue
        if DEFAULT_FORMULATION not in forms:
            raise InputError(f"{where}: encoding {enc} ran in several formulations ({', '.join(sorted(forms))}) "
                             f"and none is the default {DEFAULT_FORMULATION}")
        keep &= ~((df["encoding"] == enc) & (df["formulation"] != DEFAULT_FORMULATION))
    return df[keep]


def joined(tables: list[tuple[str, pd.DataFrame]]) -> tuple[pd.DataFrame, list[dict]]:
    """Several tables of the same instances as one (``auto-fit A B``): each encoding's rows
    from the first table that ran it, in one formulation (:func:`one_formulation`), on the
    (instance, solver seed) pairs every encoding ran; an instance is the same only when its
    ``instance_digest`` is (a case name of another scenario: InputError). Beside it the drift of
    every encoding that two tables ran: its shifted geometric mean total time on their common
    runs, later table over first, which says how far times of different runs compare."""
    frames = []
    for name, df in tables:
        d = one_formulation(df[df["encoding"].isin(_registered(df["encoding"]))], name).copy()
        seeds = d["solver_seed"] if "solver_seed" in d.columns else pd.Series(0, index=d.index)
        d["solver_seed"] = pd.to_numeric(seeds, errors="coerce").fillna(0).astype(int)
        frames.append((name, d))
    timed = {name: totals(d, _registered(d["encoding"])).set_index(["encoding", "case", "solver_seed"])["total"]
             for name, d in frames}
    first: dict[str, str] = {}
    parts, drift = [], []
    digests: dict[str, tuple[str, str]] = {}
    cases: set = set()
    for name, d in frames:
        if cases and not cases & set(d["case"]):
            raise InputError(f"{name}: no instance in common with {frames[0][0]} (tables of other instances "
                             "cannot be joined)")
        cases |= set(d["case"])
        if "instance_digest" in d.columns:
            for case, dig in d.drop_duplicates("case").set_index("case")["instance_digest"].items():
                seen = digests.setdefault(case, (dig, name))
                if seen[0] != dig:
                    raise InputError(f"{name}: case {case} is another instance than in {seen[1]} "
                                     "(its instance_digest differs)")
        for enc, g in d.groupby("encoding", sort=False):
            if enc not in first:
                first[enc] = name
                parts.append(g)
                continue
            a, b = timed[first[enc]].xs(enc), timed[name].xs(enc)
            common = a.index.intersection(b.index)
            if len(common):
                drift.append({"encoding": enc, "first": first[enc], "later": name, "runs": len(common),
                              "ratio": shifted_geomean(b[common], TIME_SHIFT) / shifted_geomean(a[common], TIME_SHIFT)})
    d = pd.concat(parts, ignore_index=True)
    ran = d.groupby(["case", "solver_seed"])["encoding"].nunique()
    full = ran[ran == d["encoding"].nunique()].index
    d = d.set_index(["case", "solver_seed"]).loc[lambda x: x.index.isin(full)].reset_index()
    return d, drift


def render_drift(drift: list[dict]) -> str:
    """:func:`joined`'s drift, one line per encoding that two tables ran."""
    return "\n".join(f"[drift] {r['encoding']}: {r['later']} / {r['first']} = {r['ratio']:.3f} "
                     f"(shifted geometric mean total time over {r['runs']} common runs)" for r in drift)


def totals(df: pd.DataFrame, encodings=STUDY_ENCODINGS) -> pd.DataFrame:
    """The rows of ``encodings``, read as numbers (a table read as text, by read_checked, or
    as numbers), ``solve_seconds`` made the total time (:func:`with_total_time`) and ``total``
    its PAR1 value."""
    d = df[df["encoding"].isin(encodings)].copy()
    if "automaton_transitions" not in d.columns:
        d["automaton_transitions"] = math.nan
    for col in ("formula_subformulas", "automaton_states", "automaton_transitions", "translate_seconds", "build_seconds",
                "solve_seconds", "time_limit"):
        d[col] = pd.to_numeric(d[col], errors="coerce")
    if "solver_seed" not in d.columns:
        d["solver_seed"] = 0
    d = with_total_time(d)
    d["total"] = [par_time(r) for r in d.to_dict("records")]
    return d


def matrix(df: pd.DataFrame, encodings=STUDY_ENCODINGS) -> pd.DataFrame:
    """One row per instance: each encoding's total time (shifted geometric mean over seeds),
    ``formula_subformulas``, ``automaton_states`` (NaN when Spot's translation did not finish)
    and ``translate`` (its time, or the time limit); only instances every encoding ran."""
    d = totals(df, encodings)
    trans = product_translation(d)
    wide = d.groupby(["case", "encoding"])["total"].apply(lambda s: shifted_geomean(s, TIME_SHIFT)).unstack()
    wide = wide.dropna(subset=[e for e in encodings if e in wide.columns])
    feats = d.groupby("case").agg(formula_subformulas=("formula_subformulas", "max"),
                                  automaton_states=("automaton_states", "max"),
                                  automaton_transitions=("automaton_transitions", "max"))
    limits = d.groupby("case")["time_limit"].max()
    out = wide.join(feats)
    out["heading"] = headings(d).reindex(out.index)
    out["translate"] = trans.reindex(out.index)
    # a translation that did not finish: no automaton, the product rows at their limit
    unfinished = out["automaton_states"].isna()
    out.loc[unfinished, "translate"] = limits.reindex(out.index)[unfinished]
    return out


def headings(d: pd.DataFrame) -> pd.Series:
    """Per case, the base model: the rows' ``heading``, else the one the ``families``
    generator's case name states, else "free" (every scenario's default)."""
    col = d["heading"] if "heading" in d.columns else pd.Series(index=d.index, dtype=object)
    named = d["case"].str.extract(CASE)["heading"]
    return col.fillna(named).fillna("free").groupby(d["case"]).first()


def _translated_within(m: pd.DataFrame, seconds: float) -> pd.Series:
    """Per instance of :func:`matrix`, whether Spot's translation finished within ``seconds``."""
    return m["automaton_states"].notna() & (pd.to_numeric(m["translate"], errors="coerce") <= seconds)


def rule_times(m: pd.DataFrame, **params) -> tuple[pd.Series, pd.Series]:
    """(time, choice) per instance of the rule with ``params`` (those of ``choose``): the rule
    of :func:`footstep_ltl.automata.selector.choose`, evaluated on all instances at once (the
    grid search evaluates it some ten thousand times; :func:`rule_choices` is the row-by-row
    reference, and a test holds the two equal)."""
    p = {"probe_seconds": PROBE_SECONDS, **params}
    probe = float(p["probe_seconds"])
    trans = pd.to_numeric(m["translate"], errors="coerce")
    finished = _translated_within(m, probe) & (probe > 0)
    size = pd.to_numeric(m["automaton_" + p.get("feature", "states")], errors="coerce")
    small = finished & (size <= p.get("per_subformula", 1.0) * m["formula_subformulas"])
    auto_choice, fallback = p.get("automaton_choice", "product-relaxed"), p.get("fallback", "direct-tight")
    choice = pd.Series(fallback, index=m.index).where(~small, auto_choice)
    t = m[fallback].astype(float)
    if small.any():  # (a table without the automaton choice's rows never has a small automaton)
        t = t.where(~small, m[auto_choice].astype(float))
    if fallback not in set(automaton_encodings()):  # the probe's translation, spent for nothing
        t = t + trans.clip(upper=probe).fillna(0.0).where(~small, 0.0)
    return t, choice


def rule_choices(m: pd.DataFrame, **params) -> pd.Series:
    """Per instance, what :func:`footstep_ltl.automata.selector.choose` picks, row by row."""
    probe = params.get("probe_seconds", PROBE_SECONDS)
    out = {}
    for case, r in m.iterrows():
        states = r["automaton_states"]
        finished = not pd.isna(states) and float(r["translate"]) <= probe
        aut = {"states": int(states), "transitions": int(r["automaton_transitions"])} if finished else None
        out[case] = choose(int(r["formula_subformulas"]), aut, **params)[0]
    return pd.Series(out).reindex(m.index)


def measure(m: pd.DataFrame, **params) -> dict:
    """SBS, VBS and the rule's shifted geometric means over the instances, the gap it closes."""
    sgm, sbs, vbs = _single_and_virtual(m, _encs(m))
    t, choice = rule_times(m, **params)
    rule = shifted_geomean(t, TIME_SHIFT)
    gap = sgm[sbs] - vbs
    return {"instances": len(m), "sgm": sgm, "sbs": sbs, "sbs_time": sgm[sbs], "vbs_time": vbs,
            "rule_time": rule, "closed": (sgm[sbs] - rule) / gap if gap > 0 else math.nan,
            "rule_over_sbs": rule / sgm[sbs], "choices": choice.value_counts().to_dict(), "params": params}


def fit_by_model(m: pd.DataFrame, grid: dict = GRID) -> dict:
    """The rule fitted for each base model (``heading``) on its instances: {"rules": {heading:
    params}, "fits": {heading: fit}, and the measure of the combined rule over all of ``m``}."""
    fits = {h: fit(g, grid) for h, g in m.groupby("heading", sort=True)}
    times = pd.concat([rule_times(m[m["heading"] == h], **f["params"])[0] for h, f in fits.items()])
    res = measure(m, **next(iter(fits.values()))["params"])  # SBS and VBS over every instance
    rule = shifted_geomean(times, TIME_SHIFT)
    gap = res["sbs_time"] - res["vbs_time"]
    res.update(rule_time=rule, closed=(res["sbs_time"] - rule) / gap if gap > 0 else math.nan,
               rule_over_sbs=rule / res["sbs_time"], params={h: f["params"] for h, f in fits.items()},
               choices={h: f["choices"] for h, f in fits.items()})
    return {"rules": res["params"], "fits": fits, **res}


def reproducible(df: pd.DataFrame, encodings=STUDY_ENCODINGS) -> dict | None:
    """How much of the SBS-VBS gap is the instances' and how much the seeds' noise: on the
    instances run with several seeds, the encoding fastest on the other seeds, timed on the
    held-out one (every seed held out once), against the single best and the held-out seed's
    own virtual best; None without two seeds. A selector can close at most about this share."""
    d = totals(df, encodings)
    w = d.pivot_table(index=["case", "solver_seed"], columns="encoding", values="total", aggfunc="mean")
    w = w.dropna(subset=[e for e in encodings if e in w.columns])
    seeds = sorted(w.index.get_level_values(1).unique())
    if len(seeds) < 2:
        return None
    logs = {"sbs": [], "vbs": [], "oracle": []}
    lw = (w + TIME_SHIFT).apply(lambda c: c.map(math.log))
    for s in seeds:
        test = lw.xs(s, level=1)
        train = lw[lw.index.get_level_values(1) != s].groupby(level=0).mean()
        cases = test.index.intersection(train.index)
        if not len(cases):
            continue
        test, train = test.loc[cases], train.loc[cases]
        sbs = train.mean().idxmin()  # the single best on the other seeds
        pick = train.idxmin(axis=1)
        logs["sbs"] += list(test[sbs])
        logs["vbs"] += list(test.min(axis=1))
        logs["oracle"] += [test.at[c, pick[c]] for c in cases]
    t = {k: math.exp(sum(v) / len(v)) - TIME_SHIFT for k, v in logs.items() if v}
    if len(t) < 3:
        return None
    gap = t["sbs"] - t["vbs"]
    return {"runs": len(logs["sbs"]), "sbs_time": t["sbs"], "vbs_time": t["vbs"], "oracle_time": t["oracle"],
            "closed": (t["sbs"] - t["oracle"]) / gap if gap > 0 else math.nan, **_seeds_as_encodings(lw)}


def _seeds_as_encodings(lw: pd.DataFrame) -> dict:
    """The control for the virtual best's noise: the single best encoding alone, on the
    instances run with every seed, one seed against the best of its seeds per instance (a
    virtual best over seeds of one encoding, a gap no choice of encoding can close), and the
    encodings' virtual best per seed on the same runs. ``lw`` holds log(time + shift) per
    (case, seed) and encoding."""
    n = lw.groupby(level=0).size()
    full = lw[lw.index.get_level_values(0).isin(n[n == n.max()].index)]
    sbs = full.mean().idxmin()
    back = lambda logs: math.exp(float(np.mean(logs))) - TIME_SHIFT  # noqa: E731
    return {"seed_encoding": sbs, "seeds": int(n.max()), "seed_instances": full.index.get_level_values(0).nunique(),
            "one_seed_time": back(full[sbs]), "best_seed_time": back(full[sbs].groupby(level=0).min()),
            "seed_vbs_time": back(full.min(axis=1))}


def measured_auto(df: pd.DataFrame) -> dict | None:
    """``auto`` as it ran in the table, beside the four encodings on the same instances: its
    shifted geometric mean total time (translation, probe included), the single best
    encoding's, the virtual best's, and auto's over the single best; None without auto rows."""
    if "auto" not in set(df["encoding"]):
        return None
    encs = candidates(df)
    m = matrix(df, encs + ("auto",))
    if not len(m) or not encs:
        return None
    sgm, sbs, vbs = _single_and_virtual(m, encs)
    auto = shifted_geomean(m["auto"], TIME_SHIFT)
    chose = df[df["encoding"] == "auto"]["auto_choice"].value_counts().to_dict() if "auto_choice" in df else {}
    return {"instances": len(m), "sbs": sbs, "sbs_time": sgm[sbs], "auto_time": auto,
            "vbs_time": vbs, "auto_over_sbs": auto / sgm[sbs], "choices": chose}


def fit(m: pd.DataFrame, grid: dict = GRID) -> dict:
    """The parameters of the grid with the least shifted geometric mean over ``m``'s instances
    (ties: the first in grid order), measured (:func:`measure`)."""
    best, best_time = None, math.inf
    keys = list(grid)
    for values in itertools.product(*(grid[k] for k in keys)):
        params = dict(zip(keys, values))
        if not _runs_on(m, {"probe_seconds": PROBE_SECONDS, **params}):
            continue
        t = shifted_geomean(rule_times(m, **params)[0], TIME_SHIFT)
        if t < best_time:
            best, best_time = params, t
    return measure(m, **best)


def held_out_families(m: pd.DataFrame, grid: dict = GRID) -> dict | None:
    """The rule as a user meets it, on formulas it was not fitted on: for each family (read from
    the case names), the rule fitted per base model on the other families' instances and timed
    on this family's; beside it the single best encoding chosen the same way, and the single
    and virtual best over all of ``m``. None when the cases name fewer than two families."""
    fam = m.index.to_series().str.extract(CASE)["family"]
    if fam.isna().any() or fam.nunique() < 2:
        return None
    rule, single = [], []
    for f in fam.unique():
        for h, test in m[fam == f].groupby("heading"):
            train = m[(fam != f) & (m["heading"] == h)]
            res = fit(train, grid)
            rule.append(rule_times(test, **res["params"])[0])
            single.append(test[res["sbs"]])
    sgm, sbs, vbs = _single_and_virtual(m, _encs(m))
    t_rule = shifted_geomean(pd.concat(rule), TIME_SHIFT)
    gap = sgm[sbs] - vbs
    return {"instances": len(m), "families": fam.nunique(), "sbs": sbs, "sbs_time": sgm[sbs], "vbs_time": vbs,
            "rule_time": t_rule, "held_out_sbs_time": shifted_geomean(pd.concat(single), TIME_SHIFT),
            "closed": (sgm[sbs] - t_rule) / gap if gap > 0 else math.nan}


def render_models(res: dict, rep: dict | None = None, held: dict | None = None) -> str:
    """:func:`fit_by_model`'s result: each model's fit, the combined rule, (with ``held``,
    :func:`held_out_families`' result) the rule on families it was not fitted on, and (with
    ``rep``, :func:`reproducible`'s result) the share of the gap a per-instance oracle
    reproduces on a held-out seed."""
    out = []
    for h, f in res["fits"].items():
        out += [f"[{h} heading]", render(f)]
    out += ["[both models, each its own rule]",
            f"SBS {res['sbs']} {res['sbs_time']:.3f}, VBS {res['vbs_time']:.3f}, rule {res['rule_time']:.3f}: "
            f"{_closes(res['closed'])} ({res['rule_over_sbs']:.3f} x SBS)",
            f"RULES = {res['rules']}"]
    if res.get("auto"):
        a = res["auto"]
        out.append(f"[auto as run, {a['instances']} instances] auto {a['auto_time']:.3f}, SBS {a['sbs']} "
                   f"{a['sbs_time']:.3f}, VBS {a['vbs_time']:.3f}: auto = {a['auto_over_sbs']:.3f} x SBS; "
                   f"chose {a['choices']}")
    if held:
        out.append(f"[families held out, {held['families']} families] rule fitted without the family "
                   f"{held['rule_time']:.3f} (single best chosen without it {held['held_out_sbs_time']:.3f}), "
                   f"SBS {held['sbs']} {held['sbs_time']:.3f}, VBS {held['vbs_time']:.3f}: "
                   f"{_closes(held['closed'])}")
    if rep:
        out.append(f"[seeds held out, {rep['runs']} runs] SBS {rep['sbs_time']:.3f}, VBS {rep['vbs_time']:.3f}, "
                   f"per-instance oracle from the other seeds {rep['oracle_time']:.3f}: "
                   f"{_closes(rep['closed'])}")
        out.append(f"[seeds as encodings, {rep['seed_instances']} instances x {rep['seeds']} seeds] "
                   f"{rep['seed_encoding']} alone {rep['one_seed_time']:.3f} per seed, the best of its "
                   f"{rep['seeds']} seeds per instance {rep['best_seed_time']:.3f}; the best encoding per seed "
                   f"{rep['seed_vbs_time']:.3f}: the seeds' own gap "
                   f"{_gaps(rep['one_seed_time'] - rep['best_seed_time'], rep['one_seed_time'] - rep['seed_vbs_time'])}")
    return "\n".join(out)


def _gaps(seeds: float, encodings: float) -> str:
    """The seeds' gap beside the encodings', in seconds and (when the encodings have one) as
    a multiple of it."""
    ratio = f" ({seeds / encodings:.2f} x the encodings')" if encodings > 0 else ""
    return f"{seeds:.3f} s, the encodings' {encodings:.3f} s{ratio}"


def _closes(share: float) -> str:
    """The share of the SBS-VBS gap closed, in words; NaN when there is no gap (one encoding,
    or the single best fastest on every instance)."""
    return "no gap between SBS and VBS" if math.isnan(share) else f"closes {share:.2f} of the gap"


def render(res: dict) -> str:
    """:func:`measure`'s result in three lines."""
    return "\n".join([
        f"{res['instances']} instances; shifted geometric mean total time (s): "
        + ", ".join(f"{e} {v:.3f}" for e, v in res["sgm"].items()),
        f"SBS {res['sbs']} {res['sbs_time']:.3f}, VBS {res['vbs_time']:.3f}, rule {res['rule_time']:.3f}: "
        f"{_closes(res['closed'])} ({res['rule_over_sbs']:.3f} x SBS)",
        f"parameters {res['params']}; choices {res['choices']}"])


# --- trees over the formula's syntax (auto's rule class) --------------------------------

def syntax_features(df: pd.DataFrame, m: pd.DataFrame) -> pd.DataFrame:
    """``m`` with :func:`footstep_ltl.automata.selector.tree_features` of each case's formula and
    horizon joined (what ``auto`` reads when it runs)."""
    first = df.drop_duplicates("case").set_index("case")
    text = first["formula"].reindex(m.index)
    horizon = pd.to_numeric(first["horizon"].reindex(m.index), errors="coerce")
    rows = []
    for case, t in text.items():
        try:
            rows.append(tree_features(t, horizon[case]) if isinstance(t, str) else None)
        except (SyntaxError, RuntimeError, TypeError, ValueError):
            rows.append(None)
        if not rows[-1]:
            raise InputError(f"case {case}: formula {t!r} is not a formula Spot parses")
    feats = pd.DataFrame(rows, index=m.index)
    return m.drop(columns=[c for c in TREE_FEATURES if c in m.columns]).join(feats[list(TREE_FEATURES)])


def tree_fit(m: pd.DataFrame, depth: int = 2, min_leaf: int = 8):
    """The tree of at most ``depth`` splits (feature <= threshold) over :data:`TREE_FEATURES`,
    each leaf one encoding, with the least sum of log(time + shift) (:func:`leaf_times`: as
    ``auto`` runs it) over ``m``'s instances and
    at least ``min_leaf`` instances per leaf: ("leaf", encoding) or (feature, threshold, left,
    right). Exhaustive over the thresholds the instances take."""
    encs, feats = _encs(m), list(TREE_FEATURES)
    X = m[feats].to_numpy(float)
    T = np.log(np.column_stack([leaf_times(m, e).to_numpy(float) for e in encs]) + TIME_SHIFT)

    def grow(idx, d):
        tot = T[idx].sum(axis=0)
        best = (tot.min(), ("leaf", encs[int(tot.argmin())]))
        if d == 0 or len(idx) < 2 * min_leaf:
            return best
        for j, f in enumerate(feats):
            order = idx[X[idx, j].argsort(kind="stable")]
            xs, cs = X[order, j], T[order].cumsum(axis=0)
            for i in range(min_leaf - 1, len(order) - min_leaf):
                if xs[i] == xs[i + 1]:
                    continue
                if d == 1:
                    cost = cs[i].min() + (tot - cs[i]).min()
                    if cost < best[0]:
                        best = (cost, (f, float(xs[i]), ("leaf", encs[int(cs[i].argmin())]),
                                       ("leaf", encs[int((tot - cs[i]).argmin())])))
                    continue
                a, b = grow(order[:i + 1], d - 1), grow(order[i + 1:], d - 1)
                if a[0] + b[0] < best[0]:
                    best = (a[0] + b[0], (f, float(xs[i]), a[1], b[1]))
        return best
    return grow(np.arange(len(m)), depth)[1]


def leaf_times(m: pd.DataFrame, encoding: str) -> pd.Series:
    """Per instance, the time of a tree's leaf naming ``encoding`` as ``auto`` runs it: a product
    encoding whose translation took longer than ``PROBE_SECONDS`` (or never finished) costs the
    probe plus :data:`TREE_FALLBACK`'s time."""
    t = m[encoding].astype(float)
    if encoding in set(automaton_encodings()):
        t = t.where(_translated_within(m, PROBE_SECONDS), PROBE_SECONDS + m[TREE_FALLBACK].astype(float))
    return t


def tree_times(tree, m: pd.DataFrame) -> pd.Series:
    """Per instance, the time of the encoding ``tree`` chooses (:func:`leaf_times`)."""
    if tree[0] == "leaf":
        return leaf_times(m, tree[1])
    f, thr, left, right = tree
    go = m[f] <= thr
    return pd.concat([tree_times(left, m[go]), tree_times(right, m[~go])]).reindex(m.index)


def tree_measure(df: pd.DataFrame, m: pd.DataFrame, depth: int = 2, min_leaf: int = 8) -> dict:
    """A tree per base model (:func:`tree_fit`) in sample, and fitted without each family and
    timed on it: the share of the SBS-VBS gap over all of ``m`` each closes."""
    m = syntax_features(df, m)
    fam = m.index.to_series().str.extract(CASE)["family"]
    inside, held, trees = [], [], {}
    for h, g in m.groupby("heading"):
        trees[h] = tree_fit(g, depth, min_leaf)
        inside.append(tree_times(trees[h], g))
        if fam.notna().all() and fam.nunique() > 1:
            for f in fam[g.index].unique():
                out = g[fam[g.index] == f]
                held.append(tree_times(tree_fit(g[fam[g.index] != f], depth, min_leaf), out))
    sgm, sbs, vbs = _single_and_virtual(m, _encs(m))
    gap = sgm[sbs] - vbs

    def closed(parts):
        if not parts:
            return math.nan, math.nan
        t = shifted_geomean(pd.concat(parts), TIME_SHIFT)
        return t, ((sgm[sbs] - t) / gap if gap > 0 else math.nan)
    (t_in, c_in), (t_held, c_held) = closed(inside), closed(held)
    # auto's own trees on this table, where the table ran every encoding they can choose
    shipped = [tree_times(TREES[h], g) for h, g in m.groupby("heading")
               if h in TREES and _leaves(TREES[h]) | {TREE_FALLBACK} <= set(m.columns)]
    t_auto, c_auto = closed(shipped) if sum(map(len, shipped)) == len(m) else (math.nan, math.nan)
    return {"depth": depth, "min_leaf": min_leaf, "trees": trees, "sbs": sbs, "sbs_time": sgm[sbs],
            "vbs_time": vbs, "in_sample_time": t_in, "in_sample_closed": c_in,
            "held_out_time": t_held, "held_out_closed": c_held, "auto_time": t_auto, "auto_closed": c_auto}


def trees_elsewhere(trees: dict, df: pd.DataFrame) -> dict | None:
    """``trees`` (per base model, as :func:`tree_measure` fits them) and ``auto``'s shipped
    :data:`TREES`, timed on another table's runs (``auto-fit A --held-out C``): shifted
    geometric means over its instances of a model both have a tree for, beside that table's
    single best encoding; None when no instance qualifies or a leaf's encoding is missing."""
    d = one_formulation(df, "held-out table")
    m = matrix(d, candidates(d))
    if not len(m):
        return None
    m = syntax_features(d, m)
    m = m[m["heading"].isin([h for h in trees if h in TREES])]
    need = set().union(*(_leaves(trees[h]) | _leaves(TREES[h]) for h in set(m["heading"]))) | {TREE_FALLBACK}
    if not len(m) or not need <= set(m.columns):
        return None
    t = lambda tr: shifted_geomean(pd.concat([tree_times(tr[h], g) for h, g in m.groupby("heading")]),  # noqa: E731
                                   TIME_SHIFT)
    sgm, sbs, vbs = _single_and_virtual(m, _encs(m))
    return {"instances": len(m), "refitted": t(trees), "shipped": t(TREES), "sbs": sbs, "sbs_time": sgm[sbs],
            "vbs_time": vbs}


def render_elsewhere(res: dict, where: str) -> str:
    """:func:`trees_elsewhere`'s result in one line."""
    return (f"[trees timed on {where}, {res['instances']} instances] refitted {res['refitted']:.3f} "
            f"({res['refitted'] / res['sbs_time']:.3f} x SBS), shipped {res['shipped']:.3f} "
            f"({res['shipped'] / res['sbs_time']:.3f} x SBS); SBS {res['sbs']} {res['sbs_time']:.3f}, "
            f"VBS {res['vbs_time']:.3f}")


def _leaves(tree) -> set:
    """The encodings a tree's leaves name."""
    return {tree[1]} if tree[0] == "leaf" else _leaves(tree[2]) | _leaves(tree[3])


def render_trees(res: dict) -> str:
    """:func:`tree_measure`'s result in two lines."""
    held = ("families held out: no families in the case names" if math.isnan(res["held_out_time"]) else
            f"fitted without each family and timed on it {res['held_out_time']:.3f}: "
            f"{_closes(res['held_out_closed'])}")
    return (f"[trees of depth {res['depth']} over the formula's syntax, >= {res['min_leaf']} instances per leaf] "
            f"SBS {res['sbs']} {res['sbs_time']:.3f}, VBS {res['vbs_time']:.3f}; in sample "
            f"{res['in_sample_time']:.3f}: {_closes(res['in_sample_closed'])}; {held}\n"
            f"trees = {res['trees']}"
            + ("" if math.isnan(res.get("auto_time", math.nan)) else
               f"\n[auto's trees (TREES), as shipped] {res['auto_time']:.3f} ({res['auto_time'] / res['sbs_time']:.3f}"
               f" x SBS): {_closes(res['auto_closed'])}"))
