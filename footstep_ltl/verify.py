"""Re-verification of every plan, outside the solver.

Geometry (each footstep in its assigned region, the fixed stance, turning bound and theta
range, the start's heading at every footstep under a fixed heading, two-circle reachability with the piecewise-linear sin/cos recomputed from theta), the
objective recomputed from the footsteps, and the region trace checked against the formula
twice, independently: by the recursive LTLf evaluator (formula.holds) and by running the word
through Spot's DFA for the formula.
"""
from __future__ import annotations

import functools
import math
import time

from . import formula as fl
from .errors import TranslationTimeout
from .limits import DEFAULT_TRANSLATE_LIMIT
from .timelimit import timeout_error, with_time_limit
from .tolerances import SEGMENT_TOL, VERIFY_OBJ_RTOL, VERIFY_ONEHOT_TOL, VERIFY_TOL

# The checker's own copy of the model's data, written from the LTL paper's tables of the
# piecewise-linear sin and cos (as in Deits & Tedrake's planner) and not imported from the
# encodings, so that a slip there is not hidden by the same slip here.
_PI = math.pi
_SIN = [(-_PI, 1 - _PI, lambda t: -t - _PI), (1 - _PI, -1, lambda t: -1.0), (-1, 1, lambda t: t),
        (1, _PI - 1, lambda t: 1.0), (_PI - 1, _PI, lambda t: -t + _PI)]
_COS = [(-_PI, -1 - _PI / 2, lambda t: -1.0), (-1 - _PI / 2, 1 - _PI / 2, lambda t: t + _PI / 2),
        (1 - _PI / 2, _PI / 2 - 1, lambda t: 1.0), (_PI / 2 - 1, _PI / 2 + 1, lambda t: -t + _PI / 2),
        (_PI / 2 + 1, _PI, lambda t: -1.0)]
THETA_RANGE = (-_PI / 2, _PI)   # the scripts' rows theta <= pi, -theta <= pi/2


def _pwl(table, t: float) -> float:
    for lo, hi, f in table:
        if lo - SEGMENT_TOL <= t <= hi + SEGMENT_TOL:
            return f(t)
    raise ValueError(f"theta {t} outside [-pi, pi]")


def _alternating(k: int) -> str:
    return "left" if k % 2 == 0 else "right"


def _centres(offsets, which: str):
    """Offsets are given for a right foot after a left one; a left foot mirrors them in y."""
    return [(px, py if which == "right" else -py) for px, py in offsets]


def objective(scenario, poses) -> float:
    """The paper's cost: (f_N - g)' Q (f_N - g) + sum_j (f_{j+1} - f_j)' R (f_{j+1} - f_j)."""
    goal = sum(q * (a - g) ** 2 for q, a, g in zip(scenario.goal_weight, poses[-1], scenario.goal))
    steps = sum(w * (a - b) ** 2 for p, q in zip(poses[1:], poses[:-1])
                for w, a, b in zip(scenario.step_weight, p, q))
    return goal + steps


TOL = VERIFY_TOL
OBJ_RTOL = VERIFY_OBJ_RTOL


def extract_plan(fm, values):
    """(poses, trace, feet) from a solution vector of the model built on ``fm``; trace None if
    H is not one-hot integral."""
    poses = [(fm.x[k].value(values), fm.y[k].value(values), fm.theta[k].value(values))
             for k in range(fm.N)]
    trace = []
    for k in range(fm.N):
        hs = {r: fm.H[r][k].value(values) for r in fm.H}
        on = [r for r, v in hs.items() if v > 0.5]
        if len(on) != 1 or any(min(abs(v), abs(1 - v)) > VERIFY_ONEHOT_TOL for v in hs.values()):
            return poses, None, fm.feet_of(values)
        trace.append(on[0])
    return poses, trace, fm.feet_of(values)


