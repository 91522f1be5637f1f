"""The shared interface of every LTL encoding, the encoding registry, and the recursion the
direct encodings share.

An encoding is a class with a ``name`` and ``encode(fm, formula)``: given the footstep model
``fm`` (a :class:`~footstep_ltl.encodings.footstep.FootstepModel`) and a Spot formula, it adds
variables and rows to ``fm.model`` so that the model's feasible plans are exactly those whose
region trace satisfies the formula at position 0 (LTLf, Spot's conventions). It knows nothing
about solvers. It registers itself with ``@ENCODINGS.register`` from its own module, in this
package or in ``automata``; every command and default list of encodings reads the registry::

    @ENCODINGS.register
    class MyEncoding(DirectTightEncoding):
        name = "my-encoding"

The direct encodings give every subformula phi an indicator P_phi^k per position k, an affine
expression in the model's variables equal to 1 iff phi holds at k; atoms are H[R, k], negation
is 1 - P, constants fold. Subclasses choose how a conjunction, a disjunction and the base case
of a temporal operator become rows (the paper's big-M/small-m pairs, or convex hulls).
"""
from __future__ import annotations

from ..registry import Registry
from .model import Expr, sum_exprs

#: name -> encoding class, in registration order (this package's modules, then ``automata``'s)
#: every encoding: the direct ones (this package) and the automaton ones (``automata``),
#: whichever the caller imported first
ENCODINGS = Registry("encoding", providers=("footstep_ltl.encodings", "footstep_ltl.automata"))
#: the encoding ``solve`` and ``build`` use when none is named: the paper's direct encoding
DEFAULT_ENCODING = "direct"


class Encoding:
    """Base class: ``encode(fm, formula)`` fills ``fm.model`` and returns facts for the tables."""

    name = ""
    #: variable group of the encoding's own variables (counted as ``encoding_binaries``)
    group = "ltl"
    #: in the default list of encodings of compare, cross and bench (False for a selector,
    #: which repeats one of the others)
    default = True
    #: a selector (``auto``) picks another encoding's rows: the exact encodings are the others
    selector = False

    def encode(self, fm, formula, **options) -> dict:  # pragma: no cover - interface
        raise NotImplementedError


def _const(e: Expr) -> float | None:
    return e.const if e.is_constant() else None


