"""Formula families with a size parameter k, over a map's regions in walking order.

Each family is ``F(k, locations) -> formula text``. ``locations`` are the 2k + 2 regions of a
two-lane stepping-stone map (the ``families`` suite generator) in walking order:
``[B0, A0, B1, A1, ..., Bk, Ak]``, column i being the stones Bi (left lane) and Ai (right
lane), the start's left foot on B0 and its right foot on A0. With alternating feet a plan
walks the zig-zag B0, A0, B1, A1, ... (the left foot on the B lane, the right on the A lane).

From Spot's parametric families (``spot.gen.ltl_pattern``, the families of Spot's own
benchmarks; its atoms renamed onto regions):

* ``u-right``: ``p1 U (p2 U (... U p(k+1)))`` over the zig-zag's first k + 1 stones;
* ``u-left``: ``((p1 U p2) U ...) U p(k+1)``, the same stones;
* ``tv-uu``: Tabakov and Vardi's ``G(p1 -> (p1 U (p2 & (p2 U (p3 & ...)))))``, the same;
* ``ccj-alpha``: ``F(p1 & F(p2 & ... F pk)) & F(q1 & F(q2 & ... F qk))`` (Cichon, Czubak
  and Jasinski), p the A lane's stones 1..k and q the B lane's: two sequences at once.

The three chains take k + 1 stones (Spot's size k + 1 for u-right and u-left, k for tv-uu,
whose size-n formula has n + 1 atoms) so that each has k stones beyond the start (with k they
would hold at the start for k = 1). Spot's ``and-f`` family, ``F p1 & ... & F pk``, is the
catalogue's visit below, and is counted once. Left out, because with one region per footstep
they are trivial or unsatisfiable under ``ltlf`` whatever the map: ``or-g`` (``G p`` holds
only for the start's region, which two start feet on two stones never satisfy), ``gh-r``,
``and-gf``, ``or-fg`` (``G F p`` and ``F G p`` both mean "the last footstep is in p", so
conjunctions over two regions are unsatisfiable), ``r-left``/``r-right`` (``p R q`` with p, q
exclusive is ``G q``), ``ccj-beta`` (its weak ``X`` chain holds at the plan's end whatever
the region), ``kr-n``, ``kv-psi`` (their mutual-exclusion constraints and ``G c`` tails fix
most positions to a few regions).

From the pattern catalogue (:mod:`footstep_ltl.patterns`), over the A lane's stones 1..k:
``visit``, ``sequenced-visit``, ``ordered-visit``, ``strict-ordered-visit``, ``fair-visit``,
``lower-restricted-entries`` (the entry-counting variant of lower-restricted avoidance: stone
A1 entered at least k times; the published template counts footsteps, which k footsteps in a
row meet), and ``window``, a bounded
window ``G[2:2+k] (B1 | A1)``: in column 1 from footstep 3 to footstep k + 3. The patrolling
patterns are left out: over two or more locations they are unsatisfiable under both
semantics (see :mod:`footstep_ltl.patterns`).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from ..errors import InputError
from ..patterns import Mission
from ..formula import size  # noqa: F401  (the families' sizes; re-exported)

#: the footstep (0-based) at which the ``window`` family's window opens
WINDOW_START = 2


@dataclass(frozen=True)
class Family:
    name: str
    source: str            # "spot:<ltl_pattern name>" or "catalogue:<pattern>" or "project"
    make: Callable[[int, list], str]

    def formula(self, k: int, locations) -> str:
        if isinstance(k, bool) or not isinstance(k, int) or k < 1:
            raise InputError(f"formula family {self.name}: k must be an integer >= 1, got {k!r}")
        if len(locations) < 2 * k + 2:
            raise InputError(f"formula family {self.name}: k = {k} needs 2k + 2 = {2 * k + 2} "
                             f"regions, got {len(locations)}")
        return self.make(k, list(locations))


def lanes(locations) -> tuple[list, list]:
    """The A lane (right foot) and the B lane (left foot), column 0 first."""
    return locations[1::2], locations[0::2]


def _spot(pattern: str, n: int, rename: dict) -> str:
    """Spot's family ``pattern`` of size n with its atoms renamed (a dict old -> new), every
    atom double-quoted (so that ``F A1`` is not printed ``FA1``, which would be one atom)."""
    import spot
    import spot.gen as sg
    f = sg.ltl_pattern(getattr(sg, pattern), n)

    def sub(g):  # an atom named "@R" is printed quoted, "@R"; the "@" is then dropped
        if g.is_leaf() and g.kind() == spot.op_ap:
            return spot.formula.ap("@" + rename[g.ap_name()])
        return g.map(sub)
    return str(sub(f)).replace('"@', '"')


def _chain(pattern: str, shift: int):
    """Spot's family of size k + shift, which has k + 1 atoms p1..p(k+1)."""
    def make(k, locs):
        return _spot(pattern, k + shift, {f"p{i + 1}": locs[i] for i in range(k + 1)})
    return make


