"""The footstep model's data and geometry: the piecewise-linear sin and cos of Deits &
Tedrake's planner (as published with the LTL paper's scripts), the theta range, the stride
bound implied by the reachability circles, and distances to regions."""
from __future__ import annotations

from dataclasses import dataclass
import functools
import math

from ..tolerances import GEOMETRY_EPS, ROUNDING_EPS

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
        if math.hypot(far[0] - cb[0], far[1] - cb[1]) <= rb + GEOMETRY_EPS:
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
    """:func:`stride_bound` of the scenario's reachability circles (computed once per circles:
    every build of the same scenario asks for it, and it costs about 0.1 s)."""
    offsets = tuple(tuple(float(c) for c in o) for o in scenario.offsets)
    return stride_bound(offsets, tuple(float(r) for r in scenario.radii), samples)


@functools.lru_cache(maxsize=64)
def stride_bound(offs: tuple, radii: tuple, samples: int = 2000) -> float:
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
    pmax = max(math.hypot(*p) for p in offs)
    step = (nu_hi - nu_lo) / samples
    best = -math.inf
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
    return best + step * pmax + ROUNDING_EPS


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
        if lo - GEOMETRY_EPS <= theta <= hi + GEOMETRY_EPS:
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


@dataclass(frozen=True)
class Sector:
    """An interval [lo, hi] of theta on which both piecewise-linear functions are affine:
    s = gs theta + hs, c = gc theta + hc; ``sin_seg``, ``cos_seg`` index SIN_SEGMENTS and
    COS_SEGMENTS. The sectors are the edges of the polygon that (c, s) traces."""

    lo: float
    hi: float
    gs: float
    hs: float
    gc: float
    hc: float
    sin_seg: int
    cos_seg: int

    @property
    def mid(self) -> float:
        return 0.5 * (self.lo + self.hi)


def _segment_of(segments, theta: float) -> int:
    return next(l for l, (lo, hi, _, _) in enumerate(segments) if lo - GEOMETRY_EPS <= theta <= hi + GEOMETRY_EPS)


def sectors(lo: float, hi: float) -> list[Sector]:
    """The sectors covering [lo, hi]: cut at every sin and cos breakpoint inside it."""
    cuts = sorted({b for segs in (SIN_SEGMENTS, COS_SEGMENTS) for seg in segs for b in seg[:2]
                   if lo + ROUNDING_EPS < b < hi - ROUNDING_EPS})
    pts = [lo] + cuts + [hi]
    out = []
    for a, b in zip(pts[:-1], pts[1:]):
        ls, lc = _segment_of(SIN_SEGMENTS, 0.5 * (a + b)), _segment_of(COS_SEGMENTS, 0.5 * (a + b))
        out.append(Sector(a, b, SIN_SEGMENTS[ls][2], SIN_SEGMENTS[ls][3], COS_SEGMENTS[lc][2],
                          COS_SEGMENTS[lc][3], ls, lc))
    return out


def lens(offsets, radii):
    """Where the two-circle lens lies, in the previous footstep's frame (nu = 1): for each
    circle the direction (angle) from its centre to the other centre and the half-angle of
    its arc inside the other disc, and three points of the lens (its centre on the line of
    centres and two points across it). None unless there are exactly two circles that meet."""
    if len(offsets) != 2:
        return None
    (p1, p2), (r1, r2) = offsets, radii
    d = math.hypot(p2[0] - p1[0], p2[1] - p1[1])
    if not (abs(r1 - r2) < d < r1 + r2):
        return None
    ux, uy = (p2[0] - p1[0]) / d, (p2[1] - p1[1]) / d
    a = (d * d + r1 * r1 - r2 * r2) / (2 * d)        # from p1 to the chord along the centre line
    h = math.sqrt(max(0.0, r1 * r1 - a * a))          # half chord
    arcs = [(math.atan2(uy, ux), math.acos(max(-1.0, min(1.0, a / r1)))),
            (math.atan2(-uy, -ux), math.acos(max(-1.0, min(1.0, (d - a) / r2))))]
    m = 0.5 * ((d - r2) + r1)                          # lens centre: mid of [d - r2, r1] from p1
    cx, cy = p1[0] + m * ux, p1[1] + m * uy
    pts = [(cx, cy), (cx - 0.8 * h * uy, cy + 0.8 * h * ux), (cx + 0.8 * h * uy, cy - 0.8 * h * ux)]
    return arcs, pts
