"""The ``sector`` lever (per-sector perspective rows) and the warm start."""
from __future__ import annotations

import math
import random

import pytest

from footstep_ltl import api
from footstep_ltl.encodings.footstep import build as build_footstep
from footstep_ltl.encodings.geometry import COS_SEGMENTS, SIN_SEGMENTS, THETA_RANGE, pwl, sectors
from footstep_ltl.scenario import from_dict
from footstep_ltl.solvers import solve as solve_model
from footstep_ltl.verify import objective as plan_cost
from footstep_ltl import warmstart

SECTOR = "tight+theta+prune+adj+mc+sector"
OLD = "tight+theta+prune+adj+mc"


def test_sectors_cover_the_range_and_make_sin_cos_affine():
    secs = sectors(*THETA_RANGE)
    assert len(secs) == 7 and secs[0].lo == THETA_RANGE[0] and secs[-1].hi == THETA_RANGE[1]
    for a, b in zip(secs, secs[1:]):
        assert a.hi == b.lo
    for sg in secs:
        for t in (sg.lo, sg.mid, sg.hi):
            assert abs(sg.gs * t + sg.hs - pwl(SIN_SEGMENTS, t)) < 1e-12
            assert abs(sg.gc * t + sg.hc - pwl(COS_SEGMENTS, t)) < 1e-12


@pytest.mark.parametrize("formula", ["R1 U R2", "F R4 & G !R3", "G(R2 -> X R4)"])
def test_sector_keeps_the_optimum(quad, formula):
    sc = quad.with_(formula=formula, horizon=6)
    ref = api.solve(sc, "direct-tight", "paper", relaxation=False, warm_start="off")
    for form, ws in ((SECTOR, "off"), (SECTOR, "on"), (OLD, "on")):
        r = api.solve(sc, "direct-tight", form, relaxation=False, warm_start=ws)
        assert r["status"] == ref["status"], (form, ws)
        if ref["status"] == "optimal":
            tol = 1e-6 * max(1, ref["objective"]) + (r["gap"] + ref["gap"]) * max(1, ref["objective"])
            assert abs(r["objective"] - ref["objective"]) <= tol, (form, ws)
            assert r["plan_ok"] and r["trace_ok"]


def _walk(seed: int, N: int):
    """A random plan that meets the circles exactly as the model states them: headings turning
    by up to max_turn, each step at the lens centre of the rotated, scaled circles (distance
    0.45 from both centres, within r / nu for every nu the sin/cos polygon takes)."""
    rng = random.Random(seed)
    poses = [(0.0, 0.6, 0.0), (0.0, 0.0, 0.0)]
    turn = math.pi / 8
    drift = rng.choice((-1, 1))
    for k in range(2, N):
        x, y, t = poses[-1]
        c, s = pwl(COS_SEGMENTS, t), pwl(SIN_SEGMENTS, t)
        lateral = -0.35 if k % 2 else 0.35            # a right foot (odd k) steps to the right
        fwd = rng.uniform(-0.05, 0.05)
        dx, dy = c * fwd - s * lateral, s * fwd + c * lateral
        nt = min(max(t + turn * rng.uniform(0.3, 1.0) * drift, THETA_RANGE[0]), THETA_RANGE[1])
        if nt in THETA_RANGE:
            drift = -drift
        poses.append((x + dx, y + dy, nt))
    return poses


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_sector_rows_cut_off_no_plan(seed):
    """Every row of the lever is a valid inequality: a plan of the base model, its poses fixed
    in the model with the lever, stays feasible at its own cost."""
    N = 12
    poses = _walk(seed, N)
    xs, ys = [p[0] for p in poses], [p[1] for p in poses]
    sc = from_dict({"name": "walk", "horizon": N, "formula": "true", "goal": list(poses[-1]),
                    "start": {"left": list(poses[0]), "right": list(poses[1])},
                    "regions": [{"name": "R0", "box": [min(xs) - 1, max(xs) + 1, min(ys) - 1, max(ys) + 1]}]},
                   "walk")
    thetas = [p[2] for p in poses]
    assert len({sg for t in thetas for sg in range(7) if sectors(*THETA_RANGE)[sg].lo <= t <= sectors(*THETA_RANGE)[sg].hi}) >= 3
    cost = plan_cost(sc, poses)
    for form in (OLD, SECTOR):
        fm = build_footstep(sc, form)
        m = fm.model
        fix = {}
        for k in range(2, N):
            for var, v in ((fm.x[k], poses[k][0]), (fm.y[k], poses[k][1]), (fm.theta[k], poses[k][2])):
                fix[m.var_index(var)] = v
        r = solve_model(m.fixed(fix), time_limit=60)
        assert r.status == "optimal", form
        assert abs(r.objective - cost) < 1e-5 * max(1.0, cost), form


