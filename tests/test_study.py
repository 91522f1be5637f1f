"""The encoding study's instruments: the case names it reads, the selector's rule and its
measurement (single best, virtual best, gap closed), the ``auto`` encoding, and the study's
figures, on tables whose answers are known."""
from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
import pytest

from footstep_ltl import api, load
from footstep_ltl.automata import selector as auto
from footstep_ltl.bench import selector, study
from footstep_ltl.bench.stats import shifted_geomean

RESULTS = Path(__file__).resolve().parents[1] / "results"


def _row(case, enc, t, seed=0, status="optimal", states=None, subformulas=5, translate=0.0):
    return {"case": case, "encoding": enc, "status": status, "solve_seconds": t, "build_seconds": 0.0,
            "translate_seconds": translate, "time_limit": 60.0, "solver_seed": seed,
            "formula_subformulas": subformulas, "automaton_states": states,
            "automaton_transitions": None if states is None else 3 * states, "formulation": "tight",
            "encoding_binaries": 3, "encoding_constraints": 7, "relaxation_gap": 0.1, "objective": 1.0,
            "plan_ok": True, "repeat": 0}


@pytest.mark.fast
def test_case_names_of_the_families_generator_are_read_back():
    df = pd.DataFrame([_row("strict-ordered-visit-k3-infeasible-free-N9", "direct", 1.0),
                       _row("paper-until", "direct", 1.0)])
    d = study.parse(df)
    assert len(d) == 1
    r = d.iloc[0]
    assert (r["family"], r["k"], r["variant"], r["heading"]) == ("strict-ordered-visit", 3, "infeasible", "free")
    assert study.parse(df.iloc[1:]) is None


@pytest.mark.fast
def test_the_rule_reads_the_automaton_against_the_formula():
    assert auto.choose(10, None)[0] == auto.FALLBACK
    assert "no automaton within" in auto.choose(10, None)[1]
    A = lambda s, t=100: {"states": s, "transitions": t}  # noqa: E731
    assert auto.choose(10, A(5), per_subformula=1.0, feature="states")[0] == auto.AUTOMATON_CHOICE
    assert auto.choose(10, A(10), per_subformula=1.0, feature="states")[0] == auto.AUTOMATON_CHOICE
    assert auto.choose(10, A(11), per_subformula=1.0, feature="states")[0] == auto.FALLBACK
    # the same automaton read by its transitions: 100 > 3 x 10
    assert auto.choose(10, A(5), per_subformula=3.0, feature="transitions")[0] == auto.FALLBACK
    assert auto.choose(10, A(5), per_subformula=10.0, feature="transitions")[0] == auto.AUTOMATON_CHOICE
    enc, why = auto.choose(4, A(17), per_subformula=2.0, feature="states", automaton_choice="product",
                           fallback="direct")
    assert enc == "direct" and "17 automaton states > 2 x 4" in why


@pytest.mark.fast
def test_single_best_virtual_best_and_the_gap_closed_are_computed_over_instances():
    # instance a: direct 1 s, products 9 s; instance b: direct 9 s, products 1 s (small automaton)
    rows = []
    for enc in selector.STUDY_ENCODINGS:
        fast_on_a = enc.startswith("direct")
        rows.append(_row("a", enc, 1.0 if fast_on_a else 9.0, states=40, subformulas=5))
        rows.append(_row("b", enc, 9.0 if fast_on_a else 1.0, states=3, subformulas=5))
    m = selector.matrix(pd.DataFrame(rows))
    assert list(m.index) == ["a", "b"] and m.loc["b", "automaton_states"] == 3
    res = selector.measure(m, probe_seconds=2.0, per_subformula=1.0, feature="states",
                           automaton_choice="product-relaxed", fallback="direct-tight")
    assert res["vbs_time"] == pytest.approx(1.0)
    assert res["sbs_time"] == pytest.approx(shifted_geomean([1.0, 9.0], 1.0))
    assert res["rule_time"] == pytest.approx(1.0) and res["closed"] == pytest.approx(1.0)
    assert res["choices"] == {"direct-tight": 1, "product-relaxed": 1}
    # a rule that always picks one encoding is a single encoding: it closes none of the gap
    for spf in (0.0, math.inf):
        one = selector.measure(m, probe_seconds=2.0, per_subformula=spf, feature="states",
                               automaton_choice="product", fallback="direct")
        assert one["rule_time"] == pytest.approx(res["sbs_time"]) and one["closed"] == pytest.approx(0.0)
    assert selector.fit(m)["rule_time"] == pytest.approx(1.0)


@pytest.mark.fast
def test_a_probe_that_finds_no_automaton_costs_its_budget_and_falls_back():
    rows = []
    for enc in selector.STUDY_ENCODINGS:  # the translation took the whole limit: products time out
        st = "optimal" if enc.startswith("direct") else "time_limit"
        rows.append(_row("c", enc, 3.0 if st == "optimal" else 60.0, status=st, states=None,
                         translate=60.0 if not enc.startswith("direct") else 0.0))
    m = selector.matrix(pd.DataFrame(rows))
    assert math.isnan(m.loc["c", "automaton_states"]) and m.loc["c", "translate"] == 60.0
    t, choice = selector.rule_times(m, probe_seconds=2.0, fallback="direct")
    assert choice["c"] == "direct" and t["c"] == pytest.approx(3.0 + 2.0)


