"""The pattern catalogue: every formula against an expansion of the catalogue's template written
out by hand, the example traces through both trace checkers, and each pattern's stated
meaning under ltlf and stutter against every short trace."""
import itertools

import pytest
import spot

from footstep_ltl import formula as fl
from footstep_ltl.automata.translate import translate
from footstep_ltl.patterns import FAMILIES, PATTERNS, Mission, quote
from footstep_ltl.verify import spot_accepts

# -- the templates, expanded by hand for n = 2 and n = 3 (locations a, b, c; condition p) ------
ORD2 = "GF(a & F b) & (!b U a) & G(b -> X(!b U a)) & G(a -> X(!a U b))"
ORD3 = ("GF(a & F(b & F c)) & (!b U a) & (!c U b) & G(b -> X(!b U a)) & G(c -> X(!c U b))"
        " & G(a -> X(!a U c))")
AT_LEAST = {2: "F(a & F(!a & F a))", 3: "F(a & F(!a & F(a & F(!a & F a))))",
            4: "F(a & F(!a & F(a & F(!a & F(a & F(!a & F a))))))"}
EXPANDED = {
    "visit": {2: "F a & F b", 3: "F a & F b & F c"},
    "sequenced-visit": {2: "F(a & F b)", 3: "F(a & F(b & F c))"},
    "ordered-visit": {2: "F(a & F b) & (!b U a)", 3: "F(a & F(b & F c)) & (!b U a) & (!c U b)"},
    "strict-ordered-visit": {
        2: "F(a & F b) & (!b U a) & (!a U (a & X(!a U b)))",
        3: "F(a & F(b & F c)) & (!b U a) & (!c U b) & (!a U (a & X(!a U b))) & (!b U (b & X(!b U c)))"},
    "fair-visit": {2: "F a & F b & G(a -> X(!a W b)) & G(b -> X(!b W a))",
                   3: "F a & F b & F c & G(a -> X(!a W b)) & G(b -> X(!b W c)) & G(c -> X(!c W a))"},
    "patrolling": {2: "GF a & GF b", 3: "GF a & GF b & GF c"},
    "sequenced-patrolling": {2: "GF(a & F b)", 3: "GF(a & F(b & F c))"},
    "ordered-patrolling": {2: ORD2, 3: ORD3},
    "strict-ordered-patrolling": {
        2: ORD2 + " & G(a -> X(!a U b)) & G(b -> X(!b U a))",
        3: ORD3 + " & G(a -> X(!a U b)) & G(b -> X(!b U c)) & G(c -> X(!c U a))"},
    "fair-patrolling": {2: "GF a & GF b & G(a -> X(!a W b)) & G(b -> X(!b W a))",
                        3: "GF a & GF b & GF c & G(a -> X(!a W b)) & G(b -> X(!b W c)) & G(c -> X(!c W a))"},
    "past-avoidance": {2: "(!a & !b) U p", 3: "(!a & !b & !c) U p"},
    "global-avoidance": {2: "G !a & G !b", 3: "G !a & G !b & G !c"},
    "future-avoidance": {2: "G(p -> X G(!a & !b))", 3: "G(p -> X G(!a & !b & !c))"},
    # the restricted avoidances take one location; n is the count
    "lower-restricted-avoidance": {2: AT_LEAST[2], 3: AT_LEAST[3]},
    "exact-restricted-avoidance": {2: f"{AT_LEAST[2]} & !{AT_LEAST[3]}", 3: f"{AT_LEAST[3]} & !{AT_LEAST[4]}"},
    "upper-restricted-avoidance": {2: f"!{AT_LEAST[3]}", 3: f"!{AT_LEAST[4]}"},
    # the one-reaction triggers: a region reaction (2) and a foot reaction (3)
    "instantaneous-reaction": {2: "G(p -> a)", 3: "G(p -> left)"},
    "delayed-reaction": {2: "G(p -> F a)", 3: "G(p -> F left)"},
    "prompt-reaction": {2: "G(p -> X a)", 3: "G(p -> X left)"},
    "bound-reaction": {2: "G(p <-> a)", 3: "G(p <-> left)"},
    "bound-delay": {2: "G(p <-> X a)", 3: "G(p <-> X left)"},
    "reaction-chain": {2: "G(p -> F(a & F b))", 3: "G(p -> F(a & F(b & F c)))"},
    "wait": {2: "a U p", 3: "a U left"},
}


