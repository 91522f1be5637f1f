"""``auto``: an encoding chosen per instance, before any solve, by a rule fitted on the
encoding study (the suite ``encoding-study``) by the harness's ``selector`` module.

The rule is a tree per base model (the scenario's ``heading``, :data:`TREES`) of two splits
over the formula's syntax, known before any solve (:func:`tree_features`: Spot's length and
distinct subformulas, the distinct subformulas of each operator in :data:`TREE_OPERATORS`
and each per distinct subformula, the horizon N). Each leaf names an encoding. A leaf that
names a product encoding is taken only when Spot translates the formula within
``PROBE_SECONDS`` (the translation is cached, so the product encoding reuses it); otherwise
the choice is :data:`TREE_FALLBACK`.

For a model without a tree, a threshold rule on the automaton's size applies
(:func:`choose`, the parameters of :data:`RULES`)::

    no automaton within PROBE_SECONDS            -> FALLBACK
    automaton's FEATURE <= PER_SUBFORMULA
                        x formula_subformulas     -> AUTOMATON_CHOICE
    otherwise                                     -> FALLBACK

FEATURE is the automaton's ``states`` or its ``transitions``: a product encoding adds
variables per (footstep, state) and per (footstep, transition), a direct one per (footstep,
subformula), so their ratio is the models' size ratio the rule weighs.

The row says what was chosen and why (``auto_choice``, ``auto_reason``). The chosen
encoding builds the model, so ``auto`` is exact whenever the encodings are.
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

from .. import formula as fl
from ..encodings.base import ENCODINGS, Encoding
from ..errors import TranslationTimeout
from .translate import translate

#: seconds of Spot's translation the rule may spend to learn the automaton's size (0: none,
#: the rule is then its fallback)
PROBE_SECONDS = 2.0
#: the automaton's size the rule reads: "states" or "transitions"
FEATURE = "states"
#: the automaton is small enough for a product encoding when its FEATURE is at most this many
#: per distinct subformula of the formula
PER_SUBFORMULA = 1.0
#: the encoding chosen for a small automaton, and otherwise
AUTOMATON_CHOICE = "product-relaxed"
FALLBACK = "direct-tight"
#: the threshold rule's parameters per base model, for a model without a tree in
#: :data:`TREES` (each model has one today). ``footstep-ltl auto-fit results/encoding-study.csv`` fits them
#: too: under the fixed heading no threshold rule beats ``direct`` alone; under the full model
#: the best (product-relaxed when the minimal DFA has at most one state per distinct
#: subformula, after a 0.5 s probe) closes 0.14 of the gap in sample and, fitted without a
#: family and timed on it, is slower than ``direct``. So a model without a tree uses ``direct``
#: without translating. A model not named here gets the module's defaults above
RULES: dict[str, dict] = {
    "fixed": {"probe_seconds": 0.0, "fallback": "direct"},
    "free": {"probe_seconds": 0.0, "fallback": "direct"},
}


#: the operators (Spot's ``kindstr``) whose distinct subformulas a tree counts
TREE_OPERATORS = ("F", "G", "U", "X", "Not", "And", "Or")
#: what a tree may split on (:func:`tree_features`)
TREE_FEATURES = ("formula_subformulas", "formula_length", "horizon", *TREE_OPERATORS,
                 *(f"{op}_per_subformula" for op in TREE_OPERATORS))
def _node(t, where: str):
    """A tree from its JSON form (lists) into tuples, checked: a node [feature, threshold,
    left, right] on a feature of TREE_FEATURES, a leaf ["leaf", encoding]."""
    if not isinstance(t, list) or not t:
        raise ValueError(f"{where}: a node is a list, not {t!r}")
    if t[0] == "leaf":
        if len(t) != 2 or not isinstance(t[1], str):
            raise ValueError(f"{where}: a leaf is [\"leaf\", ENCODING], not {t!r}")
        return ("leaf", t[1])
    if len(t) != 4 or t[0] not in TREE_FEATURES or not isinstance(t[1], (int, float)):
        raise ValueError(f"{where}: a node is [FEATURE, THRESHOLD, LEFT, RIGHT] on a feature of "
                         f"{', '.join(TREE_FEATURES)}, not {t[:2]!r}")
    return (t[0], float(t[1]), _node(t[2], where), _node(t[3], where))


def load_trees(path) -> dict[str, tuple]:
    """The trees of a JSON file written by ``auto-fit --write-trees``, per base model."""
    data = json.loads(Path(path).read_text())
    return {h: _node(t, f"{path}: trees.{h}") for h, t in data["trees"].items()}


def trees_json(trees: dict, tables: list, command: str) -> str:
    """The JSON form of ``trees`` (as :func:`load_trees` reads it), with the tables they were
    fitted on and each table's SHA-256 digest."""
    def node(t):
        return ["leaf", t[1]] if t[0] == "leaf" else [t[0], float(t[1]), node(t[2]), node(t[3])]
    digests = [hashlib.sha256(Path(p).read_bytes()).hexdigest() for p in tables]
    return json.dumps({"about": TREES_ABOUT, "trees": {h: node(t) for h, t in trees.items()},
                       "fitted_on": {"tables": [str(p) for p in tables], "sha256": digests, "command": command}},
                      indent=2) + "\n"


TREES_ABOUT = ("auto's trees per base model (the scenario's heading): a node is [feature, threshold, the "
               "tree where feature <= threshold, the tree where it is above], a leaf [\"leaf\", encoding]; "
               "written by footstep-ltl auto-fit --write-trees")
