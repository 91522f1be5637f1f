"""The Deits & Tedrake MIQCQP footstep model, as in the LTL paper and its scripts.

Footstep k = 0..N-1 (position k is the paper's footstep k+1): pose (x_k, y_k, theta_k),
piecewise-linear s_k ~ sin(theta_k), c_k ~ cos(theta_k). :func:`build` writes it in named
steps, one per constraint family, each a function below whose docstring gives its rows:

* ``variables``:    the poses, s and c, with their bounds
* ``regions``:      sum_r H[r, k] = 1,  H[r, k] = 1  =>  A_r (x_k, y_k) <= b_r   (big-M)
* ``sincos``:       sum_l S[l, k] = 1,  S[l, k] = 1  =>  lo_l <= theta_k <= hi_l,
                    s_k = g_l theta_k + h_l   (and the same for C, c_k)         (big-M)
* ``stance``:       steps 0 (left) and 1 (right) at the scenario's start poses
* ``turning``:      |theta_k - theta_{k-1}| <= max_turn
* ``contact``:      with contact ordering, the foot of each step as binaries
* ``reachability``: ||(x_k, y_k) - (x_{k-1}, y_{k-1}) - Rot(c_{k-1}, s_{k-1}) p_i|| <= r_i, k >= 2,
                    with p_i mirrored in y for a left foot (feet alternate: even k left)
* ``cost``:         (f_{N-1} - g)' Q (f_{N-1} - g) + sum_k (f_k - f_{k-1})' R (f_k - f_{k-1})

Two formulations of the same feasible set:

* ``paper``: the scripts' constants: M = 1000 in every implication, every row kept, every
  footstep variable >= -5 and unbounded above, theta's range [-pi/2, pi] as rows of every
  region, one epigraph variable for the whole quadratic objective.
* ``tight``: variable bounds from the region map's bounding box, theta in [-pi/2, pi] and
  s, c in [-1, 1] as bounds; each big-M the largest violation its row can have over those
  bounds (rows that can never bind dropped, segments outside the theta range fixed to 0),
  the fixed footsteps as bounds, one epigraph variable per squared cost term.
* ``tight+LEVER+...``: exact additions to ``tight``, one file each under ``levers/`` (their
  hooks are described there); the default, DEFAULT_FORMULATION, has all four of today's.

Fixed heading (the scenario's ``heading = "fixed"``): every footstep keeps the start's
heading t0, as footstep planners that walk without turning do. theta_k, s_k and c_k are then
the constants t0, sin~(t0), cos~(t0) (the piecewise-linear values, so the model is exactly the
full model with every theta_k fixed to t0), no S or C binaries are made, the reachability
circles are fixed offsets from the previous footstep, the turning rows and the paper's theta
rows vanish, and the levers that concern the heading (``needs_heading``) are skipped.

Extensions (the paper's later sections): with ``contact_ordering`` the foot of each step
k >= 2 is a binary pair LL[k] + RL[k] = 1 and each foot's circles hold only when it steps
(big-M on the quadratic row); a region with its own circles (stride adjustment) adds them,
relaxed by big-M, to every footstep assigned to it.
"""
from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field
import json
import math
import pickle

from .geometry import (COS_SEGMENTS, SIN_SEGMENTS, THETA_RANGE, circle_offsets, foot, pwl,
                       pwl_range)
from .levers import LEVERS, in_order
from .model import Expr, Model, sum_exprs
from ..tolerances import ROUNDING_EPS, SEGMENT_TOL

PAPER_M = 1000.0
PAPER_LB = -5.0

FORMULATIONS = ("tight", "paper")
#: the default: tight with every exact lever; fastest in the perf suite (results/perf.csv,
#: README "Performance"), same optimum as ``paper`` on every test instance
DEFAULT_FORMULATION = "tight+theta+prune+adj+mc+sector"


def canonical_formulation(text: str) -> str:
    """One name per model: the levers of ``text`` in the default formulation's order, then any
    other in the order their hooks run (``Lever.order``), so 'tight+mc+theta' is
    'tight+theta+mc'. Every name in the tables written so far is already canonical. Raises
    ValueError as :func:`parse_formulation` does."""
    base, levers = parse_formulation(text)
    default = DEFAULT_FORMULATION.split("+")[1:]
    rest = [cls.name for cls in in_order(levers) if cls.name not in default]
    return "+".join([base] + [lv for lv in default if lv in levers] + rest)