def test_auto_builds_the_encoding_it_chose_and_says_why(monkeypatch):
    """With a rule that probes (the module's defaults: every model's rule removed), auto
    translates, reads the automaton's size and builds the encoding it names."""
    assert "auto" in api.ENCODINGS and "auto" not in api.default_encodings()
    monkeypatch.setattr(auto, "RULES", {})
    monkeypatch.setattr(auto, "TREES", {})  # the threshold rule, not the trees
    sc = load("paper-until").with_(horizon=6)
    rows = {e: api.solve(sc, e, relaxation=False) for e in ("auto", "product-relaxed", "direct-tight")}
    r = rows["auto"]
    assert r["auto_choice"] in ("product-relaxed", "direct-tight") and "automaton states" in r["auto_reason"]
    chosen = rows[r["auto_choice"]]
    assert (r["status"], r["binaries"], r["constraints"]) == (chosen["status"], chosen["binaries"], chosen["constraints"])
    if chosen["objective"] is None:  # N = 6 is too short to reach R3: both prove infeasibility
        assert r["status"] == "infeasible" and r["objective"] is None
    else:
        assert r["objective"] == pytest.approx(chosen["objective"], rel=1e-6)
    assert r["automaton_states"] == 2


def test_auto_falls_back_when_the_automaton_takes_longer_than_its_probe(monkeypatch):
    import importlib
    tr = importlib.import_module("footstep_ltl.automata.translate")
    monkeypatch.setattr(auto, "PROBE_SECONDS", 0.05)
    monkeypatch.setattr(auto, "RULES", {})
    monkeypatch.setattr(auto, "TREES", {})  # the threshold rule, not the trees
    monkeypatch.setattr(tr, "_CACHE", {})
    # a formula whose minimal DFA takes Spot seconds (the catalogue's strict ordered visit, 5 stones)
    from footstep_ltl.bench.generators.families import lanes, locations
    from footstep_ltl.bench.families import family
    from footstep_ltl.scenario import from_dict
    text = family("strict-ordered-visit").formula(5, locations(5))
    sc = from_dict(lanes(5, 12, text), "probe")
    inst = api.build(sc, "auto")
    assert inst.facts["auto_choice"] == auto.FALLBACK
    assert inst.facts["auto_reason"] == "no automaton within 0.05 s"
    assert inst.facts["translate_seconds"] == pytest.approx(0.05)
    # a tree's product leaf falls back the same way
    monkeypatch.setattr(auto, "TREES", {"free": ("leaf", "product-relaxed"), "fixed": ("leaf", "product-relaxed")})
    monkeypatch.setattr(tr, "_CACHE", {})
    inst = api.build(sc, "auto")
    assert inst.facts["auto_choice"] == auto.TREE_FALLBACK == "direct"
    assert inst.facts["auto_reason"] == "a tree of no split: product-relaxed, but no automaton within 0.05 s"


def test_auto_walks_its_tree_and_builds_the_leafs_encoding(monkeypatch):
    """A tree of one split on the horizon: N = 6 takes the product leaf (Spot translates
    within the probe), N = 7 the other; the model is the chosen encoding's, and the row says
    the path."""
    monkeypatch.setattr(auto, "TREES", {"free": ("horizon", 6.0, ("leaf", "product-relaxed"),
                                                 ("leaf", "direct-tight"))})
    for n, enc, why in ((6, "product-relaxed", "horizon 6 <= 6: product-relaxed"),
                        (7, "direct-tight", "horizon 7 > 6: direct-tight")):
        sc = load("paper-until").with_(horizon=n)
        got, want = api.build(sc, "auto"), api.build(sc, enc)
        assert (got.facts["auto_choice"], got.facts["auto_reason"]) == (enc, why)
        assert (got.model.n_vars, len(got.model.rows)) == (want.model.n_vars, len(want.model.rows))
    feats = auto.tree_features('F "R1" & F "R2"', 9)
    assert set(feats) == set(auto.TREE_FEATURES) and feats["F"] == 2 and feats["And"] == 1
    assert feats["F_per_subformula"] == pytest.approx(2 / feats["formula_subformulas"])


@pytest.mark.fast
def test_a_product_leaf_whose_translation_outlasts_the_probe_costs_the_probe_and_the_fallback():
    m = pd.DataFrame({"direct": [3.0, 3.0], "product-relaxed": [1.0, 1.0], "automaton_states": [4.0, None],
                      "translate": [0.5, 60.0]}, index=["quick", "never"])
    t = selector.leaf_times(m, "product-relaxed")
    assert t["quick"] == 1.0 and t["never"] == pytest.approx(auto.PROBE_SECONDS + 3.0)
    assert list(selector.leaf_times(m, "direct")) == [3.0, 3.0]


