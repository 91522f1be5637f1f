"""Solver-neutral model description: what every encoding produces and every backend consumes.

A :class:`Model` holds variables (type and bounds), linear rows ``lo <= a.x <= hi``, convex
quadratic rows ``sum_i w_i (a_i.x + b_i)^2 <= c.x + d``, second-order cone rows
``||(a_1.x + b_1, ..., a_m.x + b_m)||_2 <= c.x + d`` and a linear objective to minimise.
Nothing here knows which solver will run it; the counts the harness reports (binaries,
continuous variables, rows) are read from this description.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Iterable, Mapping

from ..tolerances import FIX_TOL, ROUNDING_EPS

INF = math.inf


class Expr:
    """An affine expression ``sum_v coef[v] * x_v + const`` over model variable indices."""

    __slots__ = ("coef", "const")

    def __init__(self, coef: Mapping[int, float] | None = None, const: float = 0.0):
        self.coef: dict[int, float] = dict(coef) if coef else {}
        self.const = float(const)

    # construction helpers -------------------------------------------------------------
    @staticmethod
    def constant(value: float) -> "Expr":
        return Expr(None, value)

    @staticmethod
    def lift(other: "Expr | float | int") -> "Expr":
        return other if isinstance(other, Expr) else Expr(None, float(other))

    def copy(self) -> "Expr":
        return Expr(self.coef, self.const)

    # arithmetic -----------------------------------------------------------------------
    def __add__(self, other):
        return sum_exprs((self, other))

    __radd__ = __add__

    def __neg__(self):
        return Expr({v: -a for v, a in self.coef.items()}, -self.const)

    def __sub__(self, other):
        return self + (-Expr.lift(other))

    def __rsub__(self, other):
        return Expr.lift(other) + (-self)

    def __mul__(self, k: float):
        k = float(k)
        return Expr({v: a * k for v, a in self.coef.items()}, self.const * k)

    __rmul__ = __mul__

    # queries --------------------------------------------------------------------------
    def is_constant(self) -> bool:
        return all(a == 0.0 for a in self.coef.values())

    def value(self, x) -> float:
        return self.const + sum(a * x[v] for v, a in self.coef.items())

    def bounds(self, lb, ub) -> tuple[float, float]:
        """Interval of the expression over the variable box (interval arithmetic)."""
        lo = hi = self.const
        for v, a in self.coef.items():
            if a > 0:
                lo += a * lb[v]
                hi += a * ub[v]
            elif a < 0:
                lo += a * ub[v]
                hi += a * lb[v]
        return lo, hi

    def __repr__(self):
        return f"Expr({self.coef}, {self.const})"


def sum_exprs(exprs: Iterable["Expr | float"]) -> Expr:
    out = Expr()
    for e in exprs:
        if isinstance(e, Expr):
            for v, a in e.coef.items():
                out.coef[v] = out.coef.get(v, 0.0) + a
            out.const += e.const
        else:
            out.const += float(e)
    return out


@dataclass
class LinearRow:
    """``lo <= expr <= hi`` (expr's constant folded into the bounds by the backends)."""

    expr: Expr
    lo: float
    hi: float
    name: str = ""


@dataclass
class QuadRow:
    """Convex quadratic row ``sum_i w_i * (e_i)^2 <= rhs`` with w_i >= 0 and affine e_i, rhs."""

    terms: list[tuple[float, Expr]]
    rhs: Expr
    name: str = ""


@dataclass
class ConeRow:
    """Second-order cone row ``||(e_1, ..., e_m)||_2 <= rhs`` (affine e_i and rhs): the
    perspective of a disc or of a squared cost, which no quadratic row with an affine right-hand
    side can state (``||e|| <= r y`` is not ``|e|^2 <= r^2 y`` when 0 < y < 1)."""

    terms: list[Expr]
    rhs: Expr
    name: str = ""
    #: the row cuts off no plan: at every integral point the other rows imply it, or it only
    #: bounds variables that nothing else constrains (a strengthening of the relaxation, like a
    #: cut); a backend that branches may leave it out, one that solves the relaxation keeps it
    relaxation_only: bool = False


@dataclass
class Model:
    """A mixed-integer convex QCQP in description form; see the module docstring."""

    names: list[str] = field(default_factory=list)
    vtype: list[str] = field(default_factory=list)  # 'B' binary, 'C' continuous
    lb: list[float] = field(default_factory=list)
    ub: list[float] = field(default_factory=list)
    group: list[str] = field(default_factory=list)  # who made it: 'footstep', 'H', 'S', 'ltl', ...
    rows: list[LinearRow] = field(default_factory=list)
    quad_rows: list[QuadRow] = field(default_factory=list)
    objective: Expr = field(default_factory=Expr)
    #: free-form facts an encoding wants to carry (automaton size, shortcuts used, ...)
    info: dict = field(default_factory=dict)
    cone_rows: list[ConeRow] = field(default_factory=list)

    # variables ------------------------------------------------------------------------
    def add_var(self, name: str, vtype: str = "C", lb: float = -INF, ub: float = INF,
                group: str = "") -> Expr:
        if vtype not in ("B", "C"):
            raise ValueError(f"unknown variable type {vtype!r}")
        if vtype == "B":
            lb, ub = max(0.0, lb), min(1.0, ub)
        self.names.append(name)
        self.vtype.append(vtype)
        self.lb.append(float(lb))
        self.ub.append(float(ub))
        self.group.append(group)
        return Expr({len(self.names) - 1: 1.0})

    def binary(self, name: str, group: str) -> Expr:
        return self.add_var(name, "B", 0.0, 1.0, group)

    def var_index(self, e: Expr) -> int:
        (v,) = e.coef.keys()
        return v

    # rows -----------------------------------------------------------------------------
    def add_row(self, expr: Expr, lo: float = -INF, hi: float = INF, name: str = "") -> None:
        """``lo <= expr <= hi``; a row over constants only is checked here, not emitted."""
        if expr.is_constant():
            v = expr.const
            if v < lo - ROUNDING_EPS or v > hi + ROUNDING_EPS:
                # A contradiction among constants: keep it as an explicitly infeasible row so
                # the solver (not the encoder) reports infeasibility.
                self.rows.append(LinearRow(Expr(), lo - v, hi - v, name or "contradiction"))
            return
        self.rows.append(LinearRow(expr, lo, hi, name))

    def le(self, lhs, rhs, name: str = "") -> None:
        self.add_row(Expr.lift(lhs) - rhs, hi=0.0, name=name)

    def ge(self, lhs, rhs, name: str = "") -> None:
        self.add_row(Expr.lift(lhs) - rhs, lo=0.0, name=name)

    def eq(self, lhs, rhs, name: str = "") -> None:
        self.add_row(Expr.lift(lhs) - rhs, lo=0.0, hi=0.0, name=name)

    def add_quad(self, terms: list[tuple[float, Expr]], rhs, name: str = "") -> None:
        self.quad_rows.append(QuadRow([(float(w), e) for w, e in terms], Expr.lift(rhs), name))

    def add_cone(self, terms: list, rhs, name: str = "", relaxation_only: bool = False) -> None:
        """``||(terms)||_2 <= rhs`` (``relaxation_only``: see :class:`ConeRow`)."""
        self.cone_rows.append(ConeRow([Expr.lift(e) for e in terms], Expr.lift(rhs), name, relaxation_only))

    # sizes ----------------------------------------------------------------------------
    @property
    def n_vars(self) -> int:
        return len(self.names)

    def count(self, vtype: str, groups: Iterable[str] | None = None) -> int:
        gs = set(groups) if groups is not None else None
        return sum(1 for t, g in zip(self.vtype, self.group)
                   if t == vtype and (gs is None or g in gs))

    @property
    def binaries(self) -> int:
        return self.count("B")

    @property
    def continuous(self) -> int:
        return self.count("C")

    @property
    def constraints(self) -> int:
        return len(self.rows) + len(self.quad_rows) + len(self.cone_rows)

    def relaxed(self) -> "Model":
        """The continuous relaxation: every binary becomes continuous in its [lb, ub]."""
        out = Model(list(self.names), ["C"] * self.n_vars, list(self.lb), list(self.ub),
                    list(self.group), self.rows, self.quad_rows, self.objective, dict(self.info),
                    self.cone_rows)
        return out

    def fixed(self, values: Mapping[int, float]) -> "Model":
        """A copy with the given variables fixed (lb = ub = value); a value outside the
        variable's bounds (beyond FIX_TOL) or a fractional value of a binary is refused."""
        lb, ub = list(self.lb), list(self.ub)
        for v, val in values.items():
            val = float(val)
            if not (self.lb[v] - FIX_TOL <= val <= self.ub[v] + FIX_TOL):
                raise ValueError(f"cannot fix {self.names[v]} at {val:g}: outside [{self.lb[v]:g}, {self.ub[v]:g}]")
            if self.vtype[v] == "B" and min(abs(val), abs(val - 1.0)) > FIX_TOL:
                raise ValueError(f"cannot fix the binary {self.names[v]} at {val:g}")
            lb[v] = ub[v] = min(max(val, self.lb[v]), self.ub[v])
        return Model(list(self.names), list(self.vtype), lb, ub, list(self.group),
                     self.rows, self.quad_rows, self.objective, dict(self.info), self.cone_rows)
