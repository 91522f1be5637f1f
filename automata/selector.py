"""``auto``: an encoding chosen per instance, before any solve, by a rule fitted on the
encoding study (the suite ``encoding-study``) by the harness's ``selector`` module.

The rule reads what is known before solving: the formula's size (Spot's length and distinct
subformulas), and the minimal DFA's size when Spot translates the formula within
``PROBE_SECONDS`` (the translation is cached, so a product encoding chosen afterwards reuses
it; its time is the row's translation time whatever is chosen)::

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
#: the rule's parameters per base model (the scenario's ``heading``), from
#: ``footstep-ltl auto-fit results/encoding-study.csv`` (236 instances; shifted geometric mean
#: total time, a translation reused from Spot's cache charged what it cost). Under the fixed
#: heading no rule of the grid beats ``direct`` alone (1.083 s). Under the full model the best
#: rule fitted on all instances (product-relaxed when the minimal DFA has at most one state per
#: distinct subformula, after a 0.5 s probe) gives 2.494 s against direct's 2.567 s, but fitted
#: on ten families and timed on the eleventh, family by family, it gives 2.782 s: it does not
#: carry over to formulas it was not fitted on, and ``direct`` does. So both models use
#: ``direct`` without translating. A model not named here gets the module's defaults above
RULES: dict[str, dict] = {
    "fixed": {"probe_seconds": 0.0, "fallback": "direct"},
    "free": {"probe_seconds": 0.0, "fallback": "direct"},
}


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

    def encode(self, fm, formula, translate_time_limit=None, semantics="ltlf", **options) -> dict:
        subformulas = fl.size(str(formula))["formula_subformulas"]
        letters = fl.alphabet(fm.scenario.region_names, formula)
        rule = rule_for(fm.scenario.heading)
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
        choice, reason = choose(subformulas, sizes, **{**rule, "probe_seconds": budget})
        facts = ENCODINGS[choice]().encode(fm, formula, translate_time_limit=translate_time_limit,
                                           semantics=semantics, **options) or {}
        facts.update(auto_choice=choice, auto_reason=reason, translate_seconds=probe_secs,
                     translate_wall_seconds=probe_wall, translation_cached=cached)
        if sizes is not None:
            facts.update(automaton_states=sizes["states"], automaton_transitions=sizes["transitions"])
        return facts