def check_geometry(scenario, poses, trace, feet=None, tol: float = None) -> list[str]:
    """Every geometric constraint of the footstep model, recomputed from the poses; ``feet``
    (the foot of each footstep) defaults to the fixed alternation; ``tol`` (default TOL) is the
    allowed violation of each row."""
    tol = TOL if tol is None else tol
    return [msg for amount, msg in violations(scenario, poses, trace, feet) if amount > tol]


def residual(scenario, poses, trace, feet=None) -> float:
    """The plan's largest violation of a geometric row (region, theta range, fixed stance,
    turn, reachability circle), in the rows' own units (metres, radians); 0 for a plan that
    satisfies every row exactly, inf for one whose discrete choices are wrong."""
    return max((amount for amount, _ in violations(scenario, poses, trace, feet)), default=0.0)


def violations(scenario, poses, trace, feet=None) -> list[tuple[float, str]]:
    """(amount, message) for every geometric row of the plan that is violated at all
    (amount > 0); discrete faults (wrong feet, H not one-hot) have amount inf."""
    sc = scenario
    out = []
    if trace is None:
        return [(math.inf, "H is not one-hot and integral")]
    feet = feet or [_alternating(k) for k in range(len(poses))]
    if feet[:2] != ["left", "right"]:
        out.append((math.inf, "the fixed footsteps are not left then right"))
    if not sc.contact_ordering and feet != [_alternating(k) for k in range(len(poses))]:
        out.append((math.inf, "feet do not alternate"))
    if sc.contact_ordering is True:
        for k in range(1, len(feet)):
            if feet[k] == feet[k - 1]:
                out.append((math.inf, f"footsteps {k} and {k + 1} are both {feet[k]} (alternation required)"))
    for k, ((x, y, th), r) in enumerate(zip(poses, trace)):
        reg = sc.region(r)
        out.append((float(max(reg.A @ (x, y) - reg.b)),
                    f"footstep {k + 1} at ({x:.4f}, {y:.4f}) is outside its region {r}"))
        out.append((max(THETA_RANGE[0] - th, th - THETA_RANGE[1]),
                    f"footstep {k + 1}: theta {th:.4f} outside [{THETA_RANGE[0]:.4f}, {THETA_RANGE[1]:.4f}]"))
    for k, pose in ((0, sc.start_left), (1, sc.start_right)):
        out.append((max(abs(a - b) for a, b in zip(poses[k], pose)), f"footstep {k + 1} is not at its fixed start pose"))
    if getattr(sc, "heading", "free") == "fixed":  # every footstep at the start's heading
        for k, (_, _, th) in enumerate(poses):
            for start in (sc.start_left, sc.start_right):
                out.append((abs(th - start[2]), f"footstep {k + 1}: theta {th:.6f} is not the start's "
                                                f"heading {start[2]:.6f} (the heading is fixed)"))
    for k in range(1, len(poses)):
        turn = poses[k][2] - poses[k - 1][2]
        out.append((abs(turn) - sc.max_turn, f"footstep {k + 1}: turn {turn:.4f} exceeds {sc.max_turn:.4f}"))
    for k in range(2, len(poses)):
        x0, y0, th0 = poses[k - 1]
        # a theta beyond its range is reported above; within the tolerance (a solver may put
        # theta at pi + 1e-8) the rotation is that of the range's end
        th0 = min(max(th0, THETA_RANGE[0]), THETA_RANGE[1])
        c, s = _pwl(_COS, th0), _pwl(_SIN, th0)
        circles = [(sc.offsets, sc.radii, "reachability")]
        stride = sc.region(trace[k]).stride
        if stride is not None:
            circles.append((stride[0], stride[1], f"{trace[k]}'s stride"))
        for offsets, radii, what in circles:
            for (px, py), rad in zip(_centres(offsets, feet[k]), radii):
                cx, cy = x0 + c * px - s * py, y0 + s * px + c * py
                d = math.hypot(poses[k][0] - cx, poses[k][1] - cy)
                out.append((d - rad, f"footstep {k + 1}: {d:.5f} from a {what} centre, radius {rad}"))
    return [(a, m) for a, m in out if a > 0]


