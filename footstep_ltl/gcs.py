"""The ``gcs`` method: a certificate from the graph of convex sets before any branching.

``product-gcs`` (:mod:`footstep_ltl.automata.product_gcs`) writes the problem as a shortest path
through layers of (region, heading sector, automaton state) vertices. Its convex relaxation
(every flow in [0, 1]) is solved by Clarabel, an interior-point conic solver, on one thread; its
value is a lower bound on the optimum. The relaxation's flow is then rounded into a few paths
(the largest flow out of each vertex, and random walks that leave each vertex along an edge
with probability proportional to its flow, as the randomized rounding of Marcucci et al.,
"Shortest Paths in Graphs of Convex Sets", SIAM J. Optim. 2024, section 6), each path fixes the
regions H and the sin/cos segments S, C of every footstep, and the convex QCQP that remains is
solved by Clarabel; a plan that passes the geometric check and whose trace satisfies the
formula (``formula.holds``, independent of the automaton) is an upper bound.

When the best plan is within MIP_GAP (relative) of the bound, that is a certified optimum and no
branch-and-bound runs. Otherwise the run's own model (its encoding and formulation) goes to the
run's solver with the plan as its first incumbent, and the row's dual bound is the larger of
the solver's and the relaxation's: a certified optimum either way, or a time limit with the
gap it reached. The stage is recorded as the run's ``warm_start`` mode ``gcs``.
"""
from __future__ import annotations

from dataclasses import dataclass
import random
import time

from . import formula as fl
from . import solvers
from .errors import EncodingTooLarge, TranslationTimeout
from .polish import footstep_model, solve_fixed
from .solvers import Status
from .solvers.base import relative_gap
from .timelimit import cpu_seconds
from .tolerances import GCS_FLOW_EPS, GCS_SOLVER_TOL, MIP_GAP, VERIFY_TOL
from .verify import check_geometry, objective
from .warmstart import WarmStart

ENCODING = "product-gcs"
#: random walks of the rounding, after the greedy path (distinct paths only are solved)
ROUNDINGS = 10
#: Clarabel on one thread (the comparison with SCIP is on one thread each), with QDLDL, its
#: single-threaded factorisation (4 times faster here than faer on the paper's map A), and
#: tolerances of 1e-7 (at its default 1e-8 it ends "almost solved" on most instances); only a
#: bound Clarabel calls solved is used as a proof
RELAXATION_SETTINGS = {"max_threads": 1, "direct_solve_method": "qdldl", "tol_gap_abs": GCS_SOLVER_TOL,
                       "tol_gap_rel": GCS_SOLVER_TOL, "tol_feas": GCS_SOLVER_TOL}
FLOW_EPS = GCS_FLOW_EPS


@dataclass
class Certificate(WarmStart):
    """The gcs stage's outcome: WarmStart's plan (a solution of the run's model) and the bound."""

    bound: float | None = None
    relaxation_status: str = ""
    relaxation_seconds: float = 0.0
    rounding_seconds: float = 0.0
    candidates: int = 0
    plans: int = 0
    rounded_objective: float | None = None
    edges: int | None = None
    vertices: int | None = None
    message: str = ""

    @property
    def gap(self) -> float | None:
        return relative_gap(self.objective, self.bound)

    @property
    def certified(self) -> bool:
        # Clarabel's "AlmostSolved" bound is within a looser tolerance than MIP_GAP asks for
        return self.gap is not None and self.gap <= MIP_GAP and self.relaxation_status == "Solved"

    def columns(self) -> dict:
        return {"gcs_bound": self.bound, "gcs_relaxation_status": self.relaxation_status,
                "gcs_relaxation_seconds": self.relaxation_seconds, "gcs_rounding_seconds": self.rounding_seconds,
                "gcs_candidates": self.candidates, "gcs_plans": self.plans,
                "gcs_objective": self.rounded_objective, "gcs_gap": self.gap, "gcs_certified": self.certified,
                "gcs_edges": self.edges, "gcs_vertices": self.vertices, "gcs_message": self.message,
                "warmstart_seconds": self.seconds, "warmstart_objective": self.objective,
                "warmstart_profile": self.profile, "warmstart_clock_bound": self.clock_bound}


def rounded_paths(graph: dict, values, rounds: int = ROUNDINGS, seed: int = 0) -> list[tuple]:
    """Paths (one vertex per layer) from the relaxation's flow: the greedy one, then ``rounds``
    random walks; distinct paths, greedy first. A walk that reaches a vertex with no flow out
    is dropped."""
    flows, layers = graph["flows"], graph["layers"]
    out = [{} for _ in flows]
    for k, es in enumerate(flows):
        for e, y in es.items():
            out[k].setdefault(e[0], []).append((e[1], max(0.0, y.value(values))))
    starts = {v: sum(w for _, w in succ) for v, succ in (out[0].items() if out else ())}
    rng = random.Random(seed)
    found: list[tuple] = []

    def walk(pick):
        choices = [(v, w) for v, w in starts.items() if w > FLOW_EPS]
        if not choices:
            return None
        v = pick(choices)
        path = [v]
        for k in range(len(flows)):
            nxt = [(u, w) for u, w in out[k].get(v, []) if w > FLOW_EPS]
            if not nxt:
                return None
            v = pick(nxt)
            path.append(v)
        return tuple(path)

    def greedy(cs):
        return max(cs, key=lambda c: c[1])[0]

    def sample(cs):
        return rng.choices([c[0] for c in cs], weights=[c[1] for c in cs])[0]

    if len(layers) == 1:  # one footstep: no edges; the vertex of largest flow is not defined here
        return []
    for pick in [greedy] + [sample] * rounds:
        p = walk(pick)
        if p is not None and p not in found:
            found.append(p)
    return found


