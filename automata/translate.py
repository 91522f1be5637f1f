"""LTLf formula -> minimal deterministic finite automaton over the planner's real alphabet.

Spot 2.13 (``spottl``): ``from_ltlf`` with a private alive proposition, ``translate(...,
'buchi', 'deterministic', 'sbacc')``, ``to_finite`` (the sequence verified in spot-notes.md).
The formula is conjoined with G(exactly one region) before translating, then each state's
successor is tabulated for every valid letter (one region proposition true, the others false)
and states that are unreachable or cannot reach acceptance are dropped. Translation runs in a
forked process with a time limit: some formulas take seconds in Spot.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import multiprocessing as mp
import time

from ..errors import TranslationTimeout

ALIVE = "__alive"
DEFAULT_TIME_LIMIT = 60.0


@dataclass
class DFA:
    """A trimmed DFA over letters (region names): states 0..n-1, partial transition table."""

    letters: tuple[str, ...]
    init: int
    n_states: int
    accepting: frozenset[int]
    delta: dict[tuple[int, str], int]
    translate_seconds: float = 0.0
    spot_states: int = 0  # states of Spot's automaton before tabulation and trimming
    empty: bool = False   # no word over the real alphabet is accepted
    formula: str = ""
    info: dict = field(default_factory=dict)

    @property
    def n_transitions(self) -> int:
        return len(self.delta)

    def run(self, word) -> bool:
        """Does the DFA accept the non-empty word (a list of letters)?"""
        if self.empty or not word:
            return False
        q = self.init
        for a in word:
            q = self.delta.get((q, a))
            if q is None:
                return False
        return q in self.accepting


def exactly_one(props) -> str:
    props = list(props)
    terms = []
    for p in props:
        terms.append("(" + " & ".join([p] + [f"!{o}" for o in props if o != p]) + ")")
    return "G(" + " | ".join(terms) + ")"


def _translate_now(text: str, letters: tuple[str, ...]) -> DFA:
    import spot
    from spot import buddy

    t0 = time.process_time()
    f = spot.formula(f"({text}) & {exactly_one(letters)}")
    aut = spot.translate(spot.from_ltlf(f, ALIVE), "buchi", "deterministic", "sbacc")
    fin = spot.to_finite(aut, ALIVE)
    d = fin.get_dict()
    cubes = {}
    for a in letters:
        cube = " & ".join([a] + [f"!{o}" for o in letters if o != a])
        cubes[a] = spot.formula_to_bdd(spot.formula(cube), d, fin)
    n = fin.num_states()
    table: dict[tuple[int, str], int] = {}
    for s in range(n):
        for e in fin.out(s):
            for a, cube in cubes.items():
                if (e.cond & cube) != buddy.bddfalse:
                    table[(s, a)] = e.dst
    accepting = {s for s in range(n) if fin.state_is_accepting(s)}
    init = fin.get_init_state_number()
    secs = time.process_time() - t0
    return _trim(letters, init, n, accepting, table, secs, n, text)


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
    co = set(accepting)
    changed = True
    while changed:
        changed = False
        for (s, a), t in table.items():
            if t in co and s not in co:
                co.add(s)
                changed = True
    keep = [s for s in sorted(fwd & co, key=lambda s: (s != init, s))]
    if init not in co:
        return DFA(tuple(letters), 0, 1, frozenset(), {}, secs, spot_states, True, text)
    ren = {s: i for i, s in enumerate(keep)}
    delta = {(ren[s], a): ren[t] for (s, a), t in table.items() if s in ren and t in ren}
    return DFA(tuple(letters), 0, len(keep), frozenset(ren[s] for s in accepting if s in ren),
               delta, secs, spot_states, False, text)


def _child(conn, text, letters):
    try:
        conn.send(("ok", _translate_now(text, letters)))
    except Exception as exc:  # pragma: no cover - reported to the parent
        conn.send(("error", f"{exc.__class__.__name__}: {exc}"))
    finally:
        conn.close()


_CACHE: dict[tuple[str, tuple[str, ...]], DFA] = {}


def translate(formula, letters, time_limit: float | None = DEFAULT_TIME_LIMIT) -> DFA:
    """The trimmed minimal DFA of ``formula`` over ``letters``; raises TranslationTimeout."""
    text = str(formula)
    letters = tuple(letters)
    key = (text, letters)
    if key in _CACHE:
        return _CACHE[key]
    if time_limit is None:
        dfa = _translate_now(text, letters)
    else:
        ctx = mp.get_context("fork")
        parent, child = ctx.Pipe(duplex=False)
        t0 = time.perf_counter()
        proc = ctx.Process(target=_child, args=(child, text, letters), daemon=True)
        proc.start()
        child.close()
        if not parent.poll(time_limit):
            proc.kill()
            proc.join()
            raise TranslationTimeout(f"Spot did not translate {text!r} within {time_limit:g} s")
        tag, payload = parent.recv()
        proc.join()
        if tag != "ok":
            raise RuntimeError(f"translation of {text!r} failed: {payload}")
        dfa = payload
        dfa.info["wall_seconds"] = time.perf_counter() - t0
    _CACHE[key] = dfa
    return dfa