def check_trace(formula, trace, regions, feet=None, semantics="ltlf",
                translate_time_limit=DEFAULT_TRANSLATE_LIMIT) -> tuple[bool, list[str]]:
    """Both trace checks; returns (ok, errors). The automaton check is Spot's own: the plan
    as a lasso word intersected with Spot's automaton for the formula (stutter: the trace then
    its last letter forever, against ``translate(f)``; LTLf: the trace with the alive
    proposition, then !alive forever, against ``translate(from_ltlf(f))``). It shares no code
    with the product encodings' tabulated automata."""
    key = (str(formula), tuple(trace), tuple(feet or ()), tuple(regions), semantics)
    if key in _TRACE_CACHE:  # the same trace checked before (another encoding's plan)
        return _TRACE_CACHE[key]
    errors = []
    ev = fl.holds(formula, trace, feet, semantics)
    letters = fl.alphabet(regions, formula)
    w = fl.word(trace, feet, letters)
    try:
        aut_ok = spot_accepts(formula, w, letters, semantics, translate_time_limit)
    except TranslationTimeout as exc:
        return False, [f"trace check by automaton impossible: {exc}"]
    if not ev:
        errors.append(f"trace violates the formula ({semantics} evaluator)")
    if not aut_ok:
        errors.append("trace rejected by Spot's automaton")
    if ev != aut_ok:
        errors.append("the two trace checkers disagree")
    if len(_TRACE_CACHE) > 4096:
        _TRACE_CACHE.clear()
    _TRACE_CACHE[key] = (ev and aut_ok, list(errors))
    return ev and aut_ok, errors


#: verdicts of check_trace by (formula, trace, feet, regions, semantics): deterministic, so a
#: plan with the same trace as an earlier one is not checked again
_TRACE_CACHE: dict = {}
#: Spot's verdicts by (formula, semantics, word), kept by :func:`spot_accepts_all` (the words
#: of many plans checked against one translation by :func:`prefetch`)
_SPOT_VERDICTS: dict = {}
#: (formula, semantics) -> (limit, message) of a trace check that Spot did not finish: a later
#: check of the same formula within no more time is not tried again (an incumbent after another)
_IMPOSSIBLE: dict = {}


#: (formula, semantics) -> Spot's options under which its trace-check translation finished
#: within FAST_SECONDS in a bounded child: checked in this process from then on
_FAST: dict = {}
#: seconds of translation below which a formula's trace check needs no bounded process
FAST_SECONDS = 0.05
#: how many trace-check automata of the formulas in _FAST a process keeps
AUTOMATA_CACHE_SIZE = 64


def clear_caches() -> None:
    """Forget every verdict, every unfinished check and every kept translation of this process."""
    _TRACE_CACHE.clear()
    _SPOT_VERDICTS.clear()
    _IMPOSSIBLE.clear()
    _FAST.clear()
    _kept_translation.cache_clear()


ALIVE = "__alive"
#: the trace check's process may grow by this many bytes
MEMORY_LIMIT = 2 * 1024 ** 3


#: Spot's translation options for the trace check, tried in this order, each in its own
#: bounded process: ``("low", "any")`` skips Spot's automaton reductions (a word is checked
#: as well against a large automaton) and is the fastest on most formulas (ccj-alpha at
#: k = 8: 0.02 s, where "high" needs 68 s), but not on all (fair visit at k = 8: 43 s, where
#: "high" needs 17 s); so it gets QUICK_SECONDS and Spot's default the rest of the limit
CHECK_OPTIONS = (("low", "any"), ())
#: seconds of the trace check's limit for its first translation option
QUICK_SECONDS = 2.0