def parse_formulation(text: str) -> tuple[str, frozenset[str]]:
    """'tight+theta+mc' -> ('tight', {'theta', 'mc'}); raises ValueError on unknown parts."""
    base, *levers = text.split("+")
    if base not in FORMULATIONS:
        raise ValueError(f"unknown formulation {text!r}: base must be tight or paper")
    bad = [lv for lv in levers if lv not in LEVERS]
    if bad or (levers and base != "tight"):
        raise ValueError(f"unknown formulation {text!r}: levers {LEVERS.choices()} apply to tight")
    twice = sorted({lv for lv in levers if levers.count(lv) > 1})
    if twice:  # the same model under two names would split one configuration in the tables
        raise ValueError(f"formulation {text!r} names {', '.join(twice)} twice")
    return base, frozenset(levers)


@dataclass
class FootstepModel:
    """The footstep model in a :class:`Model`, with handles on its variables."""

    scenario: object
    formulation: str  # the base formulation: "tight" or "paper"
    model: Model
    x: list[Expr] = field(default_factory=list)
    y: list[Expr] = field(default_factory=list)
    theta: list[Expr] = field(default_factory=list)
    s: list[Expr] = field(default_factory=list)
    c: list[Expr] = field(default_factory=list)
    H: dict[str, list[Expr]] = field(default_factory=dict)
    S: list[list[Expr]] = field(default_factory=list)
    C: list[list[Expr]] = field(default_factory=list)
    #: contact ordering: LL[k], RL[k] for k >= 2 (None with the fixed alternation)
    LL: list | None = None
    RL: list | None = None
    #: the levers of the formulation, one instance each, in the order their hooks run (``Lever.order``)
    levers: list = field(default_factory=list)
    #: epigraph variable of each squared cost term, by term name ("goal[d]", "step[k,d]");
    #: tight only (paper has one epigraph for the whole cost)
    epigraph: dict[str, Expr] = field(default_factory=dict)
    #: the ``sector`` lever's weights: footstep -> [(Sector, lam, th)] (empty when not used)
    sectors: dict = field(default_factory=dict)

    @property
    def N(self) -> int:
        return len(self.x)

    @property
    def tight(self) -> bool:
        return self.formulation == "tight"

    @property
    def fixed_heading(self) -> bool:
        """Every footstep keeps the start's heading (no theta variables, no S, C)."""
        return getattr(self.scenario, "heading", "free") == "fixed"

    @property
    def fixed(self) -> dict[int, tuple[float, float, float]]:
        """The two fixed footsteps: 0 (left) and 1 (right) at the start poses."""
        return {0: self.scenario.start_left, 1: self.scenario.start_right}

    def foot_indicator(self, which: str, k: int) -> Expr:
        """1 iff foot ``which`` makes footstep k: a constant with the fixed alternation (and
        for the two fixed footsteps), LL[k] or RL[k] under contact ordering."""
        if self.LL is None or k < 2:
            return Expr.constant(1.0 if foot(k) == which else 0.0)
        return self.LL[k] if which == "left" else self.RL[k]

    def atom(self, name: str, k: int) -> Expr:
        """The indicator of a proposition at position k: H[name, k], or a foot indicator."""
        if name in ("left", "right"):
            return self.foot_indicator(name, k)
        return self.H[name][k]

    def feet_of(self, values) -> list[str]:
        return ["left" if self.foot_indicator("left", k).value(values) > 0.5 else "right"
                for k in range(self.N)]

    def fix_zero(self, var: Expr) -> None:
        """Fix a variable (a binary ruled out) to 0 through its upper bound."""
        self.model.ub[self.model.var_index(var)] = 0.0

    def quad_implies(self, terms, r2: float, zs: list, name: str) -> None:
        """``all z = 1 => sum e^2 <= r2``:  sum e^2 <= r2 + M (len(zs) - sum z), M = 1000
        (paper) or the largest violation over the bounds (tight)."""
        if not zs:
            self.model.add_quad(terms, r2, name)
            return
        if self.formulation == "paper":
            M = PAPER_M
        else:
            M = max(0.0, sum(w * max(lo * lo, hi * hi) for w, e in terms
                             for lo, hi in [e.bounds(self.model.lb, self.model.ub)]) - r2)
        self.model.add_quad(terms, r2 + M * (len(zs) - sum_exprs(zs)), name)

    def implication_M(self, expr: Expr, paper_M: float = PAPER_M) -> float:
        """Big-M for ``z = 1 => expr <= 0``: PAPER_M, or max(expr) over the bounds when tight."""
        if self.formulation == "paper":
            return paper_M
        return expr.bounds(self.model.lb, self.model.ub)[1]

    def implies_le(self, z: Expr, expr: Expr, name: str) -> None:
        """Row for ``z = 1 => expr <= 0``:  expr <= M (1 - z); dropped when it never binds."""
        M = self.implication_M(expr)
        if self.formulation == "tight" and M <= ROUNDING_EPS:
            return
        if not math.isfinite(M):
            raise ValueError(f"unbounded big-M for row {name}")
        self.model.le(expr, M * (1 - z), name)


