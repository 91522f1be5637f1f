"""A first plan before the branch-and-bound: fix the heading, solve the rest, keep the best.

The heading (which sin and cos segment each footstep's theta lies in) is what makes the model
hard; with it fixed the rest (regions, the formula's indicators, the poses) is a small
problem that the solver finishes in a fraction of the full search. ``warm_start`` tries a few
heading profiles theta_0..theta_{N-1}, fixes every free footstep's S and C to the segments its
theta lies in, solves each restricted model under a share of the time limit, and returns the
best plan found. It is a plan of the full model (the fixings are bounds only), which the full
solve then gets as its first incumbent: it never decides the answer, it only prunes sooner.

The profiles, from the second fixed footstep's heading t1 to the goal's heading tg (clipped to
the theta range), with n = ceil(|tg - t1| / max_turn) the fewest steps that turn that far:

* ``relaxation``: theta of the continuous relaxation's optimum;
* ``ramp``: theta linear in k from t1 to tg;
* ``late``: t1, then the turn in the last n footsteps (walk first, turn at the end);
* ``early``: the turn in the first n footsteps, then tg.

Each profile's theta_k is clipped to footstep k's own theta range. Under a fixed heading
(``heading = "fixed"``) there is nothing to fix and no warm start is made (``applies``).

With ``+shift`` (modes ``auto+shift``, ``on+shift``) the best plan is then improved in its
*shift neighbourhood*: footstep k may take the sin and cos segments of the plan's footsteps
k-1, k or k+1 (every turn made one footstep sooner or later), the other segments fixed at 0,
and the restricted model is solved from the plan; repeated from each improvement, at most
SHIFT_ROUNDS times, within a budget of its own as large as the profiles'. The paper's
liveness scenario shows why: the optimum turns one footstep before the ``late`` profile.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math
import time

from . import solvers
from .encodings.geometry import COS_SEGMENTS, SIN_SEGMENTS, THETA_RANGE
from .solvers import Status
from .errors import InfrastructureError, TranslationTimeout
from .timelimit import cpu_seconds, with_time_limit
from .tolerances import MIP_GAP, ROUNDING_EPS, SEGMENT_TOL

PROFILES = ("relaxation", "ramp", "late", "early")
#: SCIP settings of the restricted solves: no cutting planes (the restricted models are small
#: and their trees shallow; measured to halve the warm start's time on the paper scenarios)
RESTRICTED_SETTINGS = {"separating/maxrounds": 0, "separating/maxroundsroot": 0}
#: share of the time limit the warm start may use, and its cap in seconds
BUDGET_SHARE, BUDGET_CAP = 0.2, 10.0
#: ``auto`` warms up horizons from this length on: below it the whole search takes about as
#: long as the profiles (paper's map A: N = 10 solves in about 2 s, N = 13 in about 12 s)
AUTO_HORIZON = 12
MODES = ("auto", "on", "off", "auto+shift", "on+shift", "gcs")
#: rounds of the shift neighbourhood at most (each from the last round's improvement)
SHIFT_ROUNDS = 2


def applies(fm) -> bool:
    """Is there a heading to fix? Not under a fixed heading (no S or C binaries)."""
    return not fm.fixed_heading


def mode_name(mode) -> str:
    """The mode as rows and keys name it: True is "on" and False "off" (the API's bools)."""
    return ("on" if mode else "off") if isinstance(mode, bool) else mode


def wanted(mode, horizon: int) -> bool:
    """Does ``mode`` (auto, on, off, or a bool) ask for a warm start at this horizon?"""
    if isinstance(mode, bool):
        return mode
    if mode not in MODES:
        raise ValueError(f"unknown warm start {mode!r} (choose from {', '.join(MODES)})")
    base = mode.removesuffix("+shift")
    return base in ("on", "gcs") or (base == "auto" and horizon >= AUTO_HORIZON)


def shifts(mode) -> bool:
    """Does ``mode`` improve the profiles' best plan in its shift neighbourhood?"""
    return isinstance(mode, str) and mode.endswith("+shift")


@dataclass
class WarmStart:
    """The best restricted plan: its values (a solution of the full model) and where it came from."""

    values: list[float] | None = None
    objective: float | None = None
    profile: str | None = None
    seconds: float = 0.0
    #: (profile, status, objective) of every restricted solve
    tried: list = field(default_factory=list)
    #: a solve stopped at its share of the budget, or a profile got no time: the plan found
    #: then depends on the machine's speed, and so does the search that starts from it
    clock_bound: bool = False


def heading_profiles(fm, relaxed_theta=None) -> dict[str, list[float]]:
    """name -> theta_k for k = 0..N-1 (see the module docstring)."""
    sc, N = fm.scenario, fm.N
    t1 = sc.start_right[2]
    tg = min(max(sc.goal[2], THETA_RANGE[0]), THETA_RANGE[1])
    n = max(1, math.ceil(abs(tg - t1) / sc.max_turn - ROUNDING_EPS))
    out = {}
    if relaxed_theta is not None:
        out["relaxation"] = list(relaxed_theta)
    out["ramp"] = [t1 + (tg - t1) * max(0, k - 1) / max(1, N - 2) for k in range(N)]
    out["late"] = [t1 + (tg - t1) * min(1.0, max(0, k - (N - 1 - n)) / n) for k in range(N)]
    out["early"] = [t1 + (tg - t1) * min(1.0, max(0, k - 1) / n) for k in range(N)]
    return out


def _segment(segments, theta: float) -> int:
    return next(l for l, (lo, hi, _, _) in enumerate(segments) if lo - SEGMENT_TOL <= theta <= hi + SEGMENT_TOL)


def heading_fixings(fm, thetas) -> dict[int, float]:
    """{variable index: 0 or 1} fixing S[., k] and C[., k] of every free footstep k >= 2 to the
    segments of thetas[k], clipped to theta_k's bounds."""
    m = fm.model
    fix = {}
    for k in range(2, fm.N):
        iv = m.var_index(fm.theta[k])
        t = min(max(thetas[k], m.lb[iv]), m.ub[iv])
        for segs, B in ((SIN_SEGMENTS, fm.S), (COS_SEGMENTS, fm.C)):
            chosen = _segment(segs, t)
            for l, z in enumerate(B[k]):
                fix[m.var_index(z)] = 1.0 if l == chosen else 0.0
    return fix


def shift_fixings(fm, thetas, values=None) -> dict[int, float]:
    """{variable index: 0} of every S[., k] and C[., k] segment of a free footstep k >= 2 that
    none of thetas[k-1], thetas[k], thetas[k+1] (clipped to theta_k's bounds) lies in, and, with
    the plan's ``values``, that none of footsteps k-1, k, k+1 chose (at a breakpoint theta lies
    in two segments: the plan's own choice stays free, so the plan stays feasible)."""
    m = fm.model
    fix = {}
    for k in range(2, fm.N):
        iv = m.var_index(fm.theta[k])
        near = [min(max(thetas[j], m.lb[iv]), m.ub[iv]) for j in (k - 1, k, k + 1) if j < fm.N]
        for segs, B in ((SIN_SEGMENTS, fm.S), (COS_SEGMENTS, fm.C)):
            allowed = {_segment(segs, t) for t in near}
            if values is not None:
                allowed |= {l for j in (k - 1, k, k + 1) if 2 <= j < fm.N
                            for l, z in enumerate(B[j]) if values[m.var_index(z)] > 0.5}
            for l, z in enumerate(B[k]):
                if l not in allowed:
                    fix[m.var_index(z)] = 0.0
    return fix


def _shift(inst, solver, out: WarmStart, budget: float, sub, seed) -> None:
    """Improve ``out``'s plan in its shift neighbourhood (module docstring), in place; a round
    that gains less than MIP_GAP (relative: within the restricted solve's own gap) is the last
    (its plan is kept)."""
    fm, m = inst.fm, inst.model
    t_start = cpu_seconds()
    for rnd in range(1, SHIFT_ROUNDS + 1):
        left = budget - (cpu_seconds() - t_start)
        if left <= 0.05:
            out.clock_bound = True
            return
        thetas = [fm.theta[k].value(out.values) for k in range(fm.N)]
        res = solvers.solve(m.fixed(shift_fixings(fm, thetas, out.values)), solver, time_limit=left,
                            settings=sub or None, initial=out.values, seed=seed)
        out.clock_bound |= res.status is Status.TIME_LIMIT
        out.tried.append((f"shift{rnd}", str(res.status), res.objective))
        if res.values is None or res.objective >= out.objective:
            return
        gain = out.objective - res.objective
        out.values, out.objective = res.values, res.objective
        out.profile = f"{out.profile.split('+')[0]}+shift{rnd}"
        if gain < MIP_GAP * max(1.0, abs(out.objective)):
            return


def _solve_relaxed(m, solver, budget, settings, seed):
    return solvers.solve(m, solver, time_limit=budget, settings=settings, relax=True, seed=seed)


def _relaxation(m, solver, budget, settings, seed):
    """The continuous relaxation for the ``relaxation`` profile, in a child process: SCIP
    aborts the process on the continuous relaxation of some large models (Logic Network
    Flow's networks of tens of thousands of flows on the full model), and a crash there must
    cost the profile, not the run. None when the child failed (the other profiles remain)."""
    try:  # the solver's own clock bounds the solve; the child's wall limit only catches a hang
        return with_time_limit(_solve_relaxed, (m, solver, budget, settings, seed), 10 * budget + 30,
                               "the warm start's relaxation")
    except (TranslationTimeout, InfrastructureError, RuntimeError):
        return None


def warm_start(inst, solver: str, time_limit: float | None = None, settings=None, seed=None,
               shift: bool = False) -> WarmStart:
    """Solve the restricted models of every profile within the budget; the best plan found
    (with ``shift``, then improved in its shift neighbourhood within a budget as large).
    ``seconds`` is the CPU time spent, this process's and its finished children's (the
    relaxation runs in a child, :func:`_relaxation`)."""
    t_start = cpu_seconds()
    budget = BUDGET_CAP if time_limit is None else min(BUDGET_CAP, BUDGET_SHARE * time_limit)
    fm, m = inst.fm, inst.model
    out = WarmStart()
    rel = _relaxation(m, solver, budget, settings, seed)
    out.clock_bound = rel is not None and rel.status is Status.TIME_LIMIT
    theta = ([fm.theta[k].value(rel.values) for k in range(fm.N)]
             if rel is not None and rel.status is Status.OPTIMAL and rel.values is not None else None)
    profiles = list(heading_profiles(fm, theta).items())
    sub = dict(settings or {})
    if solvers.accepts_settings(solver, "scip"):
        sub.update(RESTRICTED_SETTINGS)
    seen = set()
    for i, (name, thetas) in enumerate(profiles):
        fix = heading_fixings(fm, thetas)
        key = tuple(sorted(fix.items()))
        left = budget - (cpu_seconds() - t_start)
        if key in seen:
            continue
        if left <= 0.05:
            out.clock_bound = True
            continue
        seen.add(key)
        res = solvers.solve(m.fixed(fix), solver, time_limit=left / (len(profiles) - i), settings=sub or None,
                            seed=seed)
        out.clock_bound |= res.status is Status.TIME_LIMIT
        out.tried.append((name, str(res.status), res.objective))
        if res.values is not None and (out.objective is None or res.objective < out.objective):
            out.values, out.objective, out.profile = res.values, res.objective, name
    if shift and out.values is not None:
        _shift(inst, solver, out, budget, sub, seed)
    out.seconds = cpu_seconds() - t_start
    return out
