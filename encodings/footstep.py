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
* ``tight+LEVER+...``: exact additions to ``tight`` (see LEVERS); the default,
  DEFAULT_FORMULATION, has them all.

Extensions (paper, later sections): with ``contact_ordering`` the foot of each step k >= 2 is
a binary pair LL[k] + RL[k] = 1 and each foot's circles hold only when it steps (big-M on the
quadratic row); a region with its own circles (stride adjustment) adds them, relaxed by big-M,
to every footstep assigned to it.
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
#: the default: tight with every exact lever; fastest in the perf suite (results/perf.csv,
#: README "Performance"), same optimum as ``paper`` on every test instance
DEFAULT_FORMULATION = "tight+theta+prune+adj+mc"
#: exact improvements on top of ``tight`` (``--formulation tight+theta+prune+mc``)
LEVERS = {
    "theta": "theta_k within start +- (k-1) max_turn (implied by the turning rows); s, c bounds "
             "and segment binaries from that range",
    "prune": "H[r, k] = 0 when region r is farther from both fixed footsteps than k steps of the "
             "largest stride allowed by the circles (implied by reachability)",
    "adj": "segment adjacency: S[l, k] <= S[l-1, k-1] + S[l, k-1] + S[l+1, k-1] (and for C, and "
           "backwards), valid when every segment is wider than max_turn",
    "mc": "piecewise sin/cos in the multiple-choice (disaggregated) form instead of big-M: "
          "theta = sum_l theta_l, lo_l S_l <= theta_l <= hi_l S_l, s = sum_l g_l theta_l + h_l S_l",
}


def parse_formulation(text: str) -> tuple[str, frozenset[str]]:
    """'tight+theta+mc' -> ('tight', {'theta', 'mc'}); raises ValueError on unknown parts."""
    base, *levers = text.split("+")
    if base not in FORMULATIONS:
        raise ValueError(f"unknown formulation {text!r}: base must be tight or paper")
    bad = [lv for lv in levers if lv not in LEVERS]
    if bad or (levers and base != "tight"):
        raise ValueError(f"unknown formulation {text!r}: levers {', '.join(LEVERS)} apply to tight")
    return base, frozenset(levers)


def pwl_range(segments, lo: float, hi: float) -> tuple[float, float]:
    """Min and max of a piecewise-linear function over [lo, hi] (at breakpoints and ends)."""
    pts = [lo, hi] + [b for seg in segments for b in seg[:2] if lo < b < hi]
    vals = [pwl(segments, t) for t in pts]
    return min(vals), max(vals)


def _lens_max_norm(c1, r1, c2, r2) -> float:
    """max ||d|| over the intersection of two discs (-inf when they do not meet). The max of a
    convex function is on the boundary: at a disc's farthest point from the origin lying in the
    other disc, or at an intersection point of the two circles."""
    cands = []
    for (ca, ra), (cb, rb) in (((c1, r1), (c2, r2)), ((c2, r2), (c1, r1))):
        n = math.hypot(*ca)
        far = (ca[0] + ra * ca[0] / n, ca[1] + ra * ca[1] / n) if n > 0 else (ca[0] + ra, ca[1])
        if math.hypot(far[0] - cb[0], far[1] - cb[1]) <= rb + 1e-12:
            cands.append(math.hypot(*far))
    dx, dy = c2[0] - c1[0], c2[1] - c1[1]
    d = math.hypot(dx, dy)
    if 0 < d <= r1 + r2 and d >= abs(r1 - r2):
        a = (r1 * r1 - r2 * r2 + d * d) / (2 * d)
        h = math.sqrt(max(0.0, r1 * r1 - a * a))
        mx, my = c1[0] + a * dx / d, c1[1] + a * dy / d
        for sgn in (1, -1):
            cands.append(math.hypot(mx - sgn * h * dy / d, my + sgn * h * dx / d))
    return max(cands) if cands else -math.inf