# ---- the build steps, in order ----------------------------------------------------------
def add_variables(fm: FootstepModel) -> None:
    """(x_k, y_k) in the map's box, theta_k in [-pi/2, pi], s_k, c_k in [-1, 1]; k < 2 fixed.
    Levers may narrow theta's range (s and c follow); paper: every variable >= -5 only."""
    sc, m = fm.scenario, fm.model
    box = sc.bounds_box()
    for k in range(sc.horizon):
        if fm.fixed_heading:
            _fixed_heading_pose(fm, k, box)
        elif not fm.tight:
            for lst, nm in ((fm.x, "x"), (fm.y, "y"), (fm.theta, "theta"), (fm.s, "s"), (fm.c, "c")):
                lst.append(m.add_var(f"{nm}[{k}]", "C", PAPER_LB, math.inf, "footstep"))
        elif k in fm.fixed:
            px, py, pt = fm.fixed[k]
            sv, cv = pwl(SIN_SEGMENTS, pt), pwl(COS_SEGMENTS, pt)
            for lst, nm, v in ((fm.x, "x", px), (fm.y, "y", py), (fm.theta, "theta", pt), (fm.s, "s", sv),
                               (fm.c, "c", cv)):
                lst.append(m.add_var(f"{nm}[{k}]", "C", v, v, "footstep"))
        else:
            _free_pose(fm, k, box)


def _fixed_heading_pose(fm: FootstepModel, k: int, box) -> None:
    """Footstep k under the fixed heading: x_k, y_k as in the formulation; theta_k, s_k, c_k
    the constants t0, sin~(t0), cos~(t0)."""
    m, t0 = fm.model, fm.scenario.start_heading
    if not fm.tight:
        lo = hi = None
    elif k in fm.fixed:
        lo, hi = fm.fixed[k][:2], fm.fixed[k][:2]
    else:
        lo, hi = (box[0], box[2]), (box[1], box[3])
    for lst, nm, d in ((fm.x, "x", 0), (fm.y, "y", 1)):
        lst.append(m.add_var(f"{nm}[{k}]", "C", PAPER_LB if lo is None else lo[d],
                             math.inf if hi is None else hi[d], "footstep"))
    fm.theta.append(Expr.constant(t0))
    fm.s.append(Expr.constant(pwl(SIN_SEGMENTS, t0)))
    fm.c.append(Expr.constant(pwl(COS_SEGMENTS, t0)))


def _free_pose(fm: FootstepModel, k: int, box) -> None:
    """Footstep k's variables, k >= 2 (tight), with the levers' range for theta_k."""
    m = fm.model
    xmin, xmax, ymin, ymax = box
    fm.x.append(m.add_var(f"x[{k}]", "C", xmin, xmax, "footstep"))
    fm.y.append(m.add_var(f"y[{k}]", "C", ymin, ymax, "footstep"))
    (lo, hi), narrowed = THETA_RANGE, False
    for lever in fm.levers:
        rng = lever.theta_range(fm, k, lo, hi)
        if rng is not None:
            (lo, hi), narrowed = rng, True
    fm.theta.append(m.add_var(f"theta[{k}]", "C", lo, hi, "footstep"))
    slo, shi = pwl_range(SIN_SEGMENTS, lo, hi) if narrowed else (-1.0, 1.0)
    clo, chi = pwl_range(COS_SEGMENTS, lo, hi) if narrowed else (-1.0, 1.0)
    fm.s.append(m.add_var(f"s[{k}]", "C", slo, shi, "footstep"))
    fm.c.append(m.add_var(f"c[{k}]", "C", clo, chi, "footstep"))