def test_sector_tightens_the_relaxation(until_small):
    sc = until_small.with_(horizon=9)
    old = api.build(sc, "direct-tight", OLD).model
    new = api.build(sc, "direct-tight", SECTOR).model
    r_old = solve_model(old, relax=True).objective
    r_new = solve_model(new, relax=True).objective
    opt = api.solve(sc, "direct-tight", SECTOR, relaxation=False)["objective"]
    assert r_old + 0.1 < r_new <= opt + 1e-6


def test_heading_profiles_turn_where_they_say(until_small):
    fm = api.build(until_small, "direct-tight", SECTOR).fm
    prof = warmstart.heading_profiles(fm)
    tg, T, N = until_small.goal[2], until_small.max_turn, fm.N
    n = math.ceil(tg / T - 1e-9)
    assert prof["ramp"][1] == 0.0 and abs(prof["ramp"][-1] - tg) < 1e-12
    assert all(t == 0.0 for t in prof["late"][: N - n])
    assert abs(prof["late"][-1] - tg) < 1e-12 and abs(prof["early"][1 + n] - tg) < 1e-12
    for p in prof.values():   # every profile turns by at most max_turn per step
        assert all(abs(b - a) <= T + 1e-12 for a, b in zip(p, p[1:]))


def test_warm_start_plan_is_a_plan_of_the_full_model(until_small):
    until_small = until_small.with_(horizon=9)   # at N = 7 no profile's heading reaches R3
    inst = api.build(until_small, "direct-tight", SECTOR)
    # SCIP's CPU clock and the warm start's largest budget (10 s of CPU for the relaxation and
    # four restricted MIPs that take about 0.5 s each here): other processes on the machine
    # slow the wall clock, not this process's CPU time, so no load reaches the limit
    cpu = {"timing/clocktype": 1}
    ws = warmstart.warm_start(inst, "scip", time_limit=600, settings=cpu)
    assert ws.values is not None and ws.profile in warmstart.PROFILES
    m = inst.model
    # the plan meets every row of the full model: fixing its binaries leaves it feasible at its cost
    fixed = m.fixed({i: round(ws.values[i]) for i, t in enumerate(m.vtype) if t == "B"})
    r = solve_model(fixed)
    assert r.status == "optimal" and r.objective <= ws.objective + 1e-6
    row = api.solve(until_small, "direct-tight", SECTOR, relaxation=False, warm_start="on", settings=cpu)
    assert row["objective"] <= ws.objective + 1e-9
    assert row["warmstart_objective"] is not None and row["warmstart_seconds"] > 0
    assert row["solve_seconds"] >= row["warmstart_seconds"]
    # every restricted solve finished within its share: the plan does not depend on the clock
    assert not ws.clock_bound and row["warmstart_clock_bound"] is False
    assert all(status != "time_limit" for _, status, _ in ws.tried)


def test_the_shift_neighbourhood_frees_the_neighbours_segments_only(until_small):
    """Footstep k keeps the segments of the plan's thetas at k-1, k and k+1; every other S and
    C segment of k is fixed at 0, and nothing of the fixed footsteps 0 and 1 is touched."""
    from footstep_ltl.encodings.geometry import COS_SEGMENTS, SIN_SEGMENTS
    fm = api.build(until_small.with_(horizon=9), "direct-tight", SECTOR).fm
    m = fm.model
    thetas = [0.0, 0.0, 0.0, 0.0, 0.0, 0.8, 1.2, 1.5707963, 1.5707963]
    fix = warmstart.shift_fixings(fm, thetas)
    assert set(fix.values()) == {0.0}
    for k in range(2, fm.N):
        near = thetas[k - 1:k + 2]
        for segs, B in ((SIN_SEGMENTS, fm.S), (COS_SEGMENTS, fm.C)):
            free = {l for l, z in enumerate(B[k]) if m.var_index(z) not in fix}
            assert free == {warmstart._segment(segs, t) for t in near}, (k, free)
    # the turn one footstep sooner: footstep 4 may take footstep 5's segments (0.8 rad)
    assert warmstart._segment(COS_SEGMENTS, 0.8) != warmstart._segment(COS_SEGMENTS, 0.0)
    assert m.var_index(fm.C[4][warmstart._segment(COS_SEGMENTS, 0.8)]) not in fix