def _instance(name: str, n: int) -> Mission:
    cls = PATTERNS[name]
    if cls.times:
        return Mission(name, ("a",), None, n)
    if cls.arity == (1, 1):
        return Mission(name, ("a",) if n == 2 or name == "wait" else ("left",),
                       "left" if name == "wait" and n == 3 else "p")
    return Mission(name, ("a", "b", "c")[:n], "p" if cls.condition else None)


def test_every_pattern_has_its_expansions():
    assert set(EXPANDED) == set(PATTERNS)


@pytest.mark.parametrize("name", list(PATTERNS))
@pytest.mark.parametrize("n", [2, 3])
def test_formula_is_the_template(name, n):
    """LTLf equivalence (Spot's from_ltlf translations) and infinite-word equivalence."""
    got, want = spot.formula(_instance(name, n).formula()), spot.formula(EXPANDED[name][n])
    assert spot.are_equivalent(spot.from_ltlf(got), spot.from_ltlf(want)), (str(got), str(want))
    assert spot.are_equivalent(got, want), (str(got), str(want))


def test_catalogue_is_complete_and_described():
    assert len(PATTERNS) >= 15
    assert {c.family for c in PATTERNS.values()} == set(FAMILIES)
    for cls in PATTERNS.values():
        assert cls.intent and cls.template and set(cls.meaning) == set(fl.SEMANTICS), cls.name
        verdicts = {v for _, a, b, _ in cls.examples for v in (a, b)}
        assert verdicts == {True, False}, f"{cls.name} needs a satisfying and a violating example"


def test_atoms_are_quoted_so_operator_names_stay_atoms():
    m = Mission("ordered-visit", ("X", "FR4"))
    assert m.formula() == 'F("X" & F "FR4") & ((!"FR4") U "X")'
    assert fl.atoms(spot.formula(m.formula())) == ["FR4", "X"]


# -- the examples, through both trace checkers -----------------------------------------------
LETTERS = ("l1", "l2", "l3", "c", "o")
EXAMPLES = [(cls.name, ex) for cls in PATTERNS.values() for ex in cls.examples]


@pytest.mark.parametrize("name, example", EXAMPLES, ids=[f"{n}:{e[0]}" for n, e in EXAMPLES])
def test_example_traces(name, example):
    trace, verdicts = example[0].split(), dict(zip(fl.SEMANTICS, example[1:3]))
    cls = PATTERNS[name]
    m = Mission(name, example[3], "c" if cls.condition else None, 2 if cls.times else None)
    f = spot.formula(m.formula())
    letters = fl.alphabet(LETTERS, f)
    for semantics, expected in verdicts.items():
        assert fl.holds(f, trace, semantics=semantics) is expected, semantics
        assert spot_accepts(f, fl.word(trace, None, letters), letters, semantics, None) is expected, semantics


def test_feet_as_reactions_through_both_checkers():
    f = spot.formula(Mission("instantaneous-reaction", ("left",), "R2").formula())
    letters = fl.alphabet(["R1", "R2"], f)
    for trace, feet, expected in ((["R1", "R1", "R2"], ["left", "right", "left"], True),
                                  (["R1", "R2", "R2"], ["left", "right", "left"], False)):
        assert fl.holds(f, trace, feet) is expected
        assert spot_accepts(f, fl.word(trace, feet, letters), letters, "ltlf", None) is expected


# -- each pattern's stated meaning, on every trace up to length 4 -----------------------------
def _first(t, x):
    return t.index(x) if x in t else None


def _subsequence(ls, t) -> bool:
    it = iter(t)
    return all(loc in it for loc in ls)


def _entries(t, loc) -> int:
    return sum(1 for k, x in enumerate(t) if x == loc and (k == 0 or t[k - 1] != loc))


def _ordered(ls, t) -> bool:
    return _subsequence(ls, t) and all(ls[i + 1] not in t[:_first(t, ls[i])] for i in range(len(ls) - 1))