def add_regions(fm: FootstepModel) -> None:
    """sum_r H[r, k] = 1;  a_i (x_k, y_k) - b_i <= M (1 - H[r, k]) for each edge i of region r.
    Paper: also -pi/2 <= theta_k <= pi per region; levers may fix H[r, k] = 0 instead."""
    sc, m = fm.scenario, fm.model
    for r in sc.regions:
        fm.H[r.name] = [m.binary(f"H[{r.name},{k}]", "H") for k in range(fm.N)]
    for k in range(fm.N):
        m.eq(sum_exprs(fm.H[r.name][k] for r in sc.regions), 1.0, f"onehot_H[{k}]")
        for r in sc.regions:
            _region_rows(fm, r, k)


def _region_rows(fm: FootstepModel, r, k: int) -> None:
    h = fm.H[r.name][k]
    if k not in fm.fixed and any(lever.prune(fm, k, r) for lever in fm.levers):
        fm.fix_zero(h)  # r is out of reach at footstep k
        return
    if fm.tight and k in fm.fixed:
        if not r.contains(fm.fixed[k][0], fm.fixed[k][1], tol=ROUNDING_EPS):
            fm.fix_zero(h)
        return  # a fixed footstep inside r satisfies r's rows whatever H is
    if any(lever.replaces_region_rows for lever in fm.levers):
        return  # a lever writes the region rows in another form (``hull``)
    for i, (a, b) in enumerate(zip(r.A, r.b)):
        fm.implies_le(h, a[0] * fm.x[k] + a[1] * fm.y[k] - float(b), f"region[{r.name},{k},{i}]")
    if not fm.tight and not fm.fixed_heading:  # the scripts' theta rows, in every region
        tlo, thi = THETA_RANGE
        fm.implies_le(h, fm.theta[k] - thi, f"region_theta_hi[{r.name},{k}]")
        fm.implies_le(h, -fm.theta[k] + tlo, f"region_theta_lo[{r.name},{k}]")


def add_sincos(fm: FootstepModel) -> None:
    """sum_l S[l, k] = 1;  S[l, k] = 1 => lo_l <= theta_k <= hi_l, s_k = g_l theta_k + h_l.
    Four big-M rows per segment, unless a lever replaces them; the same for C and c_k."""
    m = fm.model
    if fm.fixed_heading:
        return  # theta is a constant: no segments
    replaced = any(lever.replaces_segment_rows for lever in fm.levers)
    for k in range(fm.N):
        for segs, val, B, nm in ((SIN_SEGMENTS, fm.s, fm.S, "S"), (COS_SEGMENTS, fm.c, fm.C, "C")):
            row = [_segment(fm, k, l, seg, val[k], nm, replaced) for l, seg in enumerate(segs)]
            B.append(row)
            m.eq(sum_exprs(row), 1.0, f"onehot_{nm}[{k}]")
            if k not in fm.fixed:
                for lever in fm.levers:
                    lever.sincos(fm, k, segs, row, val[k], nm)


def _segment(fm: FootstepModel, k: int, l: int, seg, value: Expr, nm: str, replaced: bool) -> Expr:
    """The binary of segment l at footstep k, with its big-M rows."""
    m = fm.model
    lo, hi, g, h = seg
    z = m.binary(f"{nm}[{l},{k}]", nm)
    if fm.tight:
        iv = m.var_index(fm.theta[k])
        if hi < m.lb[iv] - SEGMENT_TOL or lo > m.ub[iv] + SEGMENT_TOL:
            fm.fix_zero(z)  # segment outside theta's range
            return z
        if k in fm.fixed:
            return z  # theta, s, c fixed to the segment's own value
    if replaced:
        return z
    fm.implies_le(z, fm.theta[k] - hi, f"{nm}_hi[{l},{k}]")
    fm.implies_le(z, lo - fm.theta[k], f"{nm}_lo[{l},{k}]")
    fm.implies_le(z, value - g * fm.theta[k] - h, f"{nm}_val_hi[{l},{k}]")
    fm.implies_le(z, g * fm.theta[k] + h - value, f"{nm}_val_lo[{l},{k}]")
    return z


