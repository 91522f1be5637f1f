"""``product-gcs``: the footstep problem as a shortest path in a graph of convex sets, the
product of the footsteps' (region, heading sector) choices with Spot's automaton.

Layers k = 0..N-1 (footstep k). A vertex v = (letter a, sector q, state t) of layer k says:
footstep k is in region a (the letter's region; with foot propositions, the letter's foot is
footstep k's foot), theta_k lies in sector q (an interval where the piecewise-linear sin and
cos are both affine, ``geometry.sectors``), and the automaton's run is in t after reading
position k. Given v, footstep k's set is convex: a polygon times an interval of theta, and the
rotation Rot(c, s) of the circles is affine in theta. An edge u -> v of layers k, k+1 exists
where the automaton moves (t_v in delta(t_u, a_v)), the turning bound lets theta go from q_u
to q_v, and one stride can reach region a_v from region a_u. Each edge e carries a binary flow
y_e and copies (P_e, P'_e) of footsteps k and k+1 scaled by y_e (P = (x, y, theta)), with the
constraints of both ends and of the step in perspective form (Marcucci, Umenberger, Parrilo,
Tedrake, "Shortest Paths in Graphs of Convex Sets", SIAM J. Optim. 2024; Kurtz, Lin, "Temporal
Logic Motion Planning with Convex Optimization via Graphs of Convex Sets", 2023):

    A_a P_e <= b_a y_e,  lo_q y_e <= theta(P_e) <= hi_q y_e         (tail in v's polygon, sector)
    the same for P'_e and the head                                   (head)
    |theta(P'_e) - theta(P_e)| <= max_turn y_e                       (turning)
    ||P'_e - P_e - Rot(gc th + hc y, gs th + hs y) p_i|| <= r_i y_e   (circle i of step k+1, th = theta(P_e))
    ||(2 sqrt(R) (P'_e - P_e), t_e - y_e)|| <= t_e + y_e              (t_e y_e >= step cost: perspective)

and at every vertex the flow and the copies are conserved (sum_in y = sum_out y, sum_in P' =
sum_out P); one unit of flow leaves layer 0 and ends at an accepting vertex of layer N-1, whose
goal cost is the perspective ||(2 sqrt(Q) (P_v - g phi_v), t_v - phi_v)|| <= t_v + phi_v.
Coupling to the footstep model: x_k = sum of the copies leaving layer k (entering, at N-1),
H[a, k] = the flow through the vertices of region a, S[l, k] and C[l, k] = the flow through the
sectors in sin (cos) segment l, the foot indicators = the flow through letters with that foot,
and each step's (goal's) epigraph variables >= the sum of its edges' (vertices') t.

Exact: a feasible plan whose trace the automaton accepts gives a path (its regions, sectors and
the run), and y = 1 on the path's edges, copies = the plan's footsteps there, t = the costs
satisfy every row; conversely, binary y is one path from layer 0 to an accepting vertex, whose
letters are the plan's trace (the H coupling), so the run accepts the trace; the footstep
model's own rows are all kept, so every plan of the model is a plan of the footstep problem,
and the objective is unchanged. The relaxation (y in [0, 1]) is the graph of convex sets'
convex relaxation intersected with the footstep model's.

Every cone row is relaxation-only (``ConeRow.relaxation_only``): at an integral flow the
region and sector rows force the copies of the unused edges to 0 (the polygons are bounded), so
the used edge's copies are the plan's footsteps and its circles are the footstep model's own;
the cost cones bound only their t. A backend that branches may leave them out.

Skipped where they would not be valid as written: with contact ordering the foot of a step is
a variable, so the edges carry no circles and no step cost (the footstep model's rows hold
them); a region with its own circles (stride adjustment) adds them to the edges entering it.
Edges between regions farther apart than the longest stride are not made (no plan uses them).
"""
from __future__ import annotations

import math

from .. import formula as fl
from ..encodings.base import ENCODINGS, Encoding
from ..encodings.geometry import THETA_RANGE, circle_offsets, distance_to_region, max_stride, sectors
from ..encodings.model import Expr, sum_exprs
from ..errors import EncodingTooLarge
from ..limits import DEFAULT_TRANSLATE_LIMIT
from ..tolerances import ROUNDING_EPS
from .product import automaton_facts, unrolled_automaton

#: the graph's size cap: past this many edges no model is built (a size limit, not an answer)
MAX_EDGES = 60_000