def fixings(fm, graph: dict, path: tuple) -> dict[int, float] | None:
    """The footstep model's H, S and C at the path's regions and sectors; None when a sector's
    segment is one the model has already fixed to 0."""
    m, fix = fm.model, {}
    for k, (letter, q, _) in enumerate(path):
        for r, hs in fm.H.items():
            fix[m.var_index(hs[k])] = 1.0 if r == letter[0] else 0.0
        sec = graph["sectors"][k][q]
        if sec is None:
            continue
        for B, seg in ((fm.S, sec.sin_seg), (fm.C, sec.cos_seg)):
            for l, z in enumerate(B[k]):
                i = m.var_index(z)
                val = 1.0 if l == seg else 0.0
                if not (m.lb[i] <= val <= m.ub[i]):
                    return None
                fix[i] = val
    return fix


def _plan_of(scenario, formulation, fix, formula, semantics):
    """The cost of the plan with these discrete choices (indices of the footstep model, which
    every encoding's model starts with), verified, or None: the footstep model alone, its
    binaries fixed, solved by Clarabel (by SCIP when binaries are left: the feet under
    contact ordering)."""
    fm = footstep_model(scenario, formulation)
    fixed = fm.model.fixed(fix)
    if fixed.binaries > sum(1 for i in fix if fm.model.vtype[i] == "B"):  # feet left free
        res = solvers.solve(fixed, "scip")
        x = res.values if res.status is Status.OPTIMAL else None
    else:
        x, status, _, _ = solve_fixed(fixed)
    if x is None:
        return None
    poses = [(fm.x[k].value(x), fm.y[k].value(x), fm.theta[k].value(x)) for k in range(fm.N)]
    trace = [next(r for r, hs in fm.H.items() if fix[fm.model.var_index(hs[k])] == 1.0) for k in range(fm.N)]
    feet = fm.feet_of(x)
    if check_geometry(scenario, poses, trace, feet, tol=VERIFY_TOL):
        return None
    if not fl.holds(formula, trace, feet, semantics):
        return None
    return objective(scenario, poses)


def certify(inst, build, solver: str, time_limit: float | None, settings=None, seed=None,
            semantics: str = "ltlf") -> Certificate:
    """The gcs stage for the run's instance ``inst`` (module docstring): the bound, the best
    rounded plan as a solution of ``inst.model``, and what it took. ``build()`` builds the
    product-gcs instance of the same scenario and formulation."""
    t_start = cpu_seconds()
    out = Certificate(profile="gcs")
    try:
        g = build()
    except (EncodingTooLarge, TranslationTimeout) as exc:
        out.message = f"{ENCODING}: {exc}"
        out.seconds = cpu_seconds() - t_start
        return out
    out.edges, out.vertices = g.facts.get("gcs_edges"), g.facts.get("gcs_vertices")
    t0 = time.perf_counter()
    left = None if time_limit is None else max(0.01, time_limit - (cpu_seconds() - t_start))
    rel = solvers.clarabel.solve(g.model, time_limit=left, relax=True, settings=RELAXATION_SETTINGS)
    out.relaxation_seconds = time.perf_counter() - t0
    out.relaxation_status = rel.extra.get("clarabel_status", str(rel.status))
    out.clock_bound = rel.status is Status.TIME_LIMIT
    if rel.status is Status.INFEASIBLE:
        # the relaxation has no point: neither has the problem (up to Clarabel's tolerance);
        # the solver still decides, from nothing
        out.message = "the relaxation is infeasible"
    if rel.status is not Status.OPTIMAL or getattr(g.fm, "gcs", None) is None:
        out.seconds = cpu_seconds() - t_start
        return out
    out.bound = rel.dual_bound
    t1 = time.perf_counter()
    best = None
    for path in rounded_paths(g.fm.gcs, rel.values, ROUNDINGS, seed or 0):
        fix = fixings(g.fm, g.fm.gcs, path)
        if fix is None:
            continue
        out.candidates += 1
        cost = _plan_of(inst.scenario, inst.formulation, fix, inst.formula, semantics)
        if cost is None:
            continue
        out.plans += 1
        if best is None or cost < best[0]:
            best = (cost, fix)
    if best is not None:
        out.rounded_objective = best[0]
        # the plan as a solution of the run's own model: its footstep binaries fixed, the rest
        # (the encoding's indicators, the poses) solved by the run's solver
        names = footstep_model(inst.scenario, inst.formulation).model.names
        if inst.model.names[:len(names)] != names:
            out.message = f"the {inst.encoding} model does not start with the footstep model"
        else:
            res = solvers.solve(inst.model.fixed(best[1]), solver, settings=settings, seed=seed)
            if res.values is not None and res.status is Status.OPTIMAL:
                out.values, out.objective = res.values, res.objective
            else:
                out.message = f"the rounded plan is not a solution of the {inst.encoding} model: {res.status}"
    out.rounding_seconds = time.perf_counter() - t1
    out.seconds = cpu_seconds() - t_start
    return out
