"""The plan checker catches every kind of broken plan (so a passing check means something)."""
import copy

import spot

from footstep_ltl import api
from footstep_ltl.verify import check_geometry, verify


def _plan(quad):
    row = api.solve(quad.with_(formula="R1 U R2"), "direct-tight")
    assert row["status"] == "optimal" and row["plan_ok"] and row["trace_ok"]
    return row


def test_checker_accepts_the_solver_plan_and_rejects_tampering(quad):
    row = _plan(quad)
    f = spot.formula("R1 U R2")
    poses = [tuple(p) for p in row["footsteps"]]
    ok = verify(quad, f, poses, row["trace"], row["objective"])
    assert ok["plan_ok"] and ok["trace_ok"] and not ok["errors"]

    # a footstep moved out of its region (and out of reach)
    bad = copy.deepcopy(poses)
    bad[3] = (bad[3][0] + 1.0, bad[3][1], bad[3][2])
    errs = check_geometry(quad, bad, row["trace"])
    assert any("outside its region" in e for e in errs)
    assert any("reachability" in e for e in errs)

    # too sharp a turn
    bad = copy.deepcopy(poses)
    bad[2] = (bad[2][0], bad[2][1], bad[2][2] + 0.5)
    assert any("turn" in e for e in check_geometry(quad, bad, row["trace"]))

    # a wrong objective: above the plan's cost is wrong for an optimum, and allowed (epigraph
    # slack) for a plan that is not proven optimal; below its cost is wrong for any plan
    res = verify(quad, f, poses, row["trace"], row["objective"] + 0.01)
    assert not res["plan_ok"] and any("differs" in e for e in res["errors"])
    assert verify(quad, f, poses, row["trace"], row["objective"] + 0.01, optimal=False)["plan_ok"]
    for optimal in (True, False):
        res = verify(quad, f, poses, row["trace"], row["objective"] - 0.01, optimal=optimal)
        assert not res["plan_ok"] and any("below the recomputed" in e for e in res["errors"])

    # a trace that violates the formula (R3 before R2): both checkers reject it
    trace = list(row["trace"])
    trace[2] = "R3"
    res = verify(quad, f, poses, trace, row["objective"])
    assert not res["trace_ok"]
    assert any("ltlf evaluator" in e for e in res["errors"])
    assert any("automaton" in e for e in res["errors"])

    # the fixed start moved
    bad = copy.deepcopy(poses)
    bad[0] = (bad[0][0] + 0.01, bad[0][1], bad[0][2])
    assert any("fixed start" in e for e in check_geometry(quad, bad, row["trace"]))


def test_theta_at_its_range_end_within_the_tolerance_is_checked_not_crashed(quad):
    """A solver may return theta = pi + 8e-9 (inside its feasibility tolerance): the plan is
    checked with the rotation at pi; a theta far out of range is an error, not an exception."""
    row = _plan(quad)
    poses = [tuple(p) for p in row["footsteps"]]
    import math
    for th, ok in ((math.pi + 8.4e-9, True), (math.pi + 0.5, False), (-math.pi / 2 - 0.5, False)):
        bad = [poses[0], poses[1]] + [(x, y, th) for x, y, _ in poses[2:3]] + poses[3:]
        errs = check_geometry(quad, bad, row["trace"])
        assert ok or any("outside [" in e for e in errs)
        assert not any("outside [" in e for e in errs) if ok else True


def test_trace_check_finishes_where_spots_default_translation_is_slow():
    """ccj-alpha at k = 7: Spot's default translation of the formula takes about 10 s here,
    its reduction-free one 0.02 s; the check tries the fast one first, so a plan's trace is
    checked (accepted and rejected alike) within a 3 s limit."""
    from footstep_ltl import verify as vf
    from footstep_ltl.bench.generators.families import locations
    from footstep_ltl.bench.families import family
    locs = locations(7)
    f = spot.formula(family("ccj-alpha").formula(7, locs))
    a, b = locs[1::2], locs[0::2]
    good = a[1:8] + b[1:8]
    for trace, expected in ((good, True), (good[:-1] + [b[0]], False)):
        vf.clear_caches()
        ok, errors = vf.check_trace(f, trace, locs, None, "ltlf", 3.0)
        assert ok is expected and not any("impossible" in e for e in errors), errors


def test_the_trace_check_has_its_own_bound_not_what_the_search_left(quad, monkeypatch):
    """A plan found when the run's budget is nearly spent is checked with the full bound of a
    trace check (DEFAULT_TRANSLATE_LIMIT), not with the seconds the search left over."""
    seen = []
    real = api.verify

    def spy(*args, **kw):
        seen.append(args[7] if len(args) > 7 else kw.get("translate_time_limit"))
        return real(*args, **kw)
    monkeypatch.setattr(api, "verify", spy)
    row = api.solve(quad.with_(formula="R1 U R2"), "direct-tight", time_limit=5.0, relaxation=False)
    assert row["status"] == "optimal" and row["plan_ok"]
    assert seen and all(limit == api.DEFAULT_TRANSLATE_LIMIT for limit in seen), seen
    row = api.solve(quad.with_(formula="R1 U R2"), "direct-tight", time_limit=5.0, relaxation=False,
                    translate_time_limit=7.0)
    assert seen[-1] == 7.0