def max_stride(scenario, samples: int = 2000) -> float:
    """An upper bound on ||(x_k, y_k) - (x_{k-1}, y_{k-1})|| implied by the reachability circles.

    Rot(c, s) = nu * (a rotation) with nu = sqrt(c^2 + s^2) in [nu_min, nu_max] over the theta
    range, and a rotation does not change norms, so the bound is max over nu of the largest
    norm in the lens of the discs centred nu p_i with radii r_i. Sampled in nu with step delta;
    the lens moves by at most delta * max ||p_i|| between samples, which is added."""
    lo, hi = THETA_RANGE
    pts = [lo, hi] + sorted({b for segs in (SIN_SEGMENTS, COS_SEGMENTS) for seg in segs for b in seg[:2] if lo < b < hi})
    grid = [lo + (hi - lo) * i / 4000 for i in range(4001)]
    nus = [math.hypot(pwl(SIN_SEGMENTS, t), pwl(COS_SEGMENTS, t)) for t in grid + pts]
    nu_lo, nu_hi = min(nus), max(nus)
    pmax = max(math.hypot(*p) for p in scenario.offsets)
    step = (nu_hi - nu_lo) / samples
    best = -math.inf
    offs, radii = scenario.offsets, scenario.radii
    simple = nu_hi * min(math.hypot(*o) + r / nu_hi for o, r in zip(offs, radii))
    # The sampling margin is rigorous while the lens corners move like the centres, i.e. while
    # every pair of circles overlaps well; for nearly tangent circles use the simple bound.
    for a in range(len(offs)):
        for b in range(a + 1, len(offs)):
            sep = nu_hi * math.hypot(offs[a][0] - offs[b][0], offs[a][1] - offs[b][1])
            if sep > radii[a] + radii[b] - 0.05 or sep < abs(radii[a] - radii[b]) + 0.05:
                return simple
    for i in range(samples + 1):
        nu = nu_lo + i * step
        # d lies in every disc, so in every pair's lens: the smallest lens bound holds
        bound = min([nu * math.hypot(*o) + r for o, r in zip(offs, radii)] +
                    [_lens_max_norm((nu * offs[a][0], nu * offs[a][1]), radii[a],
                                    (nu * offs[b][0], nu * offs[b][1]), radii[b])
                     for a in range(len(offs)) for b in range(a + 1, len(offs))])
        best = max(best, bound)
    return best + step * pmax + 1e-9


def distance_to_region(region, x: float, y: float) -> float:
    """Euclidean distance from a point to a convex polygon (0 inside)."""
    if region.contains(x, y, 0.0):
        return 0.0
    best = math.inf
    pts = region.vertices
    for i in range(len(pts)):
        (x0, y0), (x1, y1) = pts[i], pts[(i + 1) % len(pts)]
        dx, dy = x1 - x0, y1 - y0
        t = max(0.0, min(1.0, ((x - x0) * dx + (y - y0) * dy) / (dx * dx + dy * dy)))
        best = min(best, math.hypot(x - x0 - t * dx, y - y0 - t * dy))
    return best


def pwl(segments, theta: float) -> float:
    """Value of the (continuous) piecewise-linear approximation at theta."""
    for lo, hi, g, h in segments:
        if lo - 1e-12 <= theta <= hi + 1e-12:
            return g * theta + h
    raise ValueError(f"theta {theta} outside the piecewise-linear range")


def foot(k: int) -> str:
    """Fixed alternation: footstep k = 0, 2, 4, ... is the left foot."""
    return "left" if k % 2 == 0 else "right"


def circle_offsets(offsets, k: int, which: str | None = None):
    """Circle centres for step k (made by foot ``which``, default the alternation's) in the
    previous footstep's frame; offsets are given for a right foot and mirrored for a left one."""
    which = which or foot(k)
    return [(px, py) if which == "right" else (px, -py) for px, py in offsets]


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

    #: contact ordering: LL[k], RL[k] for k >= 2 (None with the fixed alternation)
    LL: list | None = None
    RL: list | None = None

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
        if self.formulation == "tight" and M <= 1e-9:
            return
        if not math.isfinite(M):
            raise ValueError(f"unbounded big-M for row {name}")
        self.model.le(expr, M * (1 - z), name)