def add_fixed_stance(fm: FootstepModel) -> None:
    """(x_k, y_k, theta_k, s_k, c_k) = (start pose, sin, cos) for k = 0, 1, as rows (paper).
    As the scripts do; tight has them as bounds, in ``variables``."""
    if fm.tight:
        return
    m = fm.model
    for k, pose in fm.fixed.items():
        m.eq(fm.x[k], pose[0], f"fix_x[{k}]")
        m.eq(fm.y[k], pose[1], f"fix_y[{k}]")
        m.eq(fm.theta[k], pose[2], f"fix_theta[{k}]")
        m.eq(fm.s[k], pwl(SIN_SEGMENTS, pose[2]), f"fix_s[{k}]")
        m.eq(fm.c[k], pwl(COS_SEGMENTS, pose[2]), f"fix_c[{k}]")


def add_turning(fm: FootstepModel) -> None:
    """-max_turn <= theta_k - theta_{k-1} <= max_turn for k >= 1.
    Tight: dropped where the bounds already imply it."""
    sc, m = fm.scenario, fm.model
    if fm.fixed_heading:
        return  # no turn at all
    for k in range(1, fm.N):
        d = fm.theta[k] - fm.theta[k - 1]
        lo, hi = d.bounds(m.lb, m.ub)
        if fm.tight and -sc.max_turn <= lo and hi <= sc.max_turn:
            continue
        m.add_row(d, -sc.max_turn, sc.max_turn, f"turn[{k}]")


def add_contact_ordering(fm: FootstepModel) -> None:
    """LL[k] + RL[k] = 1;  RL[k] >= 1 - M (1 - LL[k-1]),  LL[k] >= 1 - M (1 - RL[k-1]), k >= 2.
    Only under contact ordering; the alternation rows only for ``true`` (M = 1000, tight: 1)."""
    sc, m = fm.scenario, fm.model
    if not sc.contact_ordering:
        return
    fm.LL, fm.RL = [None, None], [None, None]
    for k in range(2, fm.N):
        fm.LL.append(m.binary(f"LL[{k}]", "foot"))
        fm.RL.append(m.binary(f"RL[{k}]", "foot"))
        m.eq(fm.LL[k] + fm.RL[k], 1.0, f"one_foot[{k}]")
    if sc.contact_ordering is True:  # the paper's alternation rows
        Ma = PAPER_M if not fm.tight else 1.0
        for k in range(2, fm.N):
            for prev, nxt in (("left", "right"), ("right", "left")):
                m.ge(fm.foot_indicator(nxt, k), 1 - Ma * (1 - fm.foot_indicator(prev, k - 1)),
                     f"alternate[{prev},{k}]")


def add_reachability(fm: FootstepModel) -> None:
    """||(x_k, y_k) - (x_{k-1}, y_{k-1}) - Rot(c_{k-1}, s_{k-1}) p_i||^2 <= r_i^2 for k >= 2.
    The scenario's circles, and a region's own ones relaxed by big-M off it; under contact
    ordering each foot's circles are relaxed by big-M when the other foot steps."""
    sc, m = fm.scenario, fm.model
    for k in range(2, fm.N):
        feet = [foot(k)] if not sc.contact_ordering else ["left", "right"]
        for which in feet:
            zf = [fm.foot_indicator(which, k)] if sc.contact_ordering else []
            _circle_rows(fm, sc.offsets, sc.radii, k, which, zf, f"reach_{which}")
            for r in sc.regions:
                if r.stride is not None and m.ub[m.var_index(fm.H[r.name][k])] > 0:
                    _circle_rows(fm, r.stride[0], r.stride[1], k, which, zf + [fm.H[r.name][k]],
                                 f"stride_{r.name}_{which}")


def _circle_rows(fm: FootstepModel, offsets, radii, k: int, which: str, zs: list, tag: str) -> None:
    for i, ((px, py), r) in enumerate(zip(circle_offsets(offsets, k, which), radii)):
        ex = fm.x[k] - fm.x[k - 1] - (px * fm.c[k - 1] - py * fm.s[k - 1])
        ey = fm.y[k] - fm.y[k - 1] - (px * fm.s[k - 1] + py * fm.c[k - 1])
        fm.quad_implies([(1.0, ex), (1.0, ey)], r * r, zs, f"{tag}[{k},{i}]")


