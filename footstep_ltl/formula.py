"""The formula layer: LTLf formulas over region propositions, parsed and represented by Spot.

Semantics (finite traces, Spot's LTLf conventions): a trace is a list of region names, one
per footstep; position k is footstep k+1 and exactly one region proposition holds there (and
exactly one of the foot propositions ``left``, ``right``). ``X`` is weak next (true at the last
position), ``X[!]`` strong next (false there); the bounded forms ``G[a:b]``, ``F[a:b]``,
``X[n]`` are expanded by Spot's parser.

``semantics="stutter"``: the plan's last stance is held forever, so the trace stands for the
infinite word t_0 ... t_{N-1} t_{N-1} t_{N-1} ... and every operator has its ordinary
infinite-word meaning (X at the end looks at the repeated last letter; X and X[!] coincide).
"""
from __future__ import annotations

from functools import lru_cache

import spot

from .errors import InputError

#: Spot operator kinds that this project encodes (everything in LTL; no SERE operators).
SEMANTICS = ("ltlf", "stutter")
FEET = ("left", "right")

SUPPORTED = {"tt", "ff", "ap", "Not", "And", "Or", "Implies", "Equiv", "Xor",
             "X", "strong_X", "U", "R", "W", "M", "F", "G"}


def parse(text: str, propositions: list[str] | None = None, where: str | None = "formula",
          param: str | None = None) -> spot.formula:
    """Parse ``text`` with Spot; refuse SERE operators and propositions not in ``propositions``.
    The InputError's message starts with ``where`` (when given) and carries ``param``."""
    def refuse(message):
        return InputError(f"{where}: {message}" if where else message, param)

    try:
        f = spot.formula(text)
    except SyntaxError as exc:
        first = str(exc).strip().splitlines()
        detail = " ".join(line.strip() for line in first[1:3]) if len(first) > 1 else first[0]
        raise refuse(f"cannot parse {text!r}: {detail}") from None
    bad = sorted({sub.kindstr() for sub in subformulas(f)} - SUPPORTED)
    if bad:
        raise refuse(f"{text!r} uses unsupported operator(s) {', '.join(bad)} (only LTL operators, no SERE)")
    if propositions is not None:
        unknown = sorted(set(atoms(f)) - set(propositions))
        if unknown:
            raise refuse(f"proposition(s) {', '.join(unknown)} name no region"
                         f" (regions: {', '.join(propositions)})")
    return f


def subformulas(f: spot.formula):
    """Every node of the formula tree, once each (Spot hash-conses equal subformulas)."""
    seen, stack = set(), [f]
    while stack:
        g = stack.pop()
        key = str(g)
        if key in seen:
            continue
        seen.add(key)
        yield g
        stack.extend(g)


def atoms(f: spot.formula) -> list[str]:
    return sorted({g.ap_name() for g in subformulas(f) if g.kindstr() == "ap"})


def uses_feet(f: spot.formula) -> bool:
    return bool(set(atoms(f)) & set(FEET))


def alphabet(regions, f: spot.formula) -> tuple[tuple[str, ...], ...]:
    """The planner's letters for f, each the tuple of propositions true at a position: one
    region, and one foot when f mentions a foot."""
    if uses_feet(f):
        return tuple((r, ft) for r in regions for ft in FEET)
    return tuple((r,) for r in regions)


def word(trace, feet, letters) -> list[tuple[str, ...]]:
    """The plan's word over ``letters`` (region, plus foot when the letters carry feet)."""
    with_feet = len(letters[0]) == 2
    return [(r, ft) if with_feet else (r,) for r, ft in zip(trace, feet or [None] * len(trace))]


def holds(f: spot.formula, trace: list, feet: list | None = None, semantics: str = "ltlf") -> bool:
    """Does the trace satisfy ``f`` at position 0?  A direct recursive evaluator over Spot's
    formula tree, for finite traces (``ltlf``) or the stuttered infinite word (``stutter``).

    Independent of every encoding and of Spot's automata: it is one of the two checks applied
    to every reported plan. Under ``stutter`` positions past the end equal the last one, so the
    ranges k..n-1 below already cover the infinite suffix; only X changes (its successor at the
    end is the end itself).
    """
    n = len(trace)
    if n == 0:
        raise ValueError("traces are non-empty")
    if semantics not in SEMANTICS:
        raise ValueError(f"unknown semantics {semantics!r}")
    stutter = semantics == "stutter"
    props = [{trace[k]} | ({feet[k]} if feet else set()) for k in range(n)]

    @lru_cache(maxsize=None)
    def sat(key: str, k: int) -> bool:
        g = nodes[key]
        kind = g.kindstr()
        ch = [str(c) for c in g]
        if kind == "tt":
            return True
        if kind == "ff":
            return False
        if kind == "ap":
            return g.ap_name() in props[k]
        if kind == "Not":
            return not sat(ch[0], k)
        if kind == "And":
            return all(sat(c, k) for c in ch)
        if kind == "Or":
            return any(sat(c, k) for c in ch)
        if kind == "Implies":
            return (not sat(ch[0], k)) or sat(ch[1], k)
        if kind == "Equiv":
            return sat(ch[0], k) == sat(ch[1], k)
        if kind == "Xor":
            return sat(ch[0], k) != sat(ch[1], k)
        if kind in ("X", "strong_X") and stutter:
            return sat(ch[0], min(k + 1, n - 1))
        if kind == "X":
            return k == n - 1 or sat(ch[0], k + 1)
        if kind == "strong_X":
            return k < n - 1 and sat(ch[0], k + 1)
        if kind == "F":
            return any(sat(ch[0], i) for i in range(k, n))
        if kind == "G":
            return all(sat(ch[0], i) for i in range(k, n))
        if kind == "U":  # exists j >= k: b at j and a on [k, j)
            return any(sat(ch[1], j) and all(sat(ch[0], i) for i in range(k, j)) for j in range(k, n))
        if kind == "M":  # b U (a & b)
            return any(sat(ch[0], j) and sat(ch[1], j) and all(sat(ch[1], i) for i in range(k, j))
                       for j in range(k, n))
        if kind == "W":  # a U b  or  G a
            return sat_u(ch[0], ch[1], k) or all(sat(ch[0], i) for i in range(k, n))
        if kind == "R":  # b W (a & b)
            return (all(sat(ch[1], i) for i in range(k, n))
                    or any(sat(ch[0], j) and sat(ch[1], j) and all(sat(ch[1], i) for i in range(k, j))
                           for j in range(k, n)))
        raise ValueError(f"unsupported operator {kind}")

    def sat_u(a: str, b: str, k: int) -> bool:
        return any(sat(b, j) and all(sat(a, i) for i in range(k, j)) for j in range(k, n))

    nodes = {str(g): g for g in subformulas(f)}
    return sat(str(f), 0)