def build(scenario, formulation: str = DEFAULT_FORMULATION) -> FootstepModel:
    """The footstep model of ``scenario`` in the given formulation (see module docstring)."""
    base, levers = parse_formulation(formulation)
    sc = scenario
    N = sc.horizon
    m = Model()
    fm = FootstepModel(sc, base, m)
    tight = base == "tight"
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
            lo, hi = tlo, thi
            if "theta" in levers:  # |theta_k - theta_1| <= (k - 1) max_turn
                t1 = sc.start_right[2]
                lo, hi = max(lo, t1 - (k - 1) * sc.max_turn), min(hi, t1 + (k - 1) * sc.max_turn)
            fm.theta.append(m.add_var(f"theta[{k}]", "C", lo, hi, "footstep"))
            slo, shi = pwl_range(SIN_SEGMENTS, lo, hi) if "theta" in levers else (-1.0, 1.0)
            clo, chi = pwl_range(COS_SEGMENTS, lo, hi) if "theta" in levers else (-1.0, 1.0)
            fm.s.append(m.add_var(f"s[{k}]", "C", slo, shi, "footstep"))
            fm.c.append(m.add_var(f"c[{k}]", "C", clo, chi, "footstep"))
        else:
            for lst, nm in ((fm.x, "x"), (fm.y, "y"), (fm.theta, "theta"), (fm.s, "s"), (fm.c, "c")):
                lst.append(m.add_var(f"{nm}[{k}]", "C", PAPER_LB, math.inf, "footstep"))

    # region one-hot H and the region implications
    for r in sc.regions:
        fm.H[r.name] = [m.binary(f"H[{r.name},{k}]", "H") for k in range(N)]
    stride = max_stride(sc) if "prune" in levers else None
    for k in range(N):
        m.eq(sum_exprs(fm.H[r.name][k] for r in sc.regions), 1.0, f"onehot_H[{k}]")
        for r in sc.regions:
            h = fm.H[r.name][k]
            # footstep k is k - 1 strides from footstep 1 (no circle ties footstep 1 to footstep 0,
            # so footstep 0 gives no bound)
            if stride is not None and k not in fixed and (
                    distance_to_region(r, *sc.start_right[:2]) > (k - 1) * stride + 1e-9):
                m.ub[m.var_index(h)] = 0.0  # r is out of reach at footstep k
                continue
            if tight and k in fixed:
                if not r.contains(fixed[k][0], fixed[k][1], tol=1e-9):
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
                if "mc" in levers:
                    continue  # rows below, in the multiple-choice form
                fm.implies_le(z, fm.theta[k] - hi, f"{nm}_hi[{l},{k}]")
                fm.implies_le(z, lo - fm.theta[k], f"{nm}_lo[{l},{k}]")
                fm.implies_le(z, val[k] - g * fm.theta[k] - h, f"{nm}_val_hi[{l},{k}]")
                fm.implies_le(z, g * fm.theta[k] + h - val[k], f"{nm}_val_lo[{l},{k}]")
            lst.append(row)
            m.eq(sum_exprs(row), 1.0, f"onehot_{nm}[{k}]")
            if "mc" in levers and k not in fixed:
                _multiple_choice(fm, k, segs, row, val[k], nm)

    if "adj" in levers:
        _adjacency(fm)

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

    # contact ordering: which foot makes each step after the fixed two
    if sc.contact_ordering:
        fm.LL, fm.RL = [None, None], [None, None]
        for k in range(2, N):
            fm.LL.append(m.binary(f"LL[{k}]", "foot"))
            fm.RL.append(m.binary(f"RL[{k}]", "foot"))
            m.eq(fm.LL[k] + fm.RL[k], 1.0, f"one_foot[{k}]")
        if sc.contact_ordering is True:  # the paper's alternation rows (big-M; M = 1 when tight)
            Ma = PAPER_M if not tight else 1.0
            for k in range(2, N):
                for prev, nxt in (("left", "right"), ("right", "left")):
                    m.ge(fm.foot_indicator(nxt, k), 1 - Ma * (1 - fm.foot_indicator(prev, k - 1)),
                         f"alternate[{prev},{k}]")

    # two-circle reachability in the previous footstep's frame, and the regions' own circles
    def circle_rows(offsets, radii, k, which, zs, tag):
        for i, ((px, py), r) in enumerate(zip(circle_offsets(offsets, k, which), radii)):
            ex = fm.x[k] - fm.x[k - 1] - (px * fm.c[k - 1] - py * fm.s[k - 1])
            ey = fm.y[k] - fm.y[k - 1] - (px * fm.s[k - 1] + py * fm.c[k - 1])
            fm.quad_implies([(1.0, ex), (1.0, ey)], r * r, zs, f"{tag}[{k},{i}]")

    for k in range(2, N):
        feet = [foot(k)] if not sc.contact_ordering else ["left", "right"]
        for which in feet:
            zf = [fm.foot_indicator(which, k)] if sc.contact_ordering else []
            circle_rows(sc.offsets, sc.radii, k, which, zf, f"reach_{which}")
            for r in sc.regions:
                if r.stride is not None and m.ub[m.var_index(fm.H[r.name][k])] > 0:
                    circle_rows(r.stride[0], r.stride[1], k, which, zf + [fm.H[r.name][k]],
                                f"stride_{r.name}_{which}")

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