def test_the_shift_neighbourhood_keeps_the_plans_own_segment_at_a_breakpoint(until_small):
    """theta = 1 lies in two sin segments ([-1, 1] and [1, pi - 1]); a plan that chose the
    second keeps it free, or the restricted model would cut off the plan it starts from."""
    from footstep_ltl.encodings.geometry import SIN_SEGMENTS
    fm = api.build(until_small.with_(horizon=9), "direct-tight", SECTOR).fm
    m = fm.model
    thetas = [0.0, 0.0] + [1.0] * (fm.N - 2)
    first, second = warmstart._segment(SIN_SEGMENTS, 1.0), 3
    assert first == 2 and SIN_SEGMENTS[second][0] == 1.0
    values = [0.0] * m.n_vars
    for k in range(2, fm.N):
        values[m.var_index(fm.S[k][second])] = 1.0
    assert m.var_index(fm.S[4][second]) in warmstart.shift_fixings(fm, thetas)
    assert m.var_index(fm.S[4][second]) not in warmstart.shift_fixings(fm, thetas, values)


def test_the_shift_rounds_keep_a_plan_of_the_full_model_no_worse(until_small):
    """With +shift the warm start's plan is still a plan of the full model (the rounds only fix
    segments at 0), never worse than the profiles' best, and named by its rounds."""
    inst = api.build(until_small.with_(horizon=9), "direct-tight", SECTOR)
    plain = warmstart.warm_start(inst, "scip", time_limit=30)
    ws = warmstart.warm_start(inst, "scip", time_limit=30, shift=True)
    assert ws.objective <= plain.objective + 1e-9
    assert [t[0] for t in ws.tried[:len(plain.tried)]] == [t[0] for t in plain.tried]
    assert any(name.startswith("shift") for name, _, _ in ws.tried)
    m = inst.model
    fixed = m.fixed({i: round(ws.values[i]) for i, t in enumerate(m.vtype) if t == "B"})
    r = solve_model(fixed)
    assert r.status == "optimal" and r.objective <= ws.objective + 1e-6
    assert warmstart.wanted("auto+shift", 12) and not warmstart.wanted("auto+shift", 11)
    assert warmstart.wanted("on+shift", 3) and warmstart.shifts("on+shift") and not warmstart.shifts("on")
    row = api.solve(until_small.with_(horizon=9), "direct-tight", SECTOR, relaxation=False, warm_start="on+shift")
    assert row["status"] == "optimal" and row["objective"] <= ws.objective + 1e-9


def test_a_warm_start_cut_by_its_budget_says_that_its_plan_depends_on_the_clock(until_small):
    """The restricted solves share a time budget: where one stops at its share, or a profile
    gets no time, another machine (or the same one busier) may end with another plan, and the
    search that starts from it differs. The row says so."""
    inst = api.build(until_small.with_(horizon=9), "direct-tight", SECTOR)
    ws = warmstart.warm_start(inst, "scip", time_limit=0.05)  # a budget of 0.01 s
    assert ws.clock_bound


def test_time_limit_covers_the_warm_start(until_small, monkeypatch):
    """The warm start and the search share one limit: the warm start gets what the build left
    of it, and the search from its plan what the warm start left. Asserted on the limits handed
    over (spied), not on a time measured: no machine's speed or load changes the verdict."""
    seen = {"warm": [], "search": []}
    real_ws, real_solve = warmstart.warm_start, api.solvers.solve

    def ws_spy(inst, solver, time_limit, *a, **k):
        ws = real_ws(inst, solver, time_limit, *a, **k)
        seen["warm"].append((time_limit, ws.seconds))
        return ws

    def solve_spy(model, solver=None, **k):
        if "initial" in k:  # the search from the warm start's plan (None when it found none)
            seen["search"].append(k["time_limit"])
        return real_solve(model, solver, **k)
    monkeypatch.setattr(warmstart, "warm_start", ws_spy)
    monkeypatch.setattr(api.solvers, "solve", solve_spy)
    sc = until_small.with_(horizon=13)
    row = api.solve(sc, "direct-tight", SECTOR, time_limit=2.0, relaxation=False, warm_start="on")
    assert row["status"] in ("time_limit", "optimal")
    (ws_limit, ws_seconds), = seen["warm"]
    search, = seen["search"]
    assert ws_limit <= 2.0 and search <= max(0.01, ws_limit - ws_seconds) + 1e-9, seen
    if row["status"] == "time_limit" and row["objective"] is not None:
        assert row["plan_ok"]


def test_auto_warm_start_only_on_long_horizons(quad):
    short = api.solve(quad.with_(formula="F R4", horizon=5), "direct-tight", relaxation=False)
    assert short.get("warmstart_seconds") is None
    assert warmstart.wanted("auto", warmstart.AUTO_HORIZON) and not warmstart.wanted("auto", 11)
    assert warmstart.wanted("on", 3) and not warmstart.wanted("off", 40)
    with pytest.raises(Exception):
        api.solve(quad, "direct-tight", warm_start="sometimes")
