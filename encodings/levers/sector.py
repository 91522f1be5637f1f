"""``sector``: each step's reachability circles and step cost split by the heading sector of
the footstep it is taken from, in perspective (a disjunctive, convex-hull relaxation).

Why: the rotation Rot(c_{k-1}, s_{k-1}) of the circles is the model's one nonconvexity. In the
continuous relaxation a mix of far-apart sin/cos segments puts (c, s) near the origin, the
circles collapse onto the previous footstep and the plan walks a straight line without the
feet's lateral offset: most of the relaxation gap. On a *sector* (an interval of theta where
both piecewise-linear functions are affine, an edge of the polygon (c, s) traces) the step
constraint is convex in (theta, step). Writing each step as a sum of per-sector copies, each
scaled by the sector's weight (the perspective), makes the relaxation pay for real steps.

Rows, for footstep j (the tail of step j + 1) with sectors q = 1..n (n >= 2):

    sum_q lam[j,q] = 1,  theta_j = sum_q th[j,q],  lo_q lam[j,q] <= th[j,q] <= hi_q lam[j,q],
    s_j = sum_q (gs_q th[j,q] + hs_q lam[j,q]),  c_j = sum_q (gc_q th[j,q] + hc_q lam[j,q]),
    S[l,j] = sum_{q in sin segment l} lam[j,q],  C[l,j] = sum_{q in cos segment l} lam[j,q]

and for step k = j + 1, with copies d[k,q] of the step (x_k - x_j, y_k - y_j) = sum_q d[k,q]:

    |d[k,q]| <= B lam[j,q]   (B the longest stride the circles allow, per coordinate)
    u . (d[k,q] - Rot(c_q, s_q) p_i) <= r_i lam[j,q]   (c_q = gc_q th + hc_q lam, ...)
        for a few unit u on the lens side of circle i (tangents of the circle in perspective)
    t[k,q] >= 2 R (a . d[k,q]) - (R a . a) lam[j,q]   (tangents of the step cost R d^2 at a few
        points a of the rotated lens, in perspective),   t_step[k,x] + t_step[k,y] >= sum_q t[k,q]

Exact: given any feasible plan, lam = the indicator of theta_j's sector, th = theta_j there,
d = the step there and t the tangents' value there satisfy every row (each row is a tangent
of a constraint the plan meets, scaled by lam), so no plan is cut off and no optimum changes;
the original circles and costs stay in the model. With integral S and C the lam are integral
too (the marginal rows pick the one sector in both segments).

Skipped (no rows) where they would not be valid as written or bring nothing: footsteps whose
theta range lies in one sector (the circles are then already convex in theta), contact
ordering (the foot of a step is a variable there), and circles that are not two discs that
meet. Needs the ``theta`` lever's narrow ranges to pay (few sectors early on).
"""
from __future__ import annotations

import math

from ..geometry import circle_offsets, lens, max_stride, sectors
from ..model import sum_exprs
from .base import LEVERS, Lever