def test_the_shipped_trees_are_the_ones_auto_fit_finds_on_the_study():
    """auto's TREES are what ``auto-fit results/encoding-study.csv`` fits (the saved table),
    so that the numbers quoted beside them are the trees' own."""
    from footstep_ltl.bench.table import read_checked
    df = read_checked(RESULTS / "encoding-study.csv")
    res = selector.tree_measure(df, selector.matrix(df, selector.candidates(df)))
    assert res["trees"] == auto.TREES
    assert res["in_sample_closed"] == pytest.approx(0.52, abs=0.005)
    assert res["auto_closed"] == pytest.approx(res["in_sample_closed"])
    assert "[auto's trees (TREES), as shipped] 1.426 (0.926 x SBS): closes 0.52 of the gap" in selector.render_trees(res)
    # a table without an encoding the trees can choose does not time them
    two = df[df["encoding"].isin(["direct", "direct-tight"])]
    res = selector.tree_measure(two, selector.matrix(two, ("direct", "direct-tight")))
    assert math.isnan(res["auto_time"]) and "as shipped" not in selector.render_trees(res)


def test_the_shipped_trees_are_data_recording_the_table_they_were_fitted_on():
    """auto's trees live in automata/auto_trees.json, written by ``auto-fit --write-trees``;
    it names the table and its SHA-256, which is the saved study table's (so the test above
    refits exactly that table)."""
    import hashlib
    import json
    data = json.loads(auto.TREES_FILE.read_text())
    assert auto.load_trees(auto.TREES_FILE) == auto.TREES
    assert data["fitted_on"]["tables"] == ["results/encoding-study.csv"]
    assert data["fitted_on"]["sha256"] == [hashlib.sha256((RESULTS / "encoding-study.csv").read_bytes()).hexdigest()]


@pytest.mark.fast
def test_write_trees_round_trips_and_a_bad_tree_file_is_refused(tmp_path):
    import json
    table = tmp_path / "t.csv"
    table.write_text("x\n")
    text = auto.trees_json(auto.TREES, [table], "a command")
    out = tmp_path / "trees.json"
    out.write_text(text)
    assert auto.load_trees(out) == auto.TREES
    assert json.loads(text)["fitted_on"]["command"] == "a command"
    for bad in (["leaf"], ["nofeature", 1.0, ["leaf", "direct"], ["leaf", "direct"]], ["horizon", "x", [], []]):
        out.write_text(json.dumps({"trees": {"fixed": bad}}))
        with pytest.raises(ValueError, match="trees.fixed"):
            auto.load_trees(out)


def test_study_figures_are_drawn_from_a_table(tmp_path):  # 8 s of matplotlib: the full suite
    rows = []
    for fam in ("visit", "sequenced-visit"):
        for k in (1, 2, 3):
            for head in ("fixed", "free"):
                case = f"{fam}-k{k}-feasible-{head}-N{5 + k}"
                for j, enc in enumerate(selector.STUDY_ENCODINGS):
                    for seed in (0, 1):
                        r = _row(case, enc, 0.5 * k * (j + 1) + 0.1 * seed, seed=seed,
                                 states=2 ** k if "product" in enc else None)
                        rows.append(r)
    df = pd.DataFrame(rows)
    from footstep_ltl.bench.stats import with_configs
    paths = study.growth_figures(with_configs(df), tmp_path) + study.fastest_figure(with_configs(df), tmp_path) \
        + study.noise_figure(with_configs(df), tmp_path)
    names = {p.name for p in paths}
    assert {"study-solve-seconds.png", "study-encoding-binaries.pdf", "study-fastest.png",
            "study-noise.png"} <= names
    tab = study.fastest(df)
    assert set(tab["fastest"]) == {"direct"} and len(tab) == 2 * 3 * 2
    # direct: 0.5k (+0.05 mean seed), direct-tight 1.0k: ratio of the shifted times
    r = tab[(tab["family"] == "visit") & (tab["k"] == 2) & (tab["heading"] == "fixed")].iloc[0]
    assert r["runner_up"] == "direct-tight"
    assert r["ratio"] == pytest.approx((shifted_geomean([2.0, 2.1], 1.0) + 1) / (shifted_geomean([1.0, 1.1], 1.0) + 1))
    fnd = study.findings(df)
    assert set(fnd["family"]) == {"visit", "sequenced-visit"} and len(fnd) == 2 * 2 * 6


