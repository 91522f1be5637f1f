"""The formula layer: LTLf formulas over region propositions, parsed and represented by Spot.

Semantics (finite traces, Spot's LTLf conventions): a trace is a list of region names, one
per footstep; position k is footstep k+1 and exactly one region proposition holds there.
``X`` is weak next (true at the last position), ``X[!]`` strong next (false there); the
bounded forms ``G[a:b]``, ``F[a:b]``, ``X[n]`` are expanded by Spot's parser.
"""
from __future__ import annotations

from functools import lru_cache

import spot

from .errors import InputError

#: Spot operator kinds that this project encodes (everything in LTL; no SERE operators).
SUPPORTED = {"tt", "ff", "ap", "Not", "And", "Or", "Implies", "Equiv", "Xor",
             "X", "strong_X", "U", "R", "W", "M", "F", "G"}


def parse(text: str, propositions: list[str] | None = None, where: str = "formula") -> spot.formula:
    """Parse ``text`` with Spot; refuse SERE operators and propositions not in ``propositions``."""
    try:
        f = spot.formula(text)
    except SyntaxError as exc:
        first = str(exc).strip().splitlines()
        detail = " ".join(line.strip() for line in first[1:3]) if len(first) > 1 else first[0]
        raise InputError(f"{where}: cannot parse {text!r}: {detail}") from None
    bad = sorted({sub.kindstr() for sub in subformulas(f)} - SUPPORTED)
    if bad:
        raise InputError(f"{where}: {text!r} uses unsupported operator(s) {', '.join(bad)}"
                         " (only LTL operators, no SERE)")
    if propositions is not None:
        unknown = sorted(set(atoms(f)) - set(propositions))
        if unknown:
            raise InputError(f"{where}: proposition(s) {', '.join(unknown)} name no region"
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


def holds(f: spot.formula, trace: list[str]) -> bool:
    """Does the finite trace satisfy ``f`` at position 0?  A direct recursive LTLf evaluator.

    Independent of every encoding and of Spot's automata: it is one of the two checks applied
    to every reported plan.
    """
    n = len(trace)
    if n == 0:
        raise ValueError("LTLf traces are non-empty")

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
            return trace[k] == g.ap_name()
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
