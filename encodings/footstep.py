"""The Deits & Tedrake MIQCQP footstep model, as in the paper and its scripts.

Footstep k = 0..N-1 (position k is the paper's footstep k+1): pose (x_k, y_k, theta_k),
piecewise-linear s_k ~ sin(theta_k), c_k ~ cos(theta_k). Constraints:

* region one-hot:   sum_r H[r, k] = 1,  H[r, k] = 1  =>  A_r (x_k, y_k) <= b_r   (big-M)
* sin/cos segments: sum_l S[l, k] = 1,  S[l, k] = 1  =>  lo_l <= theta_k <= hi_l,
                    s_k = g_l theta_k + h_l   (and the same for C, c_k)         (big-M)
* turning:          |theta_k - theta_{k-1}| <= max_turn
* fixed stance:     steps 0 (left) and 1 (right) at the scenario's start poses
* reachability:     ||(x_k, y_k) - (x_{k-1}, y_{k-1}) - Rot(c_{k-1}, s_{k-1}) p_i|| <= r_i, k >= 2,
                    with p_i mirrored in y for a left foot (feet alternate: even k left)
* cost:             (f_{N-1} - g)' Q (f_{N-1} - g) + sum_k (f_k - f_{k-1})' R (f_k - f_{k-1})

Two formulations of the same feasible set:

* ``paper``: the scripts' constants: M = 1000 in every implication, every row kept, every
  footstep variable >= -5 and unbounded above, theta's range [-pi/2, pi] as rows of every
  region, one epigraph variable for the whole quadratic objective.
* ``tight``: variable bounds from the region map's bounding box, theta in [-pi/2, pi] and
  s, c in [-1, 1] as bounds; each big-M the largest violation its row can have over those
  bounds (rows that can never bind dropped, segments outside the theta range fixed to 0),
  the fixed footsteps as bounds, one epigraph variable per squared cost term.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math

from .model import Expr, Model, sum_exprs

PAPER_M = 1000.0
PAPER_LB = -5.0
#: theta range of the scripts (rows theta <= pi and -theta <= pi/2 in every region)
THETA_RANGE = (-math.pi / 2, math.pi)

#: piecewise-linear sin: (lo, hi, slope g, offset h), s = g theta + h on [lo, hi]
SIN_SEGMENTS = (
    (-math.pi, 1 - math.pi, -1.0, -math.pi),
    (1 - math.pi, -1.0, 0.0, -1.0),
    (-1.0, 1.0, 1.0, 0.0),
    (1.0, math.pi - 1, 0.0, 1.0),
    (math.pi - 1, math.pi, -1.0, math.pi),
)
#: piecewise-linear cos, same layout
COS_SEGMENTS = (
    (-math.pi, -1 - math.pi / 2, 0.0, -1.0),
    (-1 - math.pi / 2, 1 - math.pi / 2, 1.0, math.pi / 2),
    (1 - math.pi / 2, math.pi / 2 - 1, 0.0, 1.0),
    (math.pi / 2 - 1, math.pi / 2 + 1, -1.0, math.pi / 2),
    (math.pi / 2 + 1, math.pi, 0.0, -1.0),
)

FORMULATIONS = ("tight", "paper")


def pwl(segments, theta: float) -> float:
    """Value of the (continuous) piecewise-linear approximation at theta."""
    for lo, hi, g, h in segments:
        if lo - 1e-12 <= theta <= hi + 1e-12:
            return g * theta + h
    raise ValueError(f"theta {theta} outside the piecewise-linear range")


def foot(k: int) -> str:
    """Fixed alternation: footstep k = 0, 2, 4, ... is the left foot."""
    return "left" if k % 2 == 0 else "right"


def circle_offsets(offsets, k: int):
    """Circle centres for step k in the previous footstep's frame (given for a right foot)."""
    return [(px, py) if foot(k) == "right" else (px, -py) for px, py in offsets]