def spot_accepts(formula, w, letters, semantics="ltlf", time_limit: float | None = DEFAULT_TRANSLATE_LIMIT) -> bool:
    """Spot's own verdict on the word ``w`` (a list of letters): the lasso word intersected with
    Spot's automaton for the formula, in a process bounded by ``time_limit`` in all (None: no
    bound), first with Spot's fastest translation for QUICK_SECONDS, then with its default."""
    return spot_accepts_all(formula, [w], letters, semantics, time_limit)[0]


def spot_accepts_all(formula, words, letters, semantics="ltlf", time_limit: float | None = DEFAULT_TRANSLATE_LIMIT) -> list[bool]:
    """:func:`spot_accepts` for several words against one translation of the formula. The
    verdicts this process knows are not computed again; a formula whose check Spot did not
    finish within ``time_limit`` or more raises TranslationTimeout at once (its time goes to
    translating the formula, whatever the word)."""
    text = str(formula)
    words = [tuple(w) for w in words]
    todo = [w for w in dict.fromkeys(words) if (text, semantics, w) not in _SPOT_VERDICTS]
    if todo:
        failed = (text, semantics)
        if time_limit is not None and _IMPOSSIBLE.get(failed, (-1.0, ""))[0] >= time_limit:
            raise TranslationTimeout(_IMPOSSIBLE[failed][1])
        try:
            verdicts = _bounded_accepts(text, todo, letters, semantics, time_limit)
        except TranslationTimeout as exc:
            if time_limit is not None:
                _IMPOSSIBLE[failed] = (time_limit, str(exc))
            raise
        if len(_SPOT_VERDICTS) > 4096:
            _SPOT_VERDICTS.clear()
        _SPOT_VERDICTS.update({(text, semantics, w): v for w, v in zip(todo, verdicts)})
    return [_SPOT_VERDICTS[(text, semantics, w)] for w in words]


def _bounded_accepts(text, words, letters, semantics, time_limit) -> list[bool]:
    """Spot's verdicts in a bounded process: its fastest translation for QUICK_SECONDS, then
    its default for the rest of ``time_limit``. A formula whose translation took at most
    FAST_SECONDS there is checked in this process from then on (the same translation, so no
    limit can bind), its automaton kept: a run's checks then start no process."""
    args = (text, [list(w) for w in words], letters, semantics)
    if time_limit is None and MEMORY_LIMIT is None:
        return _spot_accepts_now(*args)
    fast = _FAST.get((text, semantics))
    if fast is not None:
        return _spot_accepts_now(*args, fast, keep=True)
    start = time.perf_counter()
    quick = QUICK_SECONDS if time_limit is None else min(QUICK_SECONDS, time_limit / 2)
    try:
        return _remember_fast(text, semantics, CHECK_OPTIONS[0], with_time_limit(
            _spot_accepts_timed, args + (CHECK_OPTIONS[0],), quick, "checking the trace",
            memory_limit=MEMORY_LIMIT))
    except TranslationTimeout:
        pass
    rest = None if time_limit is None else max(time_limit - (time.perf_counter() - start), quick)
    try:
        return _remember_fast(text, semantics, CHECK_OPTIONS[1], with_time_limit(
            _spot_accepts_timed, args + (CHECK_OPTIONS[1],), rest, "checking the trace",
            memory_limit=MEMORY_LIMIT))
    except TranslationTimeout as exc:
        if getattr(exc, "seconds", None) is None:  # the memory limit: its own message
            raise
        raise timeout_error("checking the trace", time_limit) from None


def _remember_fast(text, semantics, options, answer) -> list[bool]:
    verdicts, seconds = answer
    if seconds <= FAST_SECONDS:
        _FAST[(text, semantics)] = options
    return verdicts


