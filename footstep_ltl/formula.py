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

from collections import Counter
from functools import lru_cache
import re

import spot

from .errors import InputError

#: Spot operator kinds that this project encodes (everything in LTL; no SERE operators).
SEMANTICS = ("ltlf", "stutter")
FEET = ("left", "right")

SUPPORTED = {"tt", "ff", "ap", "Not", "And", "Or", "Implies", "Equiv", "Xor",
             "X", "strong_X", "U", "R", "W", "M", "F", "G"}


#: documented limits of a formula (README "Semantics"): longer, deeper or larger ones are refused
MAX_FORMULA_CHARS = 10_000
MAX_FORMULA_DEPTH = 100
MAX_FORMULA_NODES = 1_000
MAX_RANGE_BOUND = 200
#: names Spot reads as operators or constants when they stand alone
RESERVED = {"true", "false", "TRUE", "FALSE", "True", "False", "X", "F", "G", "U", "R", "W", "M", "V",
            "xor", "implies", "equiv", "not", "and", "or"} | set(FEET)
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_OPERATORS = re.compile(r"[FGX]+")
_TOKEN = re.compile(r'"[^"]*"|[A-Za-z_][A-Za-z0-9_]*|\[\s*(\d+)\s*:\s*(\d*)\s*!?\s*\]|\[\s*!?\s*(\d+)\s*!?\s*\]|[{}]')


def proposition_problem(name) -> str:
    """Why ``name`` cannot be a region proposition ('' when it can): it must be an ASCII
    name that Spot reads as exactly that one atom (``FR4`` is ``F R4``, ``X`` an operator,
    ``TRUE`` a constant), not a foot, and not start with ``__`` (Spot's ``from_ltlf`` and this
    project use such names internally)."""
    if not isinstance(name, str) or not _NAME.fullmatch(name) or len(name) > 64:
        return "must be 1 to 64 ASCII letters, digits or _, not starting with a digit"
    if name in RESERVED or name.startswith("__"):
        return "is reserved (an operator, a constant, a foot or an internal name)"
    try:
        f = spot.formula(name)
    except SyntaxError:
        return "is not read by Spot as a proposition"
    if f.kind() != spot.op_ap or f.ap_name() != name:
        return f"is read by Spot as {str(f)!r}, not as one proposition"
    return ""


def parse(text: str, propositions: list[str] | None = None, where: str | None = "formula",
          param: str | None = None) -> spot.formula:
    """Parse ``text`` with Spot; refuse what Spot would read leniently or as something else
    (a parse diagnostic, a SERE, an empty or over-long range, a name that is neither an
    operator nor a proposition), formulas beyond the size limits, and propositions not in
    ``propositions``. The InputError's message starts with ``where`` (when given) and carries
    ``param``."""
    def refuse(message):
        return InputError(f"{where}: {message}" if where else message, param)

    if not isinstance(text, str) or not text.strip():
        raise refuse("empty formula")
    if len(text) > MAX_FORMULA_CHARS:
        raise refuse(f"the formula has {len(text)} characters, more than {MAX_FORMULA_CHARS}")
    shown = text if len(text) <= 80 else text[:80] + "..."
    names, quoted = _check_tokens(text, shown, refuse)
    res = spot.parse_infix_psl(text)
    if res.errors or res.f is None:
        try:
            spot.formula(text)
            detail = "Spot reports a parse error"
        except SyntaxError as exc:
            lines = str(exc).strip().splitlines()
            detail = " ".join(line.strip() for line in lines[1:3]) if len(lines) > 1 else lines[0]
        raise refuse(f"cannot parse {shown!r}: {detail}")
    f = res.f
    again = spot.parse_infix_psl(quoted)
    if again.errors or again.f != f:  # e.g. F R4 R1 is F(R4 R 1), FR4 is F R4
        raise refuse(f"Spot does not read {shown!r} as written (with every name a proposition it "
                     f"would be {quoted[:80]!r}); put spaces or parentheses between operators and names")
    _check_size(f, shown, refuse)
    bad = sorted({sub.kindstr() for sub in subformulas(f)} - SUPPORTED)
    if bad:
        raise refuse(f"{shown!r} uses unsupported operator(s) {', '.join(bad)} (only LTL operators, no SERE)")
    if propositions is not None:
        unknown = sorted((names | set(atoms(f))) - set(propositions))
        if unknown:
            raise refuse(f"{', '.join(unknown)} is neither an operator nor a proposition of the map"
                         f" (regions: {', '.join(p for p in propositions if p not in FEET)}); "
                         f"write operators apart from names (F R4, not FR4)")
    return f


