"""Automaton product encodings: the DFA's run unrolled over the N positions as a flow.

Variables: z[k, q] (the run is in state q after reading position k) and, for each usable
transition, w[k, q, R] (at position k the run leaves q on letter R, to delta(q, R)). Rows:

    sum_R w[0, q0, R] = 1                             the run starts in the initial state
    sum_R w[k, q, R] = z[k-1, q]          (k >= 1)    flow conservation
    z[k, q'] = sum_{delta(q, R) = q'} w[k, q, R]       the run enters q'
    sum_q w[k, q, R] = H[R, k]                         a transition on R carries flow iff H[R, k] = 1
    z[N-1, q] only for accepting q                     the run ends accepting

Only (k, q) pairs on some accepting run of the unrolled automaton get variables: q reachable
from q0 in k + 1 letters and accepting reachable from q in N - 1 - k letters (a purely
automaton-side pruning that removes no accepting run).
"""
from __future__ import annotations

from ..encodings.base import Encoding
from ..encodings.model import Expr, sum_exprs
from .translate import DEFAULT_TIME_LIMIT, translate


def unrolled_states(dfa, N: int) -> list[set[int]]:
    """Z_k: states the run can be in after position k on an accepting run of length N."""
    if dfa.empty:
        return [set() for _ in range(N)]
    fwd = []
    cur = {dfa.init}
    for k in range(N):
        cur = {dfa.delta[(q, a)] for q in cur for a in dfa.letters if (q, a) in dfa.delta}
        fwd.append(cur)
    bwd = [set() for _ in range(N)]
    bwd[N - 1] = set(dfa.accepting)
    for k in range(N - 2, -1, -1):
        bwd[k] = {q for q in range(dfa.n_states)
                  if any(dfa.delta.get((q, a)) in bwd[k + 1] for a in dfa.letters)}
    return [f & b for f, b in zip(fwd, bwd)]


class ProductEncoding(Encoding):
    """``product``: the DFA run as binary flow variables coupled to H."""

    name = "product"
    group = "automaton"
    binary = True

    def encode(self, fm, formula, translate_time_limit=DEFAULT_TIME_LIMIT, **options) -> dict:
        m, N = fm.model, fm.N
        letters = tuple(fm.scenario.region_names)
        dfa = translate(formula, letters, time_limit=translate_time_limit)
        Z = unrolled_states(dfa, N)
        vt = "B" if self.binary else "C"
        z = {(k, q): m.add_var(f"z[{k},{q}]", vt, 0.0, 1.0, self.group) for k in range(N) for q in sorted(Z[k])}
        prev = {dfa.init: Expr.constant(1.0)}
        for k in range(N):
            w = {}
            for q in prev:
                for a in letters:
                    t = dfa.delta.get((q, a))
                    if t is not None and t in Z[k]:
                        w[(q, a)] = m.add_var(f"w[{k},{q},{a}]", vt, 0.0, 1.0, self.group)
            for q, zq in prev.items():
                m.eq(sum_exprs(v for (p, _), v in w.items() if p == q), zq, f"flow_out[{k},{q}]")
            for q in sorted(Z[k]):
                m.eq(z[(k, q)], sum_exprs(v for (p, a), v in w.items() if dfa.delta[(p, a)] == q),
                     f"flow_in[{k},{q}]")
            for a in letters:
                m.eq(sum_exprs(v for (p, b), v in w.items() if b == a), fm.atom(a, k), f"couple[{k},{a}]")
            prev = {q: z[(k, q)] for q in sorted(Z[k])}
        if not prev:  # no accepting run of length N: the flow cannot start
            m.eq(Expr.constant(0.0), 1.0, "no_accepting_run")
        return {"automaton_states": dfa.n_states, "automaton_transitions": dfa.n_transitions,
                "translate_seconds": dfa.translate_seconds, "spot_states": dfa.spot_states}


class ProductRelaxedEncoding(ProductEncoding):
    """``product-relaxed``: the same rows with z and w continuous in [0, 1].

    Exact: with H integral and one-hot, the coupling row leaves flow only on the one letter
    R* with H[R*, k] = 1, and a deterministic automaton sends all of z[k-1, q] along the single
    transition delta(q, R*); from z[-1] = e_{q0} the flow is integral at every position.
    """

    name = "product-relaxed"
    binary = False