@pytest.mark.fast
def test_auto_fit_reads_a_saved_table_and_refuses_what_is_not_one(tmp_path, capsys):
    from footstep_ltl.cli import main
    rows = []
    for enc in selector.STUDY_ENCODINGS:  # as the fit test above: each side wins one instance
        fast_on_a = enc.startswith("direct")
        rows.append(_row("a", enc, 1.0 if fast_on_a else 9.0, states=40, subformulas=5))
        rows.append(_row("b", enc, 9.0 if fast_on_a else 17.0 if enc == "product" else 1.0, states=3,
                         subformulas=5))
    table = tmp_path / "t.csv"
    pd.DataFrame(rows).to_csv(table, index=False)
    assert main(["auto-fit", str(table)]) == 0
    out = capsys.readouterr().out
    assert "2 instances" in out and "VBS 1.000" in out and "closes 1.00 of the gap" in out
    assert "'automaton_choice': 'product-relaxed'" in out  # product is slow on b: relaxed is chosen
    old = tmp_path / "old.csv"  # a table of a version that did not record the formula's size
    pd.DataFrame(rows).drop(columns=["formula_subformulas"]).to_csv(old, index=False)
    for bad in (tmp_path / "missing.csv", Path(__file__), old):
        assert main(["auto-fit", str(bad)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "Traceback" not in err
    assert "no column formula_subformulas" in err


@pytest.mark.fast
def test_the_fastest_encoding_is_judged_on_the_instances_every_encoding_ran():
    """Where the products ran only the feasible instance (their translation exceeds the limit),
    the direct encodings' other instance does not enter the comparison."""
    rows = []
    for enc in selector.STUDY_ENCODINGS:
        t = 5.0 if enc.startswith("direct") else 4.0
        rows.append(_row("visit-k8-feasible-fixed-N18", enc, t))
        if enc.startswith("direct"):  # an instance only the direct encodings ran: very slow
            rows.append(_row("visit-k8-infeasible-fixed-N15", enc, 50.0))
    tab = study.fastest(pd.DataFrame(rows))
    assert len(tab) == 1 and tab.iloc[0]["instances"] == 1
    assert tab.iloc[0]["fastest"] in ("product", "product-relaxed")


@pytest.mark.fast
def test_the_headline_pair_names_the_faster_only_where_holms_p_allows():
    """Family 'visit': direct-tight 5x faster on every one of 8 instances (Wilcoxon p = 0.008);
    family 'window': the two alike up to noise. Holm over the two families keeps visit's win
    (0.016 < 0.05) and calls window 'neither'; with a third of the instances visit's
    p (0.25) is not significant either."""
    def table(n):
        rows = []
        for k in range(1, n + 1):
            for fam, dt, pr in (("visit", 1.0, 5.0), ("window", 2.0, 2.0 + (0.3 if k % 2 else -0.3))):
                case = f"{fam}-k{k}-feasible-fixed-N{k + 5}"
                for enc, t in (("direct", 2 * dt), ("direct-tight", dt), ("product", pr),
                               ("product-relaxed", pr)):
                    rows.append(_row(case, enc, t))
        return pd.DataFrame(rows)
    hl = study.headline(table(8)).set_index("family")
    assert hl.loc["visit", "faster"] == "direct-tight" and hl.loc["visit", "ratio"] == pytest.approx(5.0)
    assert hl.loc["visit", "p_holm"] < 0.05 and hl.loc["window", "faster"] == "neither"
    assert hl.loc["visit", "fastest_k[direct-tight]"] == "1,2,3,4,5,6,7,8"
    assert study.headline(table(3)).set_index("family").loc["visit", "faster"] == "neither"
    assert "direct-tight against product-relaxed" in study.markdown(table(8))


@pytest.mark.fast
def test_each_model_gets_its_own_rule_and_a_rule_without_probe_costs_nothing():
    """Fixed heading: direct always 1 s, the products 3 s: the best rule never translates
    (a probe would only add its time). Full model: the products fast where the automaton is
    small. The combined rule is the virtual best."""
    rows = []
    for i in range(3):
        for enc in selector.STUDY_ENCODINGS:
            d = enc.startswith("direct")
            rows.append(_row(f"visit-k{i + 1}-feasible-fixed-N9", enc, 1.0 if d else 3.0, states=40))
            rows.append(_row(f"visit-k{i + 1}-feasible-free-N9", enc, 4.0 if d else 1.0, states=3))
    m = selector.matrix(pd.DataFrame(rows))
    assert set(m["heading"]) == {"fixed", "free"}
    res = selector.fit_by_model(m)
    assert res["rules"]["fixed"]["probe_seconds"] == 0.0 and res["rules"]["fixed"]["fallback"] == "direct"
    assert res["rules"]["free"]["automaton_choice"] in ("product", "product-relaxed")
    assert res["rule_time"] == pytest.approx(res["vbs_time"]) and res["closed"] == pytest.approx(1.0)
    assert auto.choose(5, None, probe_seconds=0.0, fallback="direct") == (
        "direct", "the rule picks direct without translating")
    assert "RULES = " in selector.render_models(res)


@pytest.mark.fast
def test_an_encodings_lead_is_set_against_its_own_seeds_spread():
    """visit-k1: direct 1 s on both seeds, direct-tight 5 s: a lead of 3 (6/2) over a spread
    of 1. visit-k2: direct 1 s and 3 s, direct-tight 3 s and 1 s: no lead (1.0) within a
    spread of 2 (4/2). An instance with one seed, or with seeds that differ between the
    encodings, has no spread to weigh against and is left out."""
    times = {"visit-k1-feasible-fixed-N6": {"direct": (1.0, 1.0), "direct-tight": (5.0, 5.0)},
             "visit-k2-feasible-fixed-N7": {"direct": (1.0, 3.0), "direct-tight": (3.0, 1.0)}}
    rows = [_row(c, e, t, seed=s) for c, enc in times.items() for e, ts in enc.items() for s, t in enumerate(ts)]
    rows += [_row("visit-k3-feasible-fixed-N8", e, 1.0) for e in ("direct", "direct-tight")]
    rows += [_row("visit-k4-feasible-fixed-N9", "direct", 1.0, seed=s) for s in (0, 1)]
    rows += [_row("visit-k4-feasible-fixed-N9", "direct-tight", 1.0, seed=s) for s in (0, 2)]
    tab = study.seed_noise(pd.DataFrame(rows)).set_index("k")
    assert list(tab.index) == [1, 2]
    assert tab.loc[1, "fastest"] == "direct" and tab.loc[1, "lead"] == pytest.approx(3.0)
    assert tab.loc[1, "spread"] == pytest.approx(1.0)
    assert tab.loc[2, "lead"] == pytest.approx(1.0) and tab.loc[2, "spread"] == pytest.approx(2.0)
    md = study.markdown(pd.DataFrame(rows))
    assert "| fixed | 2 | 2 | 2.00 | 1.50 | 1 |" in md


@pytest.mark.fast
def test_the_reproducible_share_tells_seed_noise_from_instance_differences():
    """Two seeds per instance. When the fastest encoding on an instance is the seed's luck
    (direct and product swap from seed to seed), an oracle chosen on the other seed closes
    none of the gap (it picks the slow one every time); when it belongs to the instance, all."""
    def table(noise):
        rows = []
        for c in range(4):
            for seed in (0, 1):
                for enc in selector.STUDY_ENCODINGS:
                    fast = enc.startswith("direct") == ((c % 2 == 0) if not noise else (seed == 0))
                    rows.append(_row(f"case{c}", enc, 1.0 if fast else 5.0, seed=seed))
        return pd.DataFrame(rows)
    assert selector.reproducible(table(noise=False))["closed"] == pytest.approx(1.0)
    assert selector.reproducible(table(noise=True))["closed"] <= 0.0
    assert selector.reproducible(table(False)[lambda d: d["solver_seed"] == 0]) is None
    # the control: one encoding's own seeds as the virtual best's choices. Without noise its
    # seeds agree (no gap of their own); with noise its best seed is as fast as the best encoding
    steady, lucky = selector.reproducible(table(noise=False)), selector.reproducible(table(noise=True))
    assert steady["best_seed_time"] == pytest.approx(steady["one_seed_time"])
    assert steady["one_seed_time"] > steady["seed_vbs_time"]
    assert lucky["best_seed_time"] == pytest.approx(lucky["seed_vbs_time"]) == pytest.approx(1.0)
    assert lucky["one_seed_time"] > 2.0 and lucky["seeds"] == 2 and lucky["seed_instances"] == 4
    text = selector.render_models({"fits": {}, "sbs": "direct", "sbs_time": 1.0, "vbs_time": 1.0, "rule_time": 1.0,
                                   "closed": 0.0, "rule_over_sbs": 1.0, "rules": {}}, lucky)
    assert "the seeds' own gap 1.464 s, the encodings' 1.464 s (1.00 x the encodings')" in text
    assert "the seeds' own gap 0.000 s, the encodings' 1.464 s (0.00 x" in selector.render_models(
        {"fits": {}, "sbs": "direct", "sbs_time": 1.0, "vbs_time": 1.0, "rule_time": 1.0, "closed": 0.0,
         "rule_over_sbs": 1.0, "rules": {}}, steady)


@pytest.mark.fast
def test_auto_as_run_is_measured_against_the_single_best_on_the_same_instances():
    rows = []
    for c, (fast, chose) in enumerate((("direct", "direct"), ("product", "direct"))):
        for enc in selector.STUDY_ENCODINGS:
            rows.append(_row(f"case{c}", enc, 1.0 if enc == fast else 3.0))
        rows.append({**_row(f"case{c}", "auto", 1.0 if chose == fast else 3.0), "auto_choice": chose})
    df = pd.DataFrame(rows)
    a = selector.measured_auto(df)
    assert a["instances"] == 2 and a["sbs"] == "direct" and a["choices"] == {"direct": 2}
    assert a["auto_time"] == pytest.approx(a["sbs_time"]) and a["auto_over_sbs"] == pytest.approx(1.0)
    assert a["vbs_time"] == pytest.approx(1.0)
    assert selector.measured_auto(df[df["encoding"] != "auto"]) is None


def test_the_automaton_encodings_are_known_whatever_was_imported_first():
    """A script that imports only the study module used to see no automaton encoding (they
    register when ``footstep_ltl.automata`` is imported): the product-relaxed rows that reused
    the product's translation then got 0 s of translation, and the study's ratios shifted."""
    import subprocess
    import sys
    code = "from footstep_ltl.bench import study; print(','.join(study.automaton_encodings()))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip().split(",") == ["product", "product-relaxed"]


@pytest.mark.fast
def test_a_translation_reused_from_another_case_is_charged_what_it_cost():
    """Two cases with the same formula (a feasible and an infeasible horizon) run in one worker:
    the first computes Spot's translation (8 s), the second finds it cached (0 s in its rows).
    Both cases' product runs are charged the 8 s; the study used to charge the second nothing,
    a free translation that made the products look 8 s faster where a worker happened to run
    the cases in that order."""
    rows = []
    for case, cached in (("visit-k4-feasible-fixed-N11", False), ("visit-k4-infeasible-fixed-N8", True)):
        for enc in selector.STUDY_ENCODINGS:
            prod = not enc.startswith("direct")
            r = _row(case, enc, 1.0, states=17, subformulas=9, translate=8.0 if prod and not cached else 0.0)
            r.update(formula="F R1 & F R2", semantics="ltlf",
                     translation_cached=(cached or enc == "product-relaxed") if prod else None)
            rows.append(r)
    d = pd.DataFrame(rows)
    assert study.product_translation(d).to_dict() == {"visit-k4-feasible-fixed-N11": 8.0,
                                                      "visit-k4-infeasible-fixed-N8": 8.0}
    tot = study.with_total_time(d).set_index(["case", "encoding"])["solve_seconds"]
    assert tot[("visit-k4-infeasible-fixed-N8", "product")] == pytest.approx(9.0)
    assert tot[("visit-k4-infeasible-fixed-N8", "direct")] == pytest.approx(1.0)
    # another automaton of the same formula (another map's letters) is another translation
    other = d.copy()
    other.loc[other["case"].str.contains("infeasible"), "automaton_states"] = 5
    assert study.product_translation(other)["visit-k4-infeasible-fixed-N8"] == 0.0


def test_the_shipped_trees_build_what_they_walk_to():
    """auto under the study's trees, on both base models: the row's choice is the leaf the tree
    reaches on the formula's features, the reason the path, and the model the chosen
    encoding's; no automaton is translated unless the leaf needs one."""
    sc = load("paper-until").with_(horizon=6)
    for heading in ("free", "fixed"):
        s2 = sc.with_(heading=heading)
        leaf, path = auto.walk(auto.TREES[heading], auto.tree_features(s2.formula, s2.horizon))
        inst = api.build(s2, "auto")
        assert inst.facts["auto_choice"] == leaf and inst.facts["auto_reason"] == f"{path}: {leaf}", heading
        if api.ENCODINGS[leaf].group != "automaton":
            assert inst.facts["translate_seconds"] == 0.0 and "automaton_states" not in inst.facts
        chosen = api.build(s2, leaf)
        assert inst.facts["encoding_constraints"] == chosen.facts["encoding_constraints"]
        assert (inst.model.n_vars, len(inst.model.rows)) == (chosen.model.n_vars, len(chosen.model.rows))


@pytest.mark.fast
def test_a_rule_is_judged_on_the_families_it_was_not_fitted_on():
    """Held out family by family: where every family's products are fast exactly when the
    automaton is small, the rule fitted on the others carries over and closes the gap; where
    the family decides (the same automaton sizes, the winner alternating by family), a rule
    fitted on the other families picks the wrong encoding and closes none of it."""
    grid = {"probe_seconds": (0.0, 2.0), "feature": ("states",), "per_subformula": (1.0,),
            "automaton_choice": ("product",), "fallback": ("direct",)}

    def table(by_family):
        rows = []
        for f, fam in enumerate(("visit", "window", "u-left", "tv-uu")):
            for k, states in ((1, 3), (2, 40)):
                small = states <= 5
                prod_fast = (f % 2 == 0) if by_family else small
                for enc in selector.STUDY_ENCODINGS:
                    fast = enc.startswith("direct") != prod_fast
                    rows.append(_row(f"{fam}-k{k}-feasible-fixed-N9", enc, 1.0 if fast else 5.0, states=states))
        return selector.matrix(pd.DataFrame(rows))
    good = selector.held_out_families(table(by_family=False), grid)
    assert good["families"] == 4 and good["closed"] == pytest.approx(1.0)
    bad = selector.held_out_families(table(by_family=True), grid)
    assert bad["closed"] <= 0.0
    unnamed = table(False)
    assert selector.held_out_families(unnamed.set_axis([f"case{i}" for i in range(len(unnamed))]), grid) is None


@pytest.mark.fast
def test_auto_fit_weighs_the_encodings_the_table_ran_and_only_those(tmp_path, capsys):
    """A table of the three direct encodings (no product rows, no automaton): direct-tight-binary
    is fastest on both instances, so the fitted rule's fallback is it, the VBS is its time, and
    no grid point that would choose a product encoding is tried (it would raise on a missing
    column). A table with only product rows has no fallback: one line, exit 2."""
    from footstep_ltl.cli import main
    times = {"direct": (2.0, 3.0), "direct-tight": (3.0, 2.0), "direct-tight-binary": (1.0, 1.0)}
    rows = [_row(case, enc, t[i]) for enc, t in times.items() for i, case in enumerate(("a", "b"))]
    df = pd.DataFrame(rows)
    assert selector.candidates(df) == ("direct", "direct-tight", "direct-tight-binary")
    res = selector.fit(selector.matrix(df, selector.candidates(df)))
    assert res["params"]["fallback"] == "direct-tight-binary" and res["params"]["probe_seconds"] == 0.0
    assert res["vbs_time"] == pytest.approx(1.0) and res["rule_time"] == pytest.approx(1.0)
    assert res["sbs"] == "direct-tight-binary"
    table = tmp_path / "t.csv"
    df.to_csv(table, index=False)
    assert main(["auto-fit", str(table)]) == 0
    assert "'fallback': 'direct-tight-binary'" in capsys.readouterr().out
    one = tmp_path / "one.csv"  # one encoding: no gap to close, said so (it printed "nan")
    df[df["encoding"] == "direct"].to_csv(one, index=False)
    assert main(["auto-fit", str(one)]) == 0
    out = capsys.readouterr().out
    assert "no gap between SBS and VBS" in out and "nan" not in out
    prod = tmp_path / "p.csv"
    pd.DataFrame([_row("a", "product", 1.0, states=3)]).to_csv(prod, index=False)
    assert main(["auto-fit", str(prod)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no rows of direct" in err


@pytest.mark.fast
def test_the_study_tables_of_a_table_without_the_headline_pair():
    """A study table of the direct encodings only (no product-relaxed): the markdown has its
    sizes, fastest and pairs sections and no headline section (it raised KeyError before)."""
    rows = [_row(f"visit-k{k}-feasible-fixed-N{5 + k}", enc, t * k, seed=s)
            for k in (1, 2) for enc, t in (("direct", 1.0), ("direct-tight-binary", 2.0)) for s in (0, 1)]
    df = pd.DataFrame(rows)
    assert not len(study.headline(df))
    md = study.markdown(df)
    assert "## Fastest encoding, fixed heading" in md and "## Pairs per family" in md
    assert "against product-relaxed" not in md
    assert "| fixed | visit | direct | direct-tight-binary | 2 |" in md


@pytest.mark.fast
def test_a_tree_over_the_formulas_syntax_fits_in_sample_and_is_timed_on_held_out_families():
    """u-right (an until chain) is fast with direct, visit (eventualities) with direct-tight:
    a one-split tree on the formula's U count picks the faster on every instance (closes the
    whole gap in sample); fitted without a family it knows only the other family's encoding,
    which is the slow one on the held-out family (closes less than nothing)."""
    rows = []
    for k in (1, 2, 3):
        for fam, text, fast in (("u-right", " U ".join(f'"A{i}"' for i in range(k + 1)), "direct"),
                                ("visit", " & ".join(f'F "A{i}"' for i in range(1, k + 1)), "direct-tight")):
            for enc in ("direct", "direct-tight"):
                r = _row(f"{fam}-k{k}-feasible-fixed-N{5 + k}", enc, 1.0 if enc == fast else 5.0)
                rows.append({**r, "formula": text, "horizon": 5 + k})
    df = pd.DataFrame(rows)
    m = selector.matrix(df, selector.candidates(df))
    res = selector.tree_measure(df, m, depth=1, min_leaf=2)
    assert res["trees"]["fixed"][0] in ("U", "U_per_subformula", "F", "F_per_subformula")
    assert res["in_sample_closed"] == pytest.approx(1.0)
    assert res["held_out_closed"] < 0
    text = selector.render_trees(res)
    assert "closes 1.00 of the gap" in text and "fitted without each family" in text
    # one encoding: no gap to close, said as such (not "no families in the case names", as before)
    one = df[df["encoding"] == "direct"]
    res = selector.tree_measure(one, selector.matrix(one, ("direct",)), depth=1, min_leaf=2)
    text = selector.render_trees(res)
    assert "no families" not in text and text.count("no gap between SBS and VBS") == 2
    assert res["held_out_time"] == pytest.approx(res["sbs_time"])


@pytest.mark.fast
def test_auto_fit_names_a_formula_cell_spot_cannot_parse_before_printing_anything(tmp_path, capsys):
    from footstep_ltl.cli import main
    rows = [{**_row(f"visit-k{k}-feasible-fixed-N6", enc, 1.0 + k), "formula": 'F "A1"', "horizon": 6}
            for k in (1, 2) for enc in ("direct", "direct-tight")]
    for bad in ("F ((", None):
        rows[0]["formula"] = bad
        table = tmp_path / "t.csv"
        pd.DataFrame(rows).to_csv(table, index=False)
        assert main(["auto-fit", str(table)]) == 2
        out, err = capsys.readouterr()
        assert out == "" and err.count("\n") == 1 and "visit-k1-feasible-fixed-N6" in err


@pytest.mark.fast
def test_auto_fit_joins_tables_of_the_same_instances_and_prints_the_drift(tmp_path, capsys):
    """``auto-fit A B``: each encoding from the first table that ran it (B's direct rows, slower
    than A's, only move the drift line), a lever's rows in B (direct+hull) not pooled with
    direct's, only (instance, seed) pairs every encoding ran; a case that is another instance in
    B (its digest differs) is refused in one line."""
    from footstep_ltl.cli import main
    from footstep_ltl.encodings.footstep import DEFAULT_FORMULATION
    a, b = [], []
    for i, case in enumerate(("c1", "c2", "c3")):
        a += [_row(case, "direct", 1.0 + i), _row(case, "product", 3.0, states=4)]
        b += [_row(case, "direct", 2.0 * (1.0 + i) + 1.0), _row(case, "lnf", 0.5)]
        b.append({**_row(case, "direct", 100.0), "formulation": DEFAULT_FORMULATION + "+hull"})
    for r in a + b:
        r["formulation"] = r["formulation"] if r["formulation"] != "tight" else DEFAULT_FORMULATION
        r["instance_digest"] = "d-" + r["case"]
    b = [r for r in b if not (r["case"] == "c3" and r["encoding"] == "lnf")]  # c3: lnf never ran
    ta, tb = tmp_path / "a.csv", tmp_path / "b.csv"
    pd.DataFrame(a).to_csv(ta, index=False)
    pd.DataFrame(b).to_csv(tb, index=False)
    df, drift = selector.joined([("a", pd.DataFrame(a)), ("b", pd.DataFrame(b))])
    assert sorted(set(df["case"])) == ["c1", "c2"] and set(df["encoding"]) == {"direct", "product", "lnf"}
    assert sorted(df[df["encoding"] == "direct"]["solve_seconds"]) == [1.0, 2.0]  # A's, not B's or the hull's
    g = shifted_geomean([2.0, 3.0, 4.0], 0.0)  # A's times + 1 s; B's are twice that, less the shift
    assert len(drift) == 1 and drift[0]["encoding"] == "direct" and drift[0]["runs"] == 3
    assert drift[0]["ratio"] == pytest.approx((2 * g - 1) / (g - 1))
    assert main(["auto-fit", str(ta), str(tb)]) == 0
    out = capsys.readouterr().out
    assert f"[drift] direct: {tb} / {ta} = {(2 * g - 1) / (g - 1):.3f}" in out and "2 instances" in out and "lnf 0.500" in out
    other = tmp_path / "other.csv"
    pd.DataFrame([{**r, "instance_digest": "x"} for r in b]).to_csv(other, index=False)
    assert main(["auto-fit", str(ta), str(other)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "case c1 is another instance" in err
    elsewhere = tmp_path / "elsewhere.csv"  # another table's instances: nothing to join
    pd.DataFrame([{**r, "case": "z" + r["case"]} for r in b]).to_csv(elsewhere, index=False)
    assert main(["auto-fit", str(ta), str(elsewhere)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no instance in common" in err
    # one table whose direct rows ran in two formulations, neither the default: refused
    two = tmp_path / "two.csv"
    pd.DataFrame([_row("c1", "direct", 1.0), {**_row("c1", "direct", 2.0), "formulation": "paper"}]).to_csv(two, index=False)
    assert main(["auto-fit", str(two)]) == 2
    assert "ran in several formulations" in capsys.readouterr().err


@pytest.mark.fast
def test_auto_fit_times_its_trees_on_a_held_out_table(tmp_path, capsys):
    """``auto-fit A --held-out C``: the trees fitted on A (here one leaf, direct, the fastest
    on A) timed on C's runs, where direct-tight is the single best; beside them the shipped
    trees on C. A table without formulas has no trees to time: one line, exit 2."""
    from footstep_ltl.cli import main

    def table(fast, path):
        rows = []
        for i, f in enumerate(("F R1", "F R1 & F R2", "R1 U R2")):
            for enc in selector.STUDY_ENCODINGS:
                r = _row(f"c{i}", enc, 1.0 if enc == fast else 3.0 + i, states=3)
                rows.append({**r, "formula": f, "horizon": 6, "heading": "free"})
        pd.DataFrame(rows).to_csv(path, index=False)
        return path
    a, c = table("direct", tmp_path / "a.csv"), table("direct-tight", tmp_path / "c.csv")
    assert main(["auto-fit", str(a), "--held-out", str(c)]) == 0
    line = capsys.readouterr().out.strip().splitlines()[-1]
    want = shifted_geomean([3.0, 4.0, 5.0], 1.0)  # C's direct: what the tree fitted on A chooses
    assert line.startswith(f"[trees timed on {c}, 3 instances] refitted {want:.3f}"), line
    assert "SBS direct-tight 1.000" in line
    bare = tmp_path / "bare.csv"
    pd.read_csv(a).drop(columns=["formula"]).to_csv(bare, index=False)
    assert main(["auto-fit", str(bare), "--held-out", str(c)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no trees to time" in err