@dataclass
class FootstepModel:
    """The footstep model in a :class:`Model`, with handles on its variables."""

    scenario: object
    formulation: str
    model: Model
    x: list[Expr] = field(default_factory=list)
    y: list[Expr] = field(default_factory=list)
    theta: list[Expr] = field(default_factory=list)
    s: list[Expr] = field(default_factory=list)
    c: list[Expr] = field(default_factory=list)
    H: dict[str, list[Expr]] = field(default_factory=dict)
    S: list[list[Expr]] = field(default_factory=list)
    C: list[list[Expr]] = field(default_factory=list)

    @property
    def N(self) -> int:
        return len(self.x)

    def atom(self, region: str, k: int) -> Expr:
        """The indicator of proposition ``region`` at position k: H[region, k]."""
        return self.H[region][k]

    def implication_M(self, expr: Expr, paper_M: float = PAPER_M) -> float:
        """Big-M for ``z = 1 => expr <= 0``: PAPER_M, or max(expr) over the bounds when tight."""
        if self.formulation == "paper":
            return paper_M
        return expr.bounds(self.model.lb, self.model.ub)[1]

    def implies_le(self, z: Expr, expr: Expr, name: str) -> None:
        """Row for ``z = 1 => expr <= 0``:  expr <= M (1 - z); dropped when it never binds."""
        M = self.implication_M(expr)
        if self.formulation == "tight" and M <= 1e-9:
            return
        if not math.isfinite(M):
            raise ValueError(f"unbounded big-M for row {name}")
        self.model.le(expr, M * (1 - z), name)