def prefetch(formula, plans, regions, semantics="ltlf", time_limit: float | None = DEFAULT_TRANSLATE_LIMIT) -> None:
    """Spot's verdicts on the words of ``plans`` (pairs (trace, feet)), in one bounded process
    that translates the formula once (a run's incumbents: one translation, not one per plan);
    the plans' checks then read them (:func:`spot_accepts_all`), or, when Spot did not
    finish, report it without trying again."""
    letters = fl.alphabet(regions, formula)
    words = [fl.word(t, f, letters) for t, f in plans if t is not None]
    try:
        spot_accepts_all(formula, words, letters, semantics, time_limit)
    except TranslationTimeout:
        pass


def _spot_accepts_timed(text, words, letters, semantics, options=()) -> tuple[list[bool], float]:
    """:func:`_spot_accepts_now` and the seconds its translation took (in the bounded child)."""
    t0 = time.perf_counter()
    _translation(text, semantics, options)
    seconds = time.perf_counter() - t0
    return _spot_accepts_now(text, words, letters, semantics, options, keep=True), seconds


def _translation(text, semantics, options, keep: bool = True):
    """Spot's automaton of the formula for the trace check (from_ltlf's alive proposition
    under ltlf), kept per (text, semantics, options) when ``keep``."""
    return (_kept_translation if keep else _translate_for_check)(text, semantics, tuple(options))


def _translate_for_check(text, semantics, options):
    import spot
    formula = spot.formula(text)
    return spot.translate(formula if semantics == "stutter" else spot.from_ltlf(formula, ALIVE), *options)


_kept_translation = functools.lru_cache(maxsize=AUTOMATA_CACHE_SIZE)(_translate_for_check)


def _spot_accepts_now(text, words, letters, semantics, options=(), keep: bool = False) -> list[bool]:
    import spot
    formula = spot.formula(text)
    props = sorted({p for a in letters for p in a} | set(fl.atoms(formula)))

    def cube(a, extra=()):
        return " & ".join([p if p in a else f"!{p}" for p in props] + list(extra))

    aut = _translation(text, semantics, options, keep)
    if semantics == "stutter":  # the trace, then its last letter forever
        def lasso(w):
            return [cube(a) for a in w[:-1]] + [f"cycle{{{cube(w[-1])}}}"]
    else:  # the trace with the alive proposition, then !alive forever
        dead = " & ".join([f"!{p}" for p in props] + [f"!{ALIVE}"])

        def lasso(w):
            return [cube(a, [ALIVE]) for a in w] + [f"cycle{{{dead}}}"]
    return [bool(spot.parse_word("; ".join(lasso(w))).as_automaton().intersects(aut)) for w in words]


def verify(scenario, formula, poses, trace, objective_value, feet=None, semantics="ltlf",
           translate_time_limit: float | None = DEFAULT_TRANSLATE_LIMIT, optimal: bool = True) -> dict:
    """All checks of a reported plan: {'plan_ok', 'trace_ok', 'errors', 'objective_check'}.

    The reported objective is the sum of the model's epigraph variables, t >= each cost term.
    At a proven optimum every t is tight, so the reported value must equal the cost recomputed
    from the footsteps; for any other plan (an incumbent at a time limit, a heuristic's plan)
    the t may hold slack, and the reported value need only be at least the recomputed cost."""
    errors = check_geometry(scenario, poses, trace, feet)
    recomputed = objective(scenario, poses)
    if objective_value is not None:
        tol = OBJ_RTOL * max(1.0, abs(recomputed))
        if recomputed > objective_value + tol:
            errors.append(f"objective {objective_value:.6f} is below the recomputed {recomputed:.6f}")
        elif optimal and objective_value > recomputed + tol:
            errors.append(f"objective {objective_value:.6f} differs from the recomputed {recomputed:.6f}")
    trace_ok = False
    if trace is not None:
        trace_ok, terr = check_trace(formula, trace, scenario.region_names, feet, semantics,
                                     translate_time_limit)
        errors += terr
    return {"plan_ok": not errors, "trace_ok": trace_ok, "errors": errors,
            "objective_check": recomputed}
