"""Formula -> automaton over the planner's real alphabet, tabulated.

LTLf (default): a minimal DFA. Spot 2.13 (``spottl``) has no direct LTLf-to-DFA call in
Python; this takes the route Spot documents for LTLf on its command line (``ltlfilt
--from-ltlf``, then ``autfilt --to-finite``): ``from_ltlf`` with a private alive
proposition (a user proposition named ``alive`` would be removed), ``translate(..., 'buchi',
'deterministic', 'sbacc')``, ``to_finite`` (the tests check minimality and agreement with
the evaluator of ``formula.holds``). Spot's determinism is a preference: when its automaton
is nondeterministic over the letters (``G(R4 -> F(R5 & F R6))`` with the one-letter
constraint is one case), Spot's ``minimize_wdba`` makes it deterministic (the language is an
obligation, so its minimal weak deterministic automaton exists). The formula is conjoined with G(the letter is valid)
before translating, then each state's successor is tabulated for every valid letter (one
region proposition true, and one foot when the formula mentions feet; the others false) and
states that are unreachable or cannot reach acceptance are dropped.

Stutter semantics: Spot's Büchi automaton (state-based acceptance, deterministic when Spot
finds one) for the formula itself; a run that has read the plan ends well in state q after the
last letter a iff a^omega is accepted from q (an accepting state on an a-cycle reachable from q
by a-transitions), precomputed per (state, letter).

Translation runs in a forked process with a time limit: some formulas take seconds in Spot
(one random formula took 7.4 s here, for a 2-state DFA).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
import time

from ..limits import DEFAULT_TRANSLATE_LIMIT
from ..timelimit import with_time_limit

ALIVE = "__alive"
#: the translating process's address space may grow by this many bytes (Spot's automata for
#: large conjunctions can take gigabytes); past it the translation fails as a limit
MEMORY_LIMIT = 2 * 1024 ** 3


Letter = tuple  # the propositions true at one position, e.g. ("R1",) or ("R1", "left")


@dataclass
class DFA:
    """A trimmed DFA over letters: states 0..n-1, partial transition table, LTLf acceptance."""

    letters: tuple[Letter, ...]
    init: int
    n_states: int
    accepting: frozenset[int]
    delta: dict[tuple[int, Letter], int]
    translate_seconds: float = 0.0
    spot_states: int = 0  # states of Spot's automaton before tabulation and trimming
    empty: bool = False   # no word over the real alphabet is accepted
    formula: str = ""
    info: dict = field(default_factory=dict)
    deterministic = True

    @property
    def n_transitions(self) -> int:
        return len(self.delta)

    def succ(self, q: int, a: Letter) -> list[int]:
        t = self.delta.get((q, a))
        return [] if t is None else [t]

    def final_ok(self, q: int, a: Letter) -> bool:
        """May a run end in q after reading its last letter a?"""
        return q in self.accepting

    def run(self, word) -> bool:
        """Does the DFA accept the non-empty word (a list of letters)?"""
        if self.empty or not word:
            return False
        q = self.init
        for a in word:
            q = self.delta.get((q, _letter(a)))
            if q is None:
                return False
        return q in self.accepting


@dataclass
class StutterAutomaton:
    """Spot's Büchi automaton tabulated over the letters, with stutter acceptance per
    (state, last letter); transitions may be nondeterministic."""

    letters: tuple[Letter, ...]
    init: int
    n_states: int
    delta: dict[tuple[int, Letter], tuple[int, ...]]
    stutter_accepting: frozenset[tuple[int, Letter]]
    deterministic: bool
    translate_seconds: float = 0.0
    spot_states: int = 0
    empty: bool = False
    formula: str = ""
    info: dict = field(default_factory=dict)

    @property
    def n_transitions(self) -> int:
        return sum(len(v) for v in self.delta.values())

    def succ(self, q: int, a: Letter) -> list[int]:
        return list(self.delta.get((q, a), ()))

    def final_ok(self, q: int, a: Letter) -> bool:
        return (q, a) in self.stutter_accepting

    def run(self, word) -> bool:
        """Is word + (last letter)^omega accepted?"""
        if self.empty or not word:
            return False
        cur = {self.init}
        for a in word:
            cur = {t for q in cur for t in self.succ(q, _letter(a))}
        return any(self.final_ok(q, _letter(word[-1])) for q in cur)


def _letter(a) -> Letter:
    return (a,) if isinstance(a, str) else tuple(a)


def _props(letters) -> list[str]:
    return sorted({p for a in letters for p in a})


def cube(a: Letter, props) -> str:
    """The letter as a conjunction over every proposition (true ones plain, others negated)."""
    return " & ".join(p if p in a else f"!{p}" for p in props)


def valid_letters(letters) -> str:
    """G(the position carries one of the letters): exactly one region (and one foot)."""
    props = _props(letters)
    return "G(" + " | ".join(f"({cube(a, props)})" for a in letters) + ")"


def _tabulate(aut, letters):
    import spot
    from spot import buddy

    d = aut.get_dict()
    props = _props(letters)
    cubes = {a: spot.formula_to_bdd(spot.formula(cube(a, props)), d, aut) for a in letters}
    table: dict[tuple[int, Letter], list[int]] = {}
    for s in range(aut.num_states()):
        for e in aut.out(s):
            for a, c in cubes.items():
                if (e.cond & c) != buddy.bddfalse:
                    table.setdefault((s, a), []).append(e.dst)
    return table


def _translate_now(text: str, letters: tuple[Letter, ...], semantics: str = "ltlf"):
    import spot

    t0 = time.process_time()
    f = spot.formula(f"({text}) & {valid_letters(letters)}")
    if semantics == "stutter":
        return _stutter_now(f, letters, t0, text)
    aut = spot.translate(spot.from_ltlf(f, ALIVE), "buchi", "deterministic", "sbacc")
    if not spot.is_deterministic(aut):
        # Spot's preference for determinism is no guarantee (the one-letter constraint can
        # defeat it). The language of from_ltlf (a finite word, then never alive) is an
        # obligation, so Spot's minimal weak deterministic Buchi automaton recognises it.
        aut = spot.minimize_wdba(aut)
    fin = spot.to_finite(aut, ALIVE)
    n = fin.num_states()
    tab = _tabulate(fin, letters)
    if any(len(set(v)) > 1 for v in tab.values()):  # pragma: no cover - guarded by the above
        raise RuntimeError(f"Spot gave a nondeterministic automaton for {short(text)}")
    table = {k: v[0] for k, v in tab.items()}
    accepting = {s for s in range(n) if fin.state_is_accepting(s)}
    init = fin.get_init_state_number()
    secs = time.process_time() - t0
    return _trim(letters, init, n, accepting, table, secs, n, text)


def _coreachable(accepting, table) -> set:
    """States from which an accepting state can be reached."""
    co = set(accepting)
    changed = True
    while changed:
        changed = False
        for (s, a), t in table.items():
            if t in co and s not in co:
                co.add(s)
                changed = True
    return co


def _stutter_now(f, letters, t0, text) -> StutterAutomaton:
    import spot

    aut = spot.translate(f, "buchi", "deterministic", "sbacc")
    n = aut.num_states()
    table = {k: tuple(sorted(set(v))) for k, v in _tabulate(aut, letters).items()}
    acc = {s for s in range(n) if aut.state_is_accepting(s)}
    good = set()
    for a in letters:
        # states on an a-cycle through an accepting state, then everything that reaches one by a
        def a_reach(q):
            seen, stack = set(), [q]
            while stack:
                for t in table.get((stack.pop(), a), ()):
                    if t not in seen:
                        seen.add(t)
                        stack.append(t)
            return seen
        cyc = {s for s in acc if s in a_reach(s)}
        for q in range(n):
            if q in cyc or a_reach(q) & cyc:
                good.add((q, a))
    det = all(len(v) <= 1 for v in table.values())
    return StutterAutomaton(tuple(letters), aut.get_init_state_number(), n, table, frozenset(good),
                            det, time.process_time() - t0, n, not good, text)


def _trim(letters, init, n, accepting, table, secs, spot_states, text) -> DFA:
    """Keep states reachable from init and co-reachable to acceptance; renumber (init first)."""
    fwd, stack = {init}, [init]
    while stack:
        s = stack.pop()
        for a in letters:
            t = table.get((s, a))
            if t is not None and t not in fwd:
                fwd.add(t)
                stack.append(t)
    co = _coreachable(accepting, table)
    keep = [s for s in sorted(fwd & co, key=lambda s: (s != init, s))]
    if init not in co:
        return DFA(tuple(letters), 0, 1, frozenset(), {}, secs, spot_states, True, text)
    ren = {s: i for i, s in enumerate(keep)}
    delta = {(ren[s], a): ren[t] for (s, a), t in table.items() if s in ren and t in ren}
    return DFA(tuple(letters), 0, len(keep), frozenset(ren[s] for s in accepting if s in ren),
               delta, secs, spot_states, False, text)


def short(text: str, n: int = 80) -> str:
    """A formula for a message: Spot's expansions of bounded operators can be huge."""
    return repr(text) if len(text) <= n else repr(text[:n]) + f" (+{len(text) - n} characters)"


_CACHE: dict[tuple, object] = {}


def translate(formula, letters, time_limit: float | None = DEFAULT_TRANSLATE_LIMIT, semantics: str = "ltlf"):
    """The tabulated automaton of ``formula`` over ``letters`` (region names, or tuples of the
    propositions true at a position): a trimmed minimal DFA for ``ltlf``, a
    :class:`StutterAutomaton` for ``stutter``. Raises TranslationTimeout."""
    text = str(formula)
    letters = tuple(_letter(a) for a in letters)
    key = (text, letters, semantics)
    if key in _CACHE:  # a cache hit spends no translation time, and says so
        return replace(_CACHE[key], translate_seconds=0.0,
                       info={**_CACHE[key].info, "cached": True, "wall_seconds": 0.0})
    t0 = time.perf_counter()
    dfa = with_time_limit(_translate_now, (text, letters, semantics), time_limit,
                          f"translating {short(text)}", memory_limit=MEMORY_LIMIT)
    dfa.info.update(wall_seconds=time.perf_counter() - t0, cached=False)
    _CACHE[key] = dfa
    return dfa