def build(scenario, formulation: str = "tight") -> FootstepModel:
    """The footstep model of ``scenario`` in the given formulation (see module docstring)."""
    if formulation not in FORMULATIONS:
        raise ValueError(f"unknown formulation {formulation!r}")
    sc = scenario
    N = sc.horizon
    m = Model()
    fm = FootstepModel(sc, formulation, m)
    tight = formulation == "tight"
    xmin, xmax, ymin, ymax = sc.bounds_box()
    tlo, thi = THETA_RANGE
    fixed = {0: sc.start_left, 1: sc.start_right}

    for k in range(N):
        if tight and k in fixed:
            px, py, pt = fixed[k]
            fm.x.append(m.add_var(f"x[{k}]", "C", px, px, "footstep"))
            fm.y.append(m.add_var(f"y[{k}]", "C", py, py, "footstep"))
            fm.theta.append(m.add_var(f"theta[{k}]", "C", pt, pt, "footstep"))
            sv, cv = pwl(SIN_SEGMENTS, pt), pwl(COS_SEGMENTS, pt)
            fm.s.append(m.add_var(f"s[{k}]", "C", sv, sv, "footstep"))
            fm.c.append(m.add_var(f"c[{k}]", "C", cv, cv, "footstep"))
        elif tight:
            fm.x.append(m.add_var(f"x[{k}]", "C", xmin, xmax, "footstep"))
            fm.y.append(m.add_var(f"y[{k}]", "C", ymin, ymax, "footstep"))
            fm.theta.append(m.add_var(f"theta[{k}]", "C", tlo, thi, "footstep"))
            fm.s.append(m.add_var(f"s[{k}]", "C", -1.0, 1.0, "footstep"))
            fm.c.append(m.add_var(f"c[{k}]", "C", -1.0, 1.0, "footstep"))
        else:
            for lst, nm in ((fm.x, "x"), (fm.y, "y"), (fm.theta, "theta"), (fm.s, "s"), (fm.c, "c")):
                lst.append(m.add_var(f"{nm}[{k}]", "C", PAPER_LB, math.inf, "footstep"))

    # region one-hot H and the region implications
    for r in sc.regions:
        fm.H[r.name] = [m.binary(f"H[{r.name},{k}]", "H") for k in range(N)]
    for k in range(N):
        m.eq(sum_exprs(fm.H[r.name][k] for r in sc.regions), 1.0, f"onehot_H[{k}]")
        for r in sc.regions:
            h = fm.H[r.name][k]
            if tight and k in fixed:
                if not r.contains(fixed[k][0], fixed[k][1]):
                    m.ub[m.var_index(h)] = 0.0
                continue  # a fixed footstep inside r satisfies r's rows whatever H is
            for i, (a, b) in enumerate(zip(r.A, r.b)):
                fm.implies_le(h, a[0] * fm.x[k] + a[1] * fm.y[k] - float(b), f"region[{r.name},{k},{i}]")
            if not tight:  # the scripts' theta rows, in every region
                fm.implies_le(h, fm.theta[k] - thi, f"region_theta_hi[{r.name},{k}]")
                fm.implies_le(h, -fm.theta[k] + tlo, f"region_theta_lo[{r.name},{k}]")

    # piecewise-linear sin and cos with one-hot segment binaries
    for k in range(N):
        for segs, val, lst, nm in ((SIN_SEGMENTS, fm.s, fm.S, "S"), (COS_SEGMENTS, fm.c, fm.C, "C")):
            row = []
            for l, (lo, hi, g, h) in enumerate(segs):
                z = m.binary(f"{nm}[{l},{k}]", nm)
                row.append(z)
                if tight:
                    t_lb, t_ub = m.lb[m.var_index(fm.theta[k])], m.ub[m.var_index(fm.theta[k])]
                    if hi < t_lb - 1e-12 or lo > t_ub + 1e-12:
                        m.ub[m.var_index(z)] = 0.0  # segment outside theta's range
                        continue
                    if k in fixed:
                        continue  # theta, s, c fixed to the segment's own value
                fm.implies_le(z, fm.theta[k] - hi, f"{nm}_hi[{l},{k}]")
                fm.implies_le(z, lo - fm.theta[k], f"{nm}_lo[{l},{k}]")
                fm.implies_le(z, val[k] - g * fm.theta[k] - h, f"{nm}_val_hi[{l},{k}]")
                fm.implies_le(z, g * fm.theta[k] + h - val[k], f"{nm}_val_lo[{l},{k}]")
            lst.append(row)
            m.eq(sum_exprs(row), 1.0, f"onehot_{nm}[{k}]")

    if not tight:  # fixed stance as rows, as the scripts do
        for k, pose in fixed.items():
            m.eq(fm.x[k], pose[0], f"fix_x[{k}]")
            m.eq(fm.y[k], pose[1], f"fix_y[{k}]")
            m.eq(fm.theta[k], pose[2], f"fix_theta[{k}]")
            m.eq(fm.s[k], pwl(SIN_SEGMENTS, pose[2]), f"fix_s[{k}]")
            m.eq(fm.c[k], pwl(COS_SEGMENTS, pose[2]), f"fix_c[{k}]")

    # turning bound
    for k in range(1, N):
        d = fm.theta[k] - fm.theta[k - 1]
        lo, hi = d.bounds(m.lb, m.ub)
        if tight and -sc.max_turn <= lo and hi <= sc.max_turn:
            continue
        m.add_row(d, -sc.max_turn, sc.max_turn, f"turn[{k}]")

    # two-circle reachability in the previous footstep's frame
    for k in range(2, N):
        for i, ((px, py), r) in enumerate(zip(circle_offsets(sc.offsets, k), sc.radii)):
            ex = fm.x[k] - fm.x[k - 1] - (px * fm.c[k - 1] - py * fm.s[k - 1])
            ey = fm.y[k] - fm.y[k - 1] - (px * fm.s[k - 1] + py * fm.c[k - 1])
            m.add_quad([(1.0, ex), (1.0, ey)], r * r, f"reach[{k},{i}]")

    # quadratic cost through epigraph variables
    terms: list[tuple[float, Expr, str]] = []
    last = N - 1
    for d, (pose, g) in enumerate(zip((fm.x, fm.y, fm.theta), sc.goal)):
        terms.append((sc.goal_weight[d], pose[last] - g, f"goal[{d}]"))
    for k in range(1, N):
        for d, pose in enumerate((fm.x, fm.y, fm.theta)):
            terms.append((sc.step_weight[d], pose[k] - pose[k - 1], f"step[{k},{d}]"))
    terms = [(w, e, n) for w, e, n in terms if w > 0]
    obj = Expr()
    if tight:
        for w, e, n in terms:
            if e.is_constant():
                obj = obj + w * e.const ** 2
                continue
            lo, hi = e.bounds(m.lb, m.ub)
            t = m.add_var(f"t_{n}", "C", 0.0, w * max(lo * lo, hi * hi), "cost")
            m.add_quad([(w, e)], t, f"epi_{n}")
            obj = obj + t
    else:
        t = m.add_var("t_cost", "C", 0.0, math.inf, "cost")
        m.add_quad([(w, e) for w, e, _ in terms], t, "epi_cost")
        obj = t
    m.objective = obj
    m.info["formulation"] = formulation
    return fm


def objective_of(scenario, poses) -> float:
    """The paper's cost recomputed from footstep poses [(x, y, theta), ...]."""
    sc = scenario
    last = poses[-1]
    val = sum(w * (p - g) ** 2 for w, p, g in zip(sc.goal_weight, last, sc.goal))
    for k in range(1, len(poses)):
        val += sum(w * (a - b) ** 2 for w, a, b in zip(sc.step_weight, poses[k], poses[k - 1]))
    return val
