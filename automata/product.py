"""Automaton product encodings: the DFA's run unrolled over the N positions as a flow.

Variables: z[k, q] (the run is in state q after reading position k) and, for each usable
transition, w[k, q, R] (at position k the run leaves q on letter R, to delta(q, R)). Rows:

    sum_R w[0, q0, R] = 1                             the run starts in the initial state
    sum_R w[k, q, R] = z[k-1, q]          (k >= 1)    flow conservation
    z[k, q'] = sum_{delta(q, R) = q'} w[k, q, R]       the run enters q'
    sum_q w[k, q, R] = H[R, k]                         a transition on R carries flow iff H[R, k] = 1
    z[N-1, q] only for accepting q                     the run ends accepting

With foot propositions in the formula the letters are (region, foot) pairs and a second
coupling row per foot ties the flow to that foot's indicator (LL/RL or the alternation).

Only (k, q) pairs on some accepting run of the unrolled automaton get variables: q reachable
from q0 in k + 1 letters and accepting reachable from q in N - 1 - k letters (a purely
automaton-side pruning that removes no accepting run).
"""
from __future__ import annotations

from .. import formula as fl
from ..encodings.base import ENCODINGS, Encoding
from ..encodings.model import Expr, sum_exprs
from ..limits import DEFAULT_TRANSLATE_LIMIT
from .translate import translate


def unrolled_states(aut, N: int) -> list[set[int]]:
    """Z_k: states the run can be in after position k on an accepting run of length N (the
    last transition must satisfy the automaton's final condition, which may depend on the
    last letter under stutter semantics)."""
    if aut.empty:
        return [set() for _ in range(N)]
    fwd, cur = [], {aut.init}
    for k in range(N):
        cur = {t for q in cur for a in aut.letters for t in aut.succ(q, a)}
        fwd.append(cur)
    bwd = [set() for _ in range(N)]
    bwd[N - 1] = {q for q in fwd[N - 1] if any(aut.final_ok(q, a) for a in aut.letters)}
    for k in range(N - 2, -1, -1):
        bwd[k] = {q for q in range(aut.n_states)
                  if any(t in bwd[k + 1] and (k + 1 < N - 1 or aut.final_ok(t, a))
                         for a in aut.letters for t in aut.succ(q, a))}
    return [f & b for f, b in zip(fwd, bwd)]


def unrolled_automaton(fm, formula, translate_time_limit, semantics):
    """(letters, Spot's automaton over them, Z_k per position) of ``formula`` on ``fm``: the
    automaton side every product encoding starts from."""
    letters = fl.alphabet(fm.scenario.region_names, formula)
    aut = translate(formula, letters, time_limit=translate_time_limit, semantics=semantics)
    return letters, aut, unrolled_states(aut, fm.N)


def automaton_facts(aut) -> dict:
    """The translation's facts for the tables (sizes, time, cache hit, determinism)."""
    return {"automaton_states": aut.n_states, "automaton_transitions": aut.n_transitions,
            "translate_seconds": aut.translate_seconds, "spot_states": aut.spot_states,
            "translation_cached": aut.info.get("cached", False),
            "translate_wall_seconds": aut.info.get("wall_seconds", 0.0),
            "deterministic": aut.deterministic}


@ENCODINGS.register
class ProductEncoding(Encoding):
    """``product``: the automaton's run as binary flow variables coupled to H."""

    name = "product"
    group = "automaton"
    binary = True

    def encode(self, fm, formula, translate_time_limit=DEFAULT_TRANSLATE_LIMIT, semantics="ltlf",
               **options) -> dict:
        m, N = fm.model, fm.N
        letters, aut, Z = unrolled_automaton(fm, formula, translate_time_limit, semantics)
        # a relaxed flow is exact only when the automaton is deterministic
        vt = "B" if (self.binary or not aut.deterministic) else "C"
        z = {(k, q): m.add_var(f"z[{k},{q}]", vt, 0.0, 1.0, self.group) for k in range(N) for q in sorted(Z[k])}
        prev = {aut.init: Expr.constant(1.0)}
        for k in range(N):
            w = {}
            for q in prev:
                for a in letters:
                    for t in aut.succ(q, a):
                        if t in Z[k] and (k < N - 1 or aut.final_ok(t, a)):
                            w[(q, a, t)] = m.add_var(f"w[{k},{q},{'&'.join(a)},{t}]", vt, 0.0, 1.0, self.group)
            for q, zq in prev.items():
                m.eq(sum_exprs(v for (p, _, _), v in w.items() if p == q), zq, f"flow_out[{k},{q}]")
            for q in sorted(Z[k]):
                m.eq(z[(k, q)], sum_exprs(v for (_, _, t), v in w.items() if t == q), f"flow_in[{k},{q}]")
            # coupling: the flow on letters with region R is H[R, k] (and with foot F, F's indicator)
            for r in fm.scenario.region_names:
                m.eq(sum_exprs(v for (_, a, _), v in w.items() if a[0] == r), fm.atom(r, k), f"couple[{k},{r}]")
            if len(letters[0]) == 2:
                for ft in fl.FEET:
                    m.eq(sum_exprs(v for (_, a, _), v in w.items() if a[1] == ft), fm.atom(ft, k),
                         f"couple[{k},{ft}]")
            prev = {q: z[(k, q)] for q in sorted(Z[k])}
        if not prev:  # no accepting run of length N: the flow cannot start
            m.eq(Expr.constant(0.0), 1.0, "no_accepting_run")
        return automaton_facts(aut)