def _ccj(k, locs):
    a, b = lanes(locs)
    return _spot("LTL_CCJ_ALPHA", k, {**{f"p{i}": a[i] for i in range(1, k + 1)},
                                      **{f"q{i}": b[i] for i in range(1, k + 1)}})


def _catalogue(pattern: str, times: bool = False):
    def make(k, locs):
        a, _ = lanes(locs)
        if times:
            return Mission(pattern, (a[1],), times=k).formula()
        return Mission(pattern, tuple(a[1:k + 1])).formula()
    return make


def _window(k, locs):
    a, b = lanes(locs)
    return f'G[{WINDOW_START}:{WINDOW_START + k}] ("{b[1]}" | "{a[1]}")'


FAMILIES = {f.name: f for f in (
    Family("u-right", "spot:LTL_U_RIGHT", _chain("LTL_U_RIGHT", 1)),
    Family("u-left", "spot:LTL_U_LEFT", _chain("LTL_U_LEFT", 1)),
    Family("tv-uu", "spot:LTL_TV_UU", _chain("LTL_TV_UU", 0)),
    Family("ccj-alpha", "spot:LTL_CCJ_ALPHA", _ccj),
    Family("visit", "catalogue:visit (= spot:LTL_AND_F)", _catalogue("visit")),
    Family("sequenced-visit", "catalogue:sequenced-visit", _catalogue("sequenced-visit")),
    Family("ordered-visit", "catalogue:ordered-visit", _catalogue("ordered-visit")),
    Family("strict-ordered-visit", "catalogue:strict-ordered-visit", _catalogue("strict-ordered-visit")),
    Family("fair-visit", "catalogue:fair-visit", _catalogue("fair-visit")),
    Family("restricted-avoidance", "catalogue variant:lower-restricted-entries", _catalogue(
        "lower-restricted-entries", times=True)),
    Family("window", "project: G[a:a+k]", _window),
)}


def family(name: str) -> Family:
    if name not in FAMILIES:
        raise InputError(f"unknown formula family {name!r} (choose from {', '.join(FAMILIES)})")
    return FAMILIES[name]


def measure(names=None, ks=range(1, 9), time_limit: float = 60.0) -> list[dict]:
    """For each family and k: the formula's size (Spot's length, distinct subformulas) and the
    automaton the product encodings use (the project's minimal DFA over the 2k + 2 regions
    of the ``families`` map, trimmed, :func:`footstep_ltl.automata.translate.translate`)."""
    from ..automata.translate import translate
    from ..errors import TranslationTimeout
    rows = []
    for name in names or FAMILIES:
        for k in ks:
            locs = [f"{lane}{i}" for i in range(k + 1) for lane in "BA"]
            text = family(name).formula(k, locs)
            row = {"family": name, "k": k, **size(text)}
            try:
                dfa = translate(text, locs, time_limit)
                row.update(automaton_states=dfa.n_states, automaton_transitions=dfa.n_transitions,
                           translate_seconds=round(dfa.translate_seconds, 3))
            except TranslationTimeout:
                row.update(automaton_states=None, automaton_transitions=None, translate_seconds=None)
            rows.append(row)
    return rows


if __name__ == "__main__":  # python -m footstep_ltl.bench.families: the size table
    import pandas as pd
    df = pd.DataFrame(measure())
    for col in ("formula_length", "formula_subformulas", "automaton_states"):
        print(f"\n{col}")
        print(df.pivot(index="family", columns="k", values=col).reindex(list(FAMILIES)).to_string())