def polygons_distance(p, q) -> float:
    """Euclidean distance between two convex polygons (0 when they meet): separated iff some
    edge normal of either separates them (the separating axis theorem); then the distance is
    attained between a vertex of one and an edge of the other."""
    for poly in (p, q):
        for a, b in zip(poly.A, poly.b):
            if min(a[0] * x + a[1] * y for x, y in (q.vertices if poly is p else p.vertices)) > b + ROUNDING_EPS:
                break
        else:
            continue
        return min(min(distance_to_region(q, *v) for v in p.vertices),
                   min(distance_to_region(p, *v) for v in q.vertices))
    return 0.0


def layer_sectors(fm, k: int) -> list:
    """Footstep k's heading sectors ([None] when theta_k is a constant: the fixed heading)."""
    th = fm.theta[k]
    if th.is_constant():
        return [None]
    m, iv = fm.model, fm.model.var_index(th)
    lo, hi = max(m.lb[iv], THETA_RANGE[0]), min(m.ub[iv], THETA_RANGE[1])
    return sectors(lo, hi)


@ENCODINGS.register
class ProductGCSEncoding(Encoding):
    """``product-gcs``: see the module docstring."""

    name = "product-gcs"
    group = "gcs"
    #: not in the default lists: SCIP's branch and bound on it is far slower than on the others
    #: (on the campaign slice 71 of 200 formulas reach the 60 s limit, none for ``direct``);
    #: the ``gcs`` method uses its relaxation
    default = False

    def encode(self, fm, formula, translate_time_limit=DEFAULT_TRANSLATE_LIMIT, semantics="ltlf",
               **options) -> dict:
        sc, m, N = fm.scenario, fm.model, fm.N
        letters, aut, Z = unrolled_automaton(fm, formula, translate_time_limit, semantics)
        regions = {r.name: r for r in sc.regions}
        free = not fm.fixed_heading
        secs = [layer_sectors(fm, k) for k in range(N)]
        stride = max_stride(sc)
        near = {(a, b): polygons_distance(regions[a], regions[b]) <= stride + ROUNDING_EPS
                for a in regions for b in regions}

        def letter_ok(a, k):
            h = fm.atom(a[0], k)
            if h.is_constant() and h.const == 0.0:
                return False
            if k in fm.fixed and not regions[a[0]].contains(fm.fixed[k][0], fm.fixed[k][1], ROUNDING_EPS):
                return False
            return len(a) == 1 or not (fm.atom(a[1], k).is_constant() and fm.atom(a[1], k).const == 0.0)

        # vertices, layer by layer, kept only on some path from layer 0 (forward) ...
        layers = []
        for k in range(N):
            prev_states = {aut.init} if k == 0 else {v[2] for v in layers[-1]}
            lay = []
            for a in letters:
                if not letter_ok(a, k):
                    continue
                for t in sorted({t for q in prev_states for t in aut.succ(q, a)}):
                    if t not in Z[k] or (k == N - 1 and not aut.final_ok(t, a)):
                        continue
                    lay.extend((a, q, t) for q in range(len(secs[k])))
            layers.append(lay)

        def turns(k, q, p):
            if not free:
                return True
            su, sv = secs[k][q], secs[k + 1][p]
            return not (su.hi + sc.max_turn < sv.lo - ROUNDING_EPS or sv.hi + sc.max_turn < su.lo - ROUNDING_EPS)

        # edges by successor (never all pairs of two layers), counted against the cap as made
        edges, made = [], 0
        for k in range(N - 1):
            nxt = set(layers[k + 1])
            es = []
            for u in layers[k]:
                a, q, t = u
                for b in letters:
                    if k + 1 >= 2 and not near[(a[0], b[0])]:
                        continue
                    for s in aut.succ(t, b):
                        for p in range(len(secs[k + 1])):
                            if (b, p, s) in nxt and turns(k, q, p):
                                es.append((u, (b, p, s)))
                if made + len(es) > MAX_EDGES:
                    raise EncodingTooLarge(f"the graph of convex sets passes {MAX_EDGES} edges")
            made += len(es)
            edges.append(es)
        # ... and backward: vertices that reach an accepting vertex of layer N-1
        alive = [set() for _ in range(N)]
        alive[N - 1] = set(layers[N - 1])
        for k in range(N - 2, -1, -1):
            edges[k] = [(u, v) for u, v in edges[k] if v in alive[k + 1]]
            alive[k] = {u for u, _ in edges[k]}
        for k in range(1, N):
            edges[k - 1] = [(u, v) for u, v in edges[k - 1] if u in alive[k - 1]]
            alive[k] = {v for _, v in edges[k - 1]}
        facts = {**automaton_facts(aut), "gcs_edges": sum(len(es) for es in edges),
                 "gcs_vertices": sum(len(a) for a in alive)}
        if N < 2 or not alive[0]:
            m.eq(Expr.constant(0.0), 1.0, "no_accepting_path")
            fm.gcs = None
            return facts
        self.fm, self.m, self.secs, self.free, self.regions = fm, m, secs, free, regions
        dims = 3 if free else 2
        Y, tail, head = [], [], []  # per layer: {edge: y}, {edge: tail copy}, {edge: head copy}
        for k, es in enumerate(edges):
            Y.append({}), tail.append({}), head.append({})
            for e in es:
                tag = f"{k},{len(Y[k])}"
                Y[k][e] = m.binary(f"gy[{tag}]", self.group)
                tail[k][e] = [m.add_var(f"gp[{tag},{d}]", "C", group=self.group) for d in range(dims)]
                head[k][e] = [m.add_var(f"gq[{tag},{d}]", "C", group=self.group) for d in range(dims)]
                self.edge_rows(k, e, Y[k][e], tail[k][e], head[k][e], tag)
        pose = [(fm.x[k], fm.y[k], fm.theta[k])[:dims] for k in range(N)]
        phi = []  # per layer: {vertex: its flow}
        for k in range(N):
            into, out_of = {}, {}
            for e in (Y[k - 1] if k > 0 else ()):
                into.setdefault(e[1], []).append(e)
            for e in (Y[k] if k < N - 1 else ()):
                out_of.setdefault(e[0], []).append(e)
            flow, points = {}, {}
            for i, v in enumerate(sorted(alive[k])):
                fin = [Y[k - 1][e] for e in into.get(v, [])]
                fout = [Y[k][e] for e in out_of.get(v, [])]
                # the vertex's flow and point as variables of their own: the coupling rows below
                # then sum over vertices, not edges (fewer dense rows for the conic solver)
                f = m.add_var(f"gphi[{k},{i}]", "C", 0.0, 1.0, self.group)
                pt = [m.add_var(f"gv[{k},{i},{d}]", "C", group=self.group) for d in range(dims)]
                if k > 0:
                    m.eq(f, sum_exprs(fin), f"gflow_in[{k},{i}]")
                    for d in range(dims):
                        m.eq(pt[d], sum_exprs(head[k - 1][e][d] for e in into[v]), f"gcopy_in[{k},{i},{d}]")
                if k < N - 1:
                    m.eq(f, sum_exprs(fout), f"gflow_out[{k},{i}]")
                    for d in range(dims):
                        m.eq(pt[d], sum_exprs(tail[k][e][d] for e in out_of[v]), f"gcopy_out[{k},{i},{d}]")
                    if self.step_costs.get(k + 1):
                        tv = m.add_var(f"gtv[{k},{i}]", "C", 0.0, math.inf, "cost")
                        m.eq(tv, sum_exprs(self.edge_cost[(k, e)] for e in out_of[v] if (k, e) in self.edge_cost),
                             f"gcost_out[{k},{i}]")
                        self.vertex_costs.setdefault(k + 1, []).append(tv)
                flow[v], points[v] = f, pt
            phi.append(flow)
            last_points = points
            for d in range(dims):
                m.eq(pose[k][d], sum_exprs(pt[d] for pt in points.values()), f"gpose[{k},{d}]")
            for r in sc.region_names:
                m.eq(fm.atom(r, k), sum_exprs(f for v, f in flow.items() if v[0][0] == r), f"gH[{r},{k}]")
            if len(letters[0]) == 2:
                for ft in fl.FEET:
                    m.eq(fm.atom(ft, k), sum_exprs(f for v, f in flow.items() if v[0][1] == ft), f"gfoot[{ft},{k}]")
            if free and k not in fm.fixed:
                for B, attr, nm in ((fm.S, "sin_seg", "S"), (fm.C, "cos_seg", "C")):
                    for l, z in enumerate(B[k]):
                        on = [f for v, f in flow.items() if getattr(secs[k][v[1]], attr) == l]
                        if on or m.ub[m.var_index(z)] > 0:
                            m.eq(z, sum_exprs(on), f"g{nm}[{l},{k}]")
        m.eq(sum_exprs(phi[0].values()), 1.0, "gsource")
        self.goal_rows(phi[N - 1], last_points)
        fm.gcs = {"layers": [sorted(a) for a in alive], "edges": edges, "flows": Y, "sectors": secs}
        return facts

    # rows of one edge -------------------------------------------------------------------
    def edge_rows(self, k, e, y, P, Q, tag):
        """The rows of edge e = (u, v) from layer k to k + 1 (module docstring)."""
        fm, m, sc = self.fm, self.m, self.fm.scenario
        (a, q, _), (b, p, _) = e
        for end, (letter, sec), Z in (("t", (a, self.secs[k][q]), P), ("h", (b, self.secs[k + 1][p]), Q)):
            reg = self.regions[letter[0]]
            for i, (row, rhs) in enumerate(zip(reg.A, reg.b)):
                m.le(row[0] * Z[0] + row[1] * Z[1], float(rhs) * y, f"greg{end}[{tag},{i}]")
            if sec is not None:
                m.ge(Z[2], sec.lo * y, f"gsec{end}_lo[{tag}]")
                m.le(Z[2], sec.hi * y, f"gsec{end}_hi[{tag}]")
        if self.free:
            m.le(Q[2] - P[2], sc.max_turn * y, f"gturn_hi[{tag}]")
            m.ge(Q[2] - P[2], -sc.max_turn * y, f"gturn_lo[{tag}]")
        step = k + 1
        if step < 2 or sc.contact_ordering:
            return
        if self.free:
            sg = self.secs[k][q]
            cq, sq = sg.gc * P[2] + sg.hc * y, sg.gs * P[2] + sg.hs * y
        else:
            cq, sq = fm.c[k].const * y, fm.s[k].const * y
        circles = list(zip(circle_offsets(sc.offsets, step), sc.radii))
        stride = self.regions[b[0]].stride
        if stride is not None:
            circles += list(zip(circle_offsets(stride[0], step), stride[1]))
        dx, dy = Q[0] - P[0], Q[1] - P[1]
        for i, ((px, py), r) in enumerate(circles):
            m.add_cone([dx - (px * cq - py * sq), dy - (px * sq + py * cq)], r * y, f"gcircle[{tag},{i}]",
                       relaxation_only=True)
        ts = [fm.epigraph.get(f"step[{step},{d}]") for d in range(3)]
        if any(t is None for t in ts[:2]):
            return
        ds = [dx, dy] + ([Q[2] - P[2]] if self.free else [])
        w = [math.sqrt(wd) for wd in sc.step_weight[:len(ds)]]
        t = m.add_var(f"gt[{tag}]", "C", 0.0, math.inf, "cost")
        m.add_cone([2 * wd * d for wd, d in zip(w, ds) if wd > 0] + [t - y], t + y, f"gcost[{tag}]",
                   relaxation_only=True)
        self.step_costs.setdefault(step, []).append(t)
        self.edge_cost[(k, e)] = t

    def goal_rows(self, flow, points):
        """The goal cost of each accepting vertex, in perspective, below the goal's epigraphs;
        and each step's epigraphs above the sum of its edges' costs."""
        fm, m, sc = self.fm, self.m, self.fm.scenario
        for step, ts in sorted(self.vertex_costs.items()):
            m.ge(sum_exprs(fm.epigraph[f"step[{step},{d}]"] for d in range(3) if f"step[{step},{d}]" in fm.epigraph),
                 sum_exprs(ts), f"gstepcost[{step}]")
        goal = [fm.epigraph.get(f"goal[{d}]") for d in range(len(next(iter(points.values()))))]
        if any(t is None for t in goal):
            return
        tv = []
        for i, (v, f) in enumerate(sorted(flow.items())):
            t = m.add_var(f"gt_goal[{i}]", "C", 0.0, math.inf, "cost")
            terms = [2 * math.sqrt(w) * (pt - g * f) for w, pt, g in zip(sc.goal_weight, points[v], sc.goal) if w > 0]
            m.add_cone(terms + [t - f], t + f, f"ggoal[{i}]", relaxation_only=True)
            tv.append(t)
        m.ge(sum_exprs(goal), sum_exprs(tv), "ggoalcost")

    def __init__(self):
        self.step_costs: dict[int, list] = {}
        self.edge_cost: dict = {}
        self.vertex_costs: dict[int, list] = {}