def _adjacency(fm) -> None:
    """theta moves by at most max_turn per step; a segment wider than that cannot be jumped
    over, so the segment of step k is the one of step k-1 or a neighbour (both directions)."""
    sc, m = fm.scenario, fm.model
    for segs, B in ((SIN_SEGMENTS, fm.S), (COS_SEGMENTS, fm.C)):
        inner = segs[1:-1]  # the end segments have only one neighbour: no jump to check
        if any(hi - lo <= sc.max_turn for lo, hi, _, _ in inner):
            continue
        L = len(segs)
        for k in range(1, fm.N):
            for a, b in ((k, k - 1), (k - 1, k)):
                for l in range(L):
                    if m.ub[m.var_index(B[a][l])] == 0.0:
                        continue
                    near = [B[b][j] for j in (l - 1, l, l + 1) if 0 <= j < L]
                    m.le(B[a][l], sum_exprs(near), f"adj[{l},{a},{b}]")


def _multiple_choice(fm, k, segs, S, val, nm) -> None:
    """Disaggregated (multiple-choice) PWL:  theta_k = sum_l t_l,  lo_l S_l <= t_l <= hi_l S_l,
    val = sum_l (g_l t_l + h_l S_l).  With S one-hot, t_l = theta_k on the chosen segment and 0
    elsewhere, so val = g_l theta_k + h_l exactly; its LP relaxation is the convex hull of the
    graph of the PWL function (ideal), where big-M rows are weaker."""
    m = fm.model
    parts = []
    for l, ((lo, hi, g, h), z) in enumerate(zip(segs, S)):
        if m.ub[m.var_index(z)] == 0.0:
            continue
        t = m.add_var(f"{nm}_t[{l},{k}]", "C", min(lo, 0.0), max(hi, 0.0), "footstep")
        m.ge(t, lo * z, f"{nm}_mc_lo[{l},{k}]")
        m.le(t, hi * z, f"{nm}_mc_hi[{l},{k}]")
        parts.append((t, g, h, z))
    m.eq(fm.theta[k], sum_exprs(t for t, _, _, _ in parts), f"{nm}_mc_theta[{k}]")
    m.eq(val, sum_exprs(g * t + h * z for t, g, h, z in parts), f"{nm}_mc_val[{k}]")