@LEVERS.register
class Sectors(Lever):
    """See the module docstring."""

    name = "sector"

    order = 50  # see the package docstring
    needs_heading = True
    description = ("reachability circles and step cost of each step split by the heading sector of "
                   "the footstep it leaves, in perspective (tangent rows); lam, theta copies per sector")

    def add_rows(self, fm):
        sc, m = fm.scenario, fm.model
        if not fm.tight or sc.contact_ordering:
            return
        nodes = {j: self.sector_weights(fm, j) for j in range(2, fm.N - 1)}
        stride = max_stride(sc)
        for k in range(3, fm.N):
            if len(nodes[k - 1]) >= 2:
                self.step_rows(fm, k, nodes[k - 1], stride)
        fm.sectors = nodes

    @staticmethod
    def sector_weights(fm, j: int) -> list:
        """[(sector, lam, th)] for footstep j, with the rows tying them to theta, s, c, S, C;
        [] when theta_j's range lies in one sector."""
        m = fm.model
        iv = m.var_index(fm.theta[j])
        secs = sectors(m.lb[iv], m.ub[iv])
        if len(secs) < 2:
            return []
        out = []
        for q, sg in enumerate(secs):
            lam = m.add_var(f"lam[{j},{q}]", "C", 0.0, 1.0, "footstep")
            th = m.add_var(f"th[{j},{q}]", "C", min(sg.lo, 0.0), max(sg.hi, 0.0), "footstep")
            m.ge(th, sg.lo * lam, f"sector_lo[{j},{q}]")
            m.le(th, sg.hi * lam, f"sector_hi[{j},{q}]")
            out.append((sg, lam, th))
        m.eq(sum_exprs(lam for _, lam, _ in out), 1.0, f"sector_onehot[{j}]")
        m.eq(fm.theta[j], sum_exprs(th for _, _, th in out), f"sector_theta[{j}]")
        m.eq(fm.s[j], sum_exprs(sg.gs * th + sg.hs * lam for sg, lam, th in out), f"sector_s[{j}]")
        m.eq(fm.c[j], sum_exprs(sg.gc * th + sg.hc * lam for sg, lam, th in out), f"sector_c[{j}]")
        for B, attr, nm in ((fm.S, "sin_seg", "S"), (fm.C, "cos_seg", "C")):
            for l, z in enumerate(B[j]):
                if m.ub[m.var_index(z)] == 0.0:
                    continue
                m.eq(z, sum_exprs(lam for sg, lam, _ in out if getattr(sg, attr) == l),
                     f"sector_{nm}[{l},{j}]")
        return out

    @staticmethod
    def step_rows(fm, k: int, nodes: list, stride: float) -> None:
        """The per-sector copies of step k (from footstep k - 1) and their rows."""
        sc, m = fm.scenario, fm.model
        offs = circle_offsets(sc.offsets, k)
        geo = lens(offs, sc.radii)
        if geo is None:
            return
        arcs, points = geo
        wx, wy = sc.step_weight[0], sc.step_weight[1]
        tx, ty = fm.epigraph.get(f"step[{k},0]"), fm.epigraph.get(f"step[{k},1]")
        dxs, dys, tcs = [], [], []
        for q, (sg, lam, th) in enumerate(nodes):
            dx = m.add_var(f"dx[{k},{q}]", "C", -stride, stride, "footstep")
            dy = m.add_var(f"dy[{k},{q}]", "C", -stride, stride, "footstep")
            for v, nm in ((dx, "x"), (dy, "y")):
                m.le(v, stride * lam, f"sector_d{nm}_hi[{k},{q}]")
                m.ge(v, -stride * lam, f"sector_d{nm}_lo[{k},{q}]")
            cq, sq = sg.gc * th + sg.hc * lam, sg.gs * th + sg.hs * lam
            for i, ((px, py), r) in enumerate(zip(offs, sc.radii)):
                ex = dx - (px * cq - py * sq)
                ey = dy - (px * sq + py * cq)
                base, half = arcs[i]
                for a, delta in enumerate((-half, 0.0, half)):
                    phi = base + delta + sg.mid
                    m.le(math.cos(phi) * ex + math.sin(phi) * ey, r * lam, f"sector_circle[{k},{q},{i},{a}]")
            if tx is not None and ty is not None:
                t = m.add_var(f"t_sector[{k},{q}]", "C", 0.0, (wx + wy) * stride * stride, "cost")
                cos_, sin_ = math.cos(sg.mid), math.sin(sg.mid)
                for a, (lx, ly) in enumerate(points):
                    ax, ay = cos_ * lx - sin_ * ly, sin_ * lx + cos_ * ly
                    m.ge(t, 2 * (wx * ax * dx + wy * ay * dy) - (wx * ax * ax + wy * ay * ay) * lam,
                         f"sector_cost[{k},{q},{a}]")
                tcs.append(t)
            dxs.append(dx)
            dys.append(dy)
        m.eq(sum_exprs(dxs), fm.x[k] - fm.x[k - 1], f"sector_step_x[{k}]")
        m.eq(sum_exprs(dys), fm.y[k] - fm.y[k - 1], f"sector_step_y[{k}]")
        if tcs:
            m.ge(tx + ty, sum_exprs(tcs), f"sector_cost[{k}]")
