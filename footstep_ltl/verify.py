"""Re-verification of every plan, outside the solver.

Geometry (each footstep in its assigned region, the fixed stance, turning bound and theta
range, two-circle reachability with the piecewise-linear sin/cos recomputed from theta), the
objective recomputed from the footsteps, and the region trace checked against the formula
twice, independently: by the recursive LTLf evaluator (formula.holds) and by running the word
through Spot's DFA for the formula.
"""
from __future__ import annotations

import math

from . import formula as fl
from .encodings.footstep import (COS_SEGMENTS, SIN_SEGMENTS, THETA_RANGE, circle_offsets,
                                 foot, objective_of, pwl)
from .errors import TranslationTimeout

TOL = 1e-5          # geometric feasibility (solver tolerances are 1e-6)
OBJ_RTOL = 1e-4     # objective recomputed vs reported (epigraph rows hold to 1e-6 each)


def extract_plan(fm, values):
    """(poses, trace, feet) from a solution vector of the model built on ``fm``; trace None if
    H is not one-hot integral."""
    poses = [(fm.x[k].value(values), fm.y[k].value(values), fm.theta[k].value(values))
             for k in range(fm.N)]
    trace = []
    for k in range(fm.N):
        hs = {r: fm.H[r][k].value(values) for r in fm.H}
        on = [r for r, v in hs.items() if v > 0.5]
        if len(on) != 1 or any(min(abs(v), abs(1 - v)) > 1e-4 for v in hs.values()):
            return poses, None, fm.feet_of(values)
        trace.append(on[0])
    return poses, trace, fm.feet_of(values)


def check_geometry(scenario, poses, trace, feet=None) -> list[str]:
    """Every geometric constraint of the footstep model, recomputed from the poses; ``feet``
    (the foot of each footstep) defaults to the fixed alternation."""
    sc = scenario
    errors = []
    if trace is None:
        return ["H is not one-hot and integral"]
    feet = feet or [foot(k) for k in range(len(poses))]
    if feet[:2] != ["left", "right"]:
        errors.append("the fixed footsteps are not left then right")
    if not sc.contact_ordering and feet != [foot(k) for k in range(len(poses))]:
        errors.append("feet do not alternate")
    if sc.contact_ordering is True:
        for k in range(1, len(feet)):
            if feet[k] == feet[k - 1]:
                errors.append(f"footsteps {k} and {k + 1} are both {feet[k]} (alternation required)")
    for k, ((x, y, th), r) in enumerate(zip(poses, trace)):
        if not sc.region(r).contains(x, y, TOL):
            errors.append(f"footstep {k + 1} at ({x:.4f}, {y:.4f}) is outside its region {r}")
        if not (THETA_RANGE[0] - TOL <= th <= THETA_RANGE[1] + TOL):
            errors.append(f"footstep {k + 1}: theta {th:.4f} outside [{THETA_RANGE[0]:.4f}, {THETA_RANGE[1]:.4f}]")
    for k, pose in ((0, sc.start_left), (1, sc.start_right)):
        if max(abs(a - b) for a, b in zip(poses[k], pose)) > TOL:
            errors.append(f"footstep {k + 1} is not at its fixed start pose")
    for k in range(1, len(poses)):
        if abs(poses[k][2] - poses[k - 1][2]) > sc.max_turn + TOL:
            errors.append(f"footstep {k + 1}: turn {poses[k][2] - poses[k - 1][2]:.4f} exceeds {sc.max_turn:.4f}")
    for k in range(2, len(poses)):
        x0, y0, th0 = poses[k - 1]
        c, s = pwl(COS_SEGMENTS, th0), pwl(SIN_SEGMENTS, th0)
        circles = [(sc.offsets, sc.radii, "reachability")]
        stride = sc.region(trace[k]).stride
        if stride is not None:
            circles.append((stride[0], stride[1], f"{trace[k]}'s stride"))
        for offsets, radii, what in circles:
            for (px, py), rad in zip(circle_offsets(offsets, k, feet[k]), radii):
                cx, cy = x0 + c * px - s * py, y0 + s * px + c * py
                d = math.hypot(poses[k][0] - cx, poses[k][1] - cy)
                if d > rad + TOL:
                    errors.append(f"footstep {k + 1}: {d:.5f} from a {what} centre, radius {rad}")
    return errors


def check_trace(formula, trace, regions, feet=None, semantics="ltlf",
                translate_time_limit=60.0) -> tuple[bool, list[str]]:
    """Both trace checks; returns (ok, errors). LTLf: the word through Spot's tabulated DFA.
    Stutter: the lasso word (the trace, then its last letter forever) intersected with Spot's
    Büchi automaton for the formula, by Spot itself."""
    from .automata.translate import cube, translate

    errors = []
    ev = fl.holds(formula, trace, feet, semantics)
    letters = fl.alphabet(regions, formula)
    w = fl.word(trace, feet, letters)
    try:
        if semantics == "stutter":
            import spot
            props = sorted({p for a in letters for p in a})
            cubes = [cube(a, props) for a in w]
            lasso = spot.parse_word("; ".join(cubes[:-1] + [f"cycle{{{cubes[-1]}}}"]))
            aut_ok = bool(lasso.as_automaton().intersects(spot.translate(formula)))
        else:
            aut_ok = translate(formula, letters, time_limit=translate_time_limit).run(w)
    except TranslationTimeout as exc:
        return False, [f"trace check by automaton impossible: {exc}"]
    if not ev:
        errors.append(f"trace violates the formula ({semantics} evaluator)")
    if not aut_ok:
        errors.append("trace rejected by Spot's automaton")
    if ev != aut_ok:
        errors.append("the two trace checkers disagree")
    return ev and aut_ok, errors


def verify(scenario, formula, poses, trace, objective, feet=None, semantics="ltlf") -> dict:
    """All checks of a reported plan: {'plan_ok', 'trace_ok', 'errors', 'objective_check'}."""
    errors = check_geometry(scenario, poses, trace, feet)
    recomputed = objective_of(scenario, poses)
    if objective is not None and abs(recomputed - objective) > OBJ_RTOL * max(1.0, abs(recomputed)):
        errors.append(f"objective {objective:.6f} differs from the recomputed {recomputed:.6f}")
    trace_ok = False
    if trace is not None:
        trace_ok, terr = check_trace(formula, trace, scenario.region_names, feet, semantics)
        errors += terr
    return {"plan_ok": not errors, "trace_ok": trace_ok, "errors": errors,
            "objective_check": recomputed}