class RecursiveEncoding(Encoding):
    """The paper's recursive construction over Spot's formula tree (shared by direct encodings).

    Temporal operators use their expansion laws with a base case at the last position N-1:

    * a U b = b | (a & X(a U b)),  base b        * F a = a | X F a,  base a
    * a R b = b & (a | X(a R b)),  base b        * G a = a & X G a,  base a
    * a W b = b | (a & X(a W b)),  base a | b    * a M b = b & (a | X(a M b)),  base a & b

    with one indicator vector T per temporal subformula; on a finite horizon the recursion is
    well founded (no circular reasoning), so the indicators are exact.
    """

    def conj(self, xs: list[Expr], name: str) -> Expr:  # pragma: no cover - interface
        raise NotImplementedError

    def disj(self, xs: list[Expr], name: str) -> Expr:  # pragma: no cover - interface
        raise NotImplementedError

    def base(self, x: Expr, name: str) -> Expr:
        """The base case T^{N-1} = x; the paper makes T^{N-1} a variable of its own."""
        return x

    # ---------------------------------------------------------------------------------
    def encode(self, fm, formula, semantics: str = "ltlf", **options) -> dict:
        """Under ``stutter`` semantics position N-1 is its own successor (the last stance held
        forever): X and X[!] at N-1 read N-1; the temporal operators' base cases at N-1 are the
        fixpoints of their expansion laws there (a U b: b, a R b: b, a W b: a | b, a M b: a & b,
        F a, G a: a), which are the same as on finite traces."""
        self.stutter = semantics == "stutter"
        self.fm, self.m, self.N = fm, fm.model, fm.N
        self.memo: dict[tuple[str, int], Expr] = {}
        self.ids: dict[str, int] = {}
        self.shortcuts: list[str] = []
        self.assert_at(formula, 0)
        return {"shortcuts": sorted(set(self.shortcuts))}

    def new_var(self, name: str, binary: bool) -> Expr:
        if binary:
            return self.m.binary(name, self.group)
        return self.m.add_var(name, "C", 0.0, 1.0, self.group)

    def sid(self, f) -> int:
        return self.ids.setdefault(str(f), len(self.ids))

    # folding helpers: constants never become variables ---------------------------------
    def AND(self, xs: list[Expr], name: str) -> Expr:
        if any(_const(x) == 0.0 for x in xs):
            return Expr.constant(0.0)
        xs = [x for x in xs if _const(x) != 1.0]
        if not xs:
            return Expr.constant(1.0)
        if len(xs) == 1:
            return xs[0]
        return self.conj(xs, name)

    def OR(self, xs: list[Expr], name: str) -> Expr:
        if any(_const(x) == 1.0 for x in xs):
            return Expr.constant(1.0)
        xs = [x for x in xs if _const(x) != 0.0]
        if not xs:
            return Expr.constant(0.0)
        if len(xs) == 1:
            return xs[0]
        return self.disj(xs, name)

    # indicators ----------------------------------------------------------------------
    def ind(self, f, k: int) -> Expr:
        """P_f^k: 1 iff f holds at position k."""
        key = (str(f), k)
        if key in self.memo:
            return self.memo[key]
        kind = f.kindstr()
        if kind in ("U", "R", "W", "M", "F", "G"):
            self._temporal(f, k)
            return self.memo[key]
        ch = list(f)
        tag = f"{kind}#{self.sid(f)},{k}"
        if kind == "tt":
            e = Expr.constant(1.0)
        elif kind == "ff":
            e = Expr.constant(0.0)
        elif kind == "ap":
            e = self.fm.atom(f.ap_name(), k)
        elif kind == "Not":
            e = 1 - self.ind(ch[0], k)
        elif kind == "And":
            e = self.AND([self.ind(c, k) for c in ch], f"And[{tag}]")
        elif kind == "Or":
            e = self.OR([self.ind(c, k) for c in ch], f"Or[{tag}]")
        elif kind == "Implies":
            e = self.OR([1 - self.ind(ch[0], k), self.ind(ch[1], k)], f"Implies[{tag}]")
        elif kind in ("Equiv", "Xor"):
            a, b = self.ind(ch[0], k), self.ind(ch[1], k)
            e = self.AND([self.OR([1 - a, b], f"EqL[{tag}]"), self.OR([a, 1 - b], f"EqR[{tag}]")],
                         f"Equiv[{tag}]")
            if kind == "Xor":
                e = 1 - e
        elif kind in ("X", "strong_X"):
            if k + 1 < self.N:
                e = self.ind(ch[0], k + 1)
            elif self.stutter:  # the last position is its own successor
                e = self.ind(ch[0], k)
            else:  # past the last position: weak X holds, strong X fails
                e = Expr.constant(1.0 if kind == "X" else 0.0)
        else:
            raise ValueError(f"unsupported operator {kind}")
        self.memo[key] = e
        return e

    def _temporal(self, f, k: int) -> None:
        kind = f.kindstr()
        ch = list(f)
        sid = self.sid(f)
        last = self.N - 1
        # fill from the last position down to k (positions already encoded are kept)
        for i in range(last, k - 1, -1):
            key = (str(f), i)
            if key in self.memo:
                continue
            tag = f"{kind}#{sid},{i}"
            if kind in ("F", "G"):
                a = self.ind(ch[0], i)
            elif i == last and kind in ("U", "R"):
                b = self.ind(ch[1], i)  # the base case needs only b: no indicator for a at N-1
            else:
                a, b = self.ind(ch[0], i), self.ind(ch[1], i)
            if i == last:
                if kind in ("F", "G"):
                    x = a
                elif kind in ("U", "R"):
                    x = b
                elif kind == "W":
                    x = self.OR([a, b], f"Wbase[{tag}]")
                else:  # M
                    x = self.AND([a, b], f"Mbase[{tag}]")
                e = x if _const(x) is not None else self.base(x, f"T[{tag}]")
            else:
                nxt = self.memo[(str(f), i + 1)]
                if kind == "F":
                    e = self.OR([a, nxt], f"T[{tag}]")
                elif kind == "G":
                    e = self.AND([a, nxt], f"T[{tag}]")
                elif kind in ("U", "W"):
                    e = self.OR([b, self.AND([a, nxt], f"B[{tag}]")], f"T[{tag}]")
                else:  # R, M
                    e = self.AND([b, self.OR([a, nxt], f"B[{tag}]")], f"T[{tag}]")
            self.memo[key] = e

    # the top level: the paper's shortcuts --------------------------------------------
    def assert_at(self, f, k: int) -> None:
        """Require f at position k, with the paper's shortcuts where they apply."""
        kind = f.kindstr()
        ch = list(f)
        N, m = self.N, self.m
        if kind == "tt":
            return
        if kind == "And":  # conjunction: sum of indicators = m, i.e. each one holds
            for c in ch:
                self.assert_at(c, k)
            return
        if kind in ("X", "strong_X"):
            if k + 1 < N:
                self.assert_at(ch[0], k + 1)
            elif self.stutter:
                self.assert_at(ch[0], k)
            elif kind == "strong_X":
                m.eq(Expr.constant(0.0), 1.0, f"strongX_at_end[{k}]")
            return
        if kind == "Or":  # disjunction: sum_j P_j >= 1
            self.shortcuts.append("disjunction")
            m.ge(sum_exprs(self.ind(c, k) for c in ch), 1.0, f"assert_or[{k}]")
            return
        if kind == "Implies":
            self.shortcuts.append("disjunction")
            m.ge(1 - self.ind(ch[0], k) + self.ind(ch[1], k), 1.0, f"assert_implies[{k}]")
            return
        if kind == "G" and ch[0].kindstr() == "F":  # repeated eventually
            self.shortcuts.append("repeated-eventually")
            phi = list(ch[0])[0]
            inds = [self.ind(phi, i) for i in range(k, N)]
            for j in range(len(inds)):
                m.ge(sum_exprs(inds[j:]), 1.0, f"assert_GF[{k + j}]")
            return
        if kind == "G":  # safety: sum_{i>=k} P^i = N - k
            self.shortcuts.append("safety")
            m.eq(sum_exprs(self.ind(ch[0], i) for i in range(k, N)), float(N - k), f"assert_G[{k}]")
            return
        if kind == "F":  # liveness: sum_{i>=k} P^i >= 1 (persistence F G p goes through here)
            self.shortcuts.append("persistence" if ch[0].kindstr() == "G" else "liveness")
            m.ge(sum_exprs(self.ind(ch[0], i) for i in range(k, N)), 1.0, f"assert_F[{k}]")
            return
        m.eq(self.ind(f, k), 1.0, f"assert[{kind}#{self.sid(f)},{k}]")