def _check_tokens(text: str, shown: str, refuse) -> tuple[set[str], str]:
    """(the names the text spells outside operators, the text with every such name quoted);
    refuses SEREs, empty ranges and ranges beyond MAX_RANGE_BOUND."""
    names = set()

    def visit(m):
        tok = m.group(0)
        if tok in "{}":
            raise refuse(f"{shown!r}: braces are SERE syntax; the planner's language is LTL")
        if tok.startswith("["):
            nums = [int(g) for g in m.groups() if g]
            if any(v > MAX_RANGE_BOUND for v in nums):
                raise refuse(f"{shown!r}: range {tok} goes beyond {MAX_RANGE_BOUND}")
            if m.group(1) and m.group(2) and int(m.group(1)) > int(m.group(2)):
                raise refuse(f"{shown!r}: empty range {tok} (its start is after its end)")
            return tok
        if not tok.startswith('"') and (tok in RESERVED - set(FEET) or _OPERATORS.fullmatch(tok)):
            return tok  # an operator, a constant, or a run of unary operators such as GF
        name = tok[1:-1] if tok.startswith('"') else tok
        names.add(name)
        return f'"{name}"'

    return names, _TOKEN.sub(visit, text)


def _check_size(f: spot.formula, shown: str, refuse) -> None:
    """Refuse formulas with more than MAX_FORMULA_NODES distinct subformulas or deeper than
    MAX_FORMULA_DEPTH (iteratively: a deep formula must not exhaust Python's stack)."""
    depth, stack, n = {}, [(f, False)], 0
    while stack:
        g, expanded = stack.pop()
        key = str(g)
        if expanded:
            depth[key] = 1 + max((depth.get(str(c), 0) for c in g), default=0)
            if depth[key] > MAX_FORMULA_DEPTH:
                raise refuse(f"{shown!r} is nested {depth[key]} deep, more than {MAX_FORMULA_DEPTH}")
            continue
        if key in depth:
            continue
        n += 1
        if n > MAX_FORMULA_NODES:
            raise refuse(f"{shown!r} has more than {MAX_FORMULA_NODES} distinct subformulas")
        depth[key] = 0
        stack.append((g, True))
        stack.extend((c, False) for c in g)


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
        kind, name, ch = nodes[key]
        if kind == "tt":
            return True
        if kind == "ff":
            return False
        if kind == "ap":
            return name in props[k]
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

    root, nodes = _tree(f)
    return sat(root, 0)


#: formula text -> its tree, for :func:`holds` (which checks many traces against one formula)
_TREES: dict[str, dict[str, tuple]] = {}


def _tree(f: spot.formula) -> tuple[str, dict[str, tuple]]:
    """(the key of f, {key: (kind, atom name or None, children's keys)} for every node)."""
    root = str(f)
    tree = _TREES.get(root)
    if tree is None:
        tree = {str(g): (g.kindstr(), g.ap_name() if g.kindstr() == "ap" else None,
                         tuple(str(c) for c in g)) for g in subformulas(f)}
        if len(_TREES) >= 1024:
            _TREES.clear()
        _TREES[root] = tree
    return root, tree


_BINARY = {"Implies": "->", "Equiv": "<->", "Xor": "xor", "U": "U", "R": "R", "W": "W", "M": "M"}
_UNARY = {"Not": "!", "X": "X ", "strong_X": "X[!] ", "F": "F ", "G": "G "}


def to_text(f: spot.formula) -> str:
    """The formula in Spot syntax with operators set apart from names (Spot itself prints
    F(R4) as ``FR4``, which :func:`parse` refuses as ambiguous): parse(to_text(f)) == f."""
    kind = f.kindstr()
    if kind in ("tt", "ff"):
        return "true" if kind == "tt" else "false"
    if kind == "ap":
        return f.ap_name()

    def sub(g):
        t = to_text(g)
        return t if g.kindstr() in ("tt", "ff", "ap") else f"({t})"

    ch = list(f)
    if kind in _UNARY:
        return _UNARY[kind] + sub(ch[0])
    if kind in ("And", "Or"):
        return (" & " if kind == "And" else " | ").join(sub(c) for c in ch)
    if kind in _BINARY:
        return f"{sub(ch[0])} {_BINARY[kind]} {sub(ch[1])}"
    raise ValueError(f"unsupported operator {kind}")


def _kinds(f) -> dict:
    """The formula's DAG: its distinct subformulas (Spot shares equal ones), id -> kind."""
    seen = {}

    def visit(g):
        seen[g.id()] = g.kindstr()
        return False
    f.traverse(visit)
    return seen


def size(text: str) -> dict:
    """Spot's size of a formula: ``spot.length`` and the number of distinct subformulas (the
    nodes of its DAG, atoms included; Spot shares equal subformulas)."""
    f = spot.formula(text)
    return {"formula_length": spot.length(f), "formula_subformulas": len(_kinds(f))}


def operator_counts(text: str) -> dict:
    """Per operator kind (Spot's ``kindstr``: ``F``, ``U``, ``And``, ``Not``, ``ap``, ...), the
    number of distinct subformulas of that kind in the formula's DAG."""
    return dict(Counter(_kinds(spot.formula(text)).values()))