#: the shipped trees' file (package data), written by ``auto-fit --write-trees``
TREES_FILE = Path(__file__).with_name("auto_trees.json")
#: ``auto``'s trees per base model, read from :data:`TREES_FILE`: ``footstep-ltl auto-fit
#: results/encoding-study.csv`` (its line ``trees = ``; at least 8 of the study's instances per leaf). A node is (feature,
#: threshold, the tree where feature <= threshold, the tree where it is above), a leaf
#: ("leaf", encoding). Measured (shifted geometric mean total time; a product leaf charged as
#: auto runs it): on the study's instances 1.426 s against ``direct``'s 1.539 s and the virtual
#: best's 1.321 s (0.52 of the gap); timed on runs they were not fitted on (other seeds, SCIP's
#: settings r2: suites encoding-seeds and encoding-binary) 0.50 of the gap on the full model
#: and 0.40 of direct/direct-tight's on the fixed heading; on auto-holdout's 54 instances of
#: other maps, horizons and patterns, run beside the four encodings, 1.012 times the single
#: best (direct-tight) and 0.913 times ``direct``; fitted without a family and timed on it,
#: 0.994 times ``direct``
TREES: dict[str, tuple] = load_trees(TREES_FILE)
#: a tree's choice when its leaf names a product encoding and Spot's translation does not
#: finish within PROBE_SECONDS
TREE_FALLBACK = "direct"


def tree_features(text: str, horizon: int) -> dict:
    """The features a tree reads (:data:`TREE_FEATURES`) of a formula and horizon N."""
    counts, sz = fl.operator_counts(text), fl.size(text)
    out = {**sz, "horizon": float(horizon)}
    for op in TREE_OPERATORS:
        out[op] = float(counts.get(op, 0))
        out[f"{op}_per_subformula"] = out[op] / sz["formula_subformulas"]
    return out


def walk(tree, features: dict) -> tuple[str, str]:
    """(encoding, the path taken, in words) of ``tree`` on ``features``."""
    path = []
    while tree[0] != "leaf":
        f, thr, left, right = tree
        below = features[f] <= thr
        path.append(f"{f} {features[f]:.4g} {'<=' if below else '>'} {thr:.4g}")
        tree = left if below else right
    return tree[1], ", ".join(path) or "a tree of no split"


def rule_for(heading: str) -> dict:
    """The parameters of :func:`choose` for a scenario of this ``heading``."""
    return {"probe_seconds": PROBE_SECONDS, "per_subformula": PER_SUBFORMULA, "feature": FEATURE,
            "automaton_choice": AUTOMATON_CHOICE, "fallback": FALLBACK, **RULES.get(heading, {})}


def choose(formula_subformulas: int, automaton: dict | None, probe_seconds: float = PROBE_SECONDS,
           per_subformula: float = PER_SUBFORMULA, feature: str = FEATURE,
           automaton_choice: str = AUTOMATON_CHOICE, fallback: str = FALLBACK) -> tuple[str, str]:
    """(encoding, reason) by the rule of the module docstring; ``automaton`` is {"states": n,
    "transitions": m}, or None when the translation did not finish within the probe (or the
    rule has no probe)."""
    if probe_seconds <= 0:
        return fallback, f"the rule picks {fallback} without translating"
    if automaton is None:
        return fallback, f"no automaton within {probe_seconds:g} s"
    size = automaton[feature]
    limit = per_subformula * formula_subformulas
    rel = "<=" if size <= limit else ">"
    why = f"{size} automaton {feature} {rel} {per_subformula:g} x {formula_subformulas} subformulas"
    return (automaton_choice if size <= limit else fallback), why


@ENCODINGS.register
class AutoEncoding(Encoding):
    """``auto``: the encoding :func:`choose` picks for the instance builds the model."""

    name = "auto"
    group = "ltl"
    #: not in the default list of encodings: it repeats one of them
    default = False
    selector = True

    def encode(self, fm, formula, translate_time_limit=None, semantics="ltlf", **options) -> dict:
        features = tree_features(str(formula), fm.scenario.horizon)
        letters = fl.alphabet(fm.scenario.region_names, formula)
        tree = TREES.get(fm.scenario.heading)
        rule = rule_for(fm.scenario.heading)
        if tree is not None:
            leaf, reason = walk(tree, features)
            on_automaton = ENCODINGS[leaf].group == "automaton"
            probe = PROBE_SECONDS if on_automaton else 0.0
        else:
            probe = rule["probe_seconds"]
        budget = probe if translate_time_limit is None else min(probe, translate_time_limit)
        sizes, probe_secs, probe_wall, cached = None, 0.0, 0.0, False
        try:
            if budget > 0:
                aut = translate(formula, letters, time_limit=budget, semantics=semantics)
                sizes = {"states": aut.n_states, "transitions": aut.n_transitions}
                probe_secs, probe_wall = aut.translate_seconds, aut.info.get("wall_seconds", 0.0)
                cached = aut.info.get("cached", False)
        except TranslationTimeout:
            sizes, probe_secs, probe_wall, cached = None, budget, budget, False
        if tree is None:
            choice, reason = choose(features["formula_subformulas"], sizes, **{**rule, "probe_seconds": budget})
        elif on_automaton and sizes is None:
            choice, reason = TREE_FALLBACK, f"{reason}: {leaf}, but no automaton within {budget:g} s"
        else:
            choice, reason = leaf, f"{reason}: {leaf}"
        facts = ENCODINGS[choice]().encode(fm, formula, translate_time_limit=translate_time_limit,
                                           semantics=semantics, **options) or {}
        facts.update(auto_choice=choice, auto_reason=reason, translate_seconds=probe_secs,
                     translate_wall_seconds=probe_wall, translation_cached=cached)
        if sizes is not None:
            facts.update(automaton_states=sizes["states"], automaton_transitions=sizes["transitions"])
        return facts