def _strict(ls, t) -> bool:
    def once(i):
        j = _first(t, ls[i])
        return next(x for x in t[j + 1:] if x in (ls[i], ls[i + 1])) == ls[i + 1]
    return _ordered(ls, t) and all(once(i) for i in range(len(ls) - 1))


def _fair(ls, t, stutter) -> bool:
    def between(i):
        at = [k for k, x in enumerate(t) if x == ls[i]]
        return all(ls[(i + 1) % len(ls)] in t[j + 1:k] for j, k in zip(at, at[1:]))
    return (all(loc in t for loc in ls) and all(between(i) for i in range(len(ls)))
            and not (stutter and t[-1] in ls))


def _delay(t, stutter) -> bool:
    ok = all((t[j] == "c") == (t[j + 1] == "l1") for j in range(len(t) - 1))
    return ok and (t[-1] not in ("c", "l1") if stutter else t[-1] == "c")


L2 = ["l1", "l2"]
#: pattern -> (locations, meaning as a predicate on (trace, stutter)), condition c, count 2
MEANING = {
    "visit": (L2, lambda t, s: all(loc in t for loc in L2)),
    "sequenced-visit": (L2, lambda t, s: _subsequence(L2, t)),
    "ordered-visit": (L2, lambda t, s: _ordered(L2, t)),
    "strict-ordered-visit": (L2, lambda t, s: _strict(L2, t)),
    "fair-visit": (L2, lambda t, s: _fair(L2, t, s)),
    "past-avoidance": (L2, lambda t, s: "c" in t and not set(L2) & set(t[:t.index("c")])),
    "global-avoidance": (L2, lambda t, s: not set(L2) & set(t)),
    "future-avoidance": (L2, lambda t, s: "c" not in t or not set(L2) & set(t[t.index("c") + 1:])),
    "lower-restricted-avoidance": (["l1"], lambda t, s: _entries(t, "l1") >= 2),
    "exact-restricted-avoidance": (["l1"], lambda t, s: _entries(t, "l1") == 2),
    "upper-restricted-avoidance": (["l1"], lambda t, s: _entries(t, "l1") <= 2),
    "instantaneous-reaction": (["l1"], lambda t, s: "c" not in t),
    "delayed-reaction": (["l1"], lambda t, s: all("l1" in t[j:] for j, x in enumerate(t) if x == "c")),
    "prompt-reaction": (["l1"], lambda t, s: all(t[j + 1] == "l1" for j in range(len(t) - 1) if t[j] == "c")
                        and not (s and t[-1] == "c")),
    "bound-reaction": (["l1"], lambda t, s: not {"c", "l1"} & set(t)),
    "bound-delay": (["l1"], _delay),
    "reaction-chain": (L2, lambda t, s: all(_subsequence(L2, t[j:]) for j, x in enumerate(t) if x == "c")),
    "wait": (["l1"], lambda t, s: "c" in t and set(t[:t.index("c")]) <= {"l1"}),
}
PATROLLING = [n for n, c in PATTERNS.items() if c.family == "patrolling"]
for _name in PATROLLING:  # one location: end in it; two: no trace at all
    MEANING[_name] = (["l1"], lambda t, s: t[-1] == "l1")
    MEANING[_name + "/2"] = (L2, lambda t, s: False)
WORDS = [list(w) for n in range(1, 5) for w in itertools.product(("l1", "l2", "c", "o"), repeat=n)]


def test_every_pattern_has_a_stated_meaning_under_test():
    assert {k.split("/")[0] for k in MEANING} == set(PATTERNS)


@pytest.mark.parametrize("key", list(MEANING))
@pytest.mark.parametrize("semantics", fl.SEMANTICS)
def test_meaning_on_every_short_trace(key, semantics):
    """The stated meaning against the recursive evaluator and the product encodings' automaton."""
    name, (ls, meaning) = key.split("/")[0], MEANING[key]
    cls = PATTERNS[name]
    f = spot.formula(Mission(name, tuple(ls), "c" if cls.condition else None, 2 if cls.times else None).formula())
    aut = translate(f, ("l1", "l2", "c", "o"), time_limit=None, semantics=semantics)
    for w in WORDS:
        expected = meaning(w, semantics == "stutter")
        assert fl.holds(f, w, semantics=semantics) is expected, w
        assert aut.run(w) is expected, w