def add_cost(fm: FootstepModel) -> None:
    """min sum_d Q_d (f_{N-1} - g)_d^2 + sum_{k,d} R_d (f_k - f_{k-1})_d^2, as epigraphs w e^2 <= t.
    One t per squared term (tight), or one t for the whole sum (paper)."""
    sc, m = fm.scenario, fm.model
    terms: list[tuple[float, Expr, str]] = []
    last = fm.N - 1
    for d, (pose, g) in enumerate(zip((fm.x, fm.y, fm.theta), sc.goal)):
        terms.append((sc.goal_weight[d], pose[last] - g, f"goal[{d}]"))
    for k in range(1, fm.N):
        for d, pose in enumerate((fm.x, fm.y, fm.theta)):
            terms.append((sc.step_weight[d], pose[k] - pose[k - 1], f"step[{k},{d}]"))
    terms = [(w, e, n) for w, e, n in terms if w > 0]
    obj = Expr()
    if fm.tight:
        for w, e, n in terms:
            if e.is_constant():
                obj = obj + w * e.const ** 2
                continue
            lo, hi = e.bounds(m.lb, m.ub)
            t = m.add_var(f"t_{n}", "C", 0.0, w * max(lo * lo, hi * hi), "cost")
            m.add_quad([(w, e)], t, f"epi_{n}")
            fm.epigraph[n] = t
            obj = obj + t
    else:
        t = m.add_var("t_cost", "C", 0.0, math.inf, "cost")
        m.add_quad([(w, e) for w, e, _ in terms if not e.is_constant()], t, "epi_cost")
        obj = t + sum(w * e.const ** 2 for w, e, _ in terms if e.is_constant())
    m.objective = obj


#: the build steps, in order; a lever's ``rows_after`` names one of them
STEPS = {"variables": add_variables, "regions": add_regions, "sincos": add_sincos,
         "stance": add_fixed_stance, "turning": add_turning, "contact": add_contact_ordering,
         "reachability": add_reachability, "cost": add_cost}


def build(scenario, formulation: str = DEFAULT_FORMULATION) -> FootstepModel:
    """The footstep model of ``scenario`` in the given formulation (see module docstring):
    each step in turn, and after each step the rows of the levers placed there."""
    base, names = parse_formulation(formulation)
    fm = FootstepModel(scenario, base, Model(), levers=[cls() for cls in in_order(names)])
    if fm.fixed_heading:  # no heading to narrow, no segments to tie: these levers do nothing
        fm.model.info["levers_skipped"] = [lv.name for lv in fm.levers if lv.needs_heading]
        fm.levers = [lv for lv in fm.levers if not lv.needs_heading]
    for lever in fm.levers:
        if lever.rows_after not in STEPS:
            raise ValueError(f"lever {lever.name}: rows_after {lever.rows_after!r} is not a step "
                             f"({', '.join(STEPS)})")
    for name, step in STEPS.items():
        step(fm)
        for lever in fm.levers:
            if lever.rows_after == name:
                lever.add_rows(fm)
    fm.model.info["formulation"] = formulation
    return fm


#: pristine footstep models (pickled, without their scenario) by everything they depend on:
#: the runs of one instance under several encodings, and the polish of their plans, build it once
_BUILT: OrderedDict = OrderedDict()
#: how many footstep models a process keeps
BUILT_CACHE_SIZE = 16


def scenario_key(scenario, formulation: str) -> str:
    """Everything the footstep model depends on: the scenario without its formula, mission,
    name and description (the formula's rows are the encoding's), and the formulation."""
    data = scenario.to_dict()
    for k in ("formula", "mission", "name", "description"):
        data.pop(k, None)
    return json.dumps([data, formulation], sort_keys=True)


def build_cached(scenario, formulation: str = DEFAULT_FORMULATION) -> FootstepModel:
    """:func:`build`, a fresh copy each call (the caller may add rows to it), from a build this
    process keeps per :func:`scenario_key`; the copy carries ``scenario`` itself. A pickled
    copy is the same model: the same variables, rows and handles, in the same order (the
    model fingerprints are computed through this path)."""
    key = scenario_key(scenario, formulation)
    blob = _BUILT.get(key)
    if blob is None:
        fm = build(scenario, formulation)
        fm.scenario = None
        blob = pickle.dumps(fm, pickle.HIGHEST_PROTOCOL)
        fm.scenario = scenario
        _BUILT[key] = blob
        while len(_BUILT) > BUILT_CACHE_SIZE:
            _BUILT.popitem(last=False)
        return fm
    _BUILT.move_to_end(key)
    fm = pickle.loads(blob)
    fm.scenario = scenario
    return fm