def test_the_incumbents_words_are_checked_against_one_translation(monkeypatch):
    """A run's incumbents have different traces: Spot translates the formula once for all
    of them (prefetch), and each check then reads its verdict (fair visit at k = 8 takes Spot
    about 20 s per translation here: it used to be paid once per incumbent)."""
    from footstep_ltl import verify as vf
    calls = []
    real = vf.with_time_limit

    def counting(fn, args, *rest, **kw):
        calls.append(len(args[1]))
        return real(fn, args, *rest, **kw)
    monkeypatch.setattr(vf, "with_time_limit", counting)
    monkeypatch.setattr(vf, "_TRACE_CACHE", {})
    monkeypatch.setattr(vf, "_SPOT_VERDICTS", {})
    f = spot.formula("F R1 & F R2")
    regions = ["R1", "R2", "R3"]
    traces = [["R1", "R2"], ["R3", "R1"], ["R2", "R3", "R1"], ["R3", "R3"]]
    vf.prefetch(f, [(t, None) for t in traces], regions, "ltlf", 10.0)
    assert calls == [4]                              # one child, four words
    verdicts = [vf.check_trace(f, t, regions, None, "ltlf", 10.0)[0] for t in traces]
    assert calls == [4] and verdicts == [True, False, True, False]


def test_a_prefetch_that_spot_does_not_finish_is_not_tried_again_per_plan(monkeypatch):
    from footstep_ltl import verify as vf
    from footstep_ltl.errors import TranslationTimeout
    calls = []

    def slow(fn, args, time_limit, *rest, **kw):
        calls.append(time_limit)
        raise TranslationTimeout(f"Spot did not finish checking the trace within {time_limit:g} s")
    monkeypatch.setattr(vf, "with_time_limit", slow)
    for cache in ("_TRACE_CACHE", "_SPOT_VERDICTS", "_IMPOSSIBLE"):
        monkeypatch.setattr(vf, cache, {})
    f = spot.formula("F R1 & F R2")
    traces = [["R1", "R2"], ["R3", "R1"]]
    vf.prefetch(f, [(t, None) for t in traces], ["R1", "R2", "R3"], "ltlf", 4.0)
    tried = len(calls)
    for t in traces:
        ok, errors = vf.check_trace(f, t, ["R1", "R2", "R3"], None, "ltlf", 4.0)
        assert not ok and any("impossible" in e for e in errors)
    assert len(calls) == tried == 2  # the quick translation and the default, once


def test_a_formula_that_translates_at_once_is_checked_in_process_after_its_first_bounded_check(monkeypatch):
    """The first trace check of a formula runs in a bounded child; once its translation is
    known to take no time (FAST_SECONDS) the later checks of the formula start no process, and
    give the child's verdicts. A formula not known fast is always checked in a child."""
    from footstep_ltl import formula as fl, verify as vf
    vf.clear_caches()
    # "at once" set far above any translation here, so a busy machine cannot change the verdict
    monkeypatch.setattr(vf, "FAST_SECONDS", 60.0)
    calls = []
    real = vf.with_time_limit
    monkeypatch.setattr(vf, "with_time_limit", lambda *a, **k: calls.append(a[0]) or real(*a, **k))
    letters = [("R1",), ("R2",), ("R3",)]
    words = [fl.word(t, None, letters) for t in (["R1", "R2", "R3"], ["R1", "R1", "R3"], ["R3", "R2", "R1"])]
    f = "F R3 & G !R2"
    first = vf.spot_accepts_all(f, words[:1], letters, "ltlf", 30.0)
    assert len(calls) == 1 and first == [False]
    later = vf.spot_accepts_all(f, words, letters, "ltlf", 30.0)
    assert len(calls) == 1, "a check of a formula known fast started a process"
    expected = [vf._spot_accepts_now(f, [list(w)], letters, "ltlf")[0] for w in words]
    assert later == expected == [False, True, False]
    assert vf.spot_accepts_all("F R2", words, letters, "stutter", 30.0) == [True, False, True]
    assert len(calls) == 2  # another (formula, semantics): its own bounded check first
    vf.clear_caches()
    monkeypatch.setattr(vf, "FAST_SECONDS", -1.0)  # no translation is fast enough
    for w in words:
        vf.spot_accepts_all(f, [w], letters, "ltlf", 30.0)
    assert len(calls) == 2 + 3
    vf.clear_caches()
