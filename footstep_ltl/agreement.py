"""The agreement criterion: do the rows of one instance (encodings, formulations, solvers,
repeats) give the same answer?  Three verdicts: ``agree``, ``disagree`` and ``cannot judge``
(with its reasons), so that a verdict never claims more than was checked.

What is compared. Each row with a verified plan has a *judged objective* ``p``
(:func:`footstep_ltl.api.judged`): the cost of its polished plan, or of the solver's own plan
when no polish verified, recomputed from the footsteps, with that point's *residual* ``r`` (its
largest violation of a geometric row). Each row with a proof has a lower bound ``d`` on the
optimum (its dual bound, or objective minus gap). Then, for every pair:

* ``d <= p + a`` with the allowance ``a = BOUND_RTOL |p| + sigma r``: a point that violates the
  rows by ``r`` can be cheaper than the plan's optimum by at most ``sigma r`` to first order,
  ``sigma`` being the sum of the multipliers of the plan's fixed QCQP (its sensitivity, from the
  polish's conic solve). The allowance is capped at ``ALLOWANCE_CAP |p|``: a bound above ``p``
  by more than the cap but within ``a`` cannot be judged (the plan is too inexact to tell), by
  more than ``a`` it disagrees;
* the same proven status everywhere, no error, every optimal plan's trace verified, no plan
  where another row proved infeasibility;
* two rows with the same discrete plan of the same footstep model, polished by the same route,
  have the same polished cost (SAME_PLAN_RTOL);
* every optimal row's judged objective ``p`` lies above its own lower bound ``d`` by at most the
  cap, or by at most ``a' = BOUND_RTOL |p| + (objective - d) + sigma r'`` (``r'`` the larger
  residual of the solver's plan and of the judged point): the solver's plan is of the same
  discrete plan, so the plan's optimum is at most ``sigma r'`` above its cost. Beyond both (or
  beyond the cap with ``sigma`` unknown) the group cannot be judged: the judged cost is not
  shown to be the optimum the row proved.

A row cannot be judged when it holds a plan without a judged objective (a table written by an
older version), or a polished value taken from another row (a cache); a group cannot be judged
when it has fewer than two answered rows, or when no row proved an answer and no plan and bound
meet.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import itertools
import math

from .encodings.footstep import DEFAULT_FORMULATION
from .status import DEFAULT_SOLVER, Status
from .tolerances import ALLOWANCE_CAP, BOUND_RTOL, SAME_PLAN_RTOL


AGREE, DISAGREE, CANNOT_JUDGE = "agree", "disagree", "cannot judge"


@dataclass
class Verdict:
    """The criterion's answer: ``verdict`` (agree, disagree, cannot judge), the ``problems``
    that make a disagreement, the ``reasons`` a group cannot be judged, and every bound-plan
    pair compared (``pairs``: bound row, plan row, bound, plan cost, allowance, excess)."""

    verdict: str
    problems: list[str] = field(default_factory=list)
    reasons: list[str] = field(default_factory=list)
    pairs: list[dict] = field(default_factory=list)

    @property
    def agree(self) -> bool:
        return self.verdict == AGREE

    @property
    def disagree(self) -> bool:
        return self.verdict == DISAGREE

    def lines(self) -> list[str]:
        """What to print under the verdict: the problems, else the reasons."""
        return self.problems if self.problems else self.reasons


def status_of(row: dict) -> Status:
    """A row's status as a :class:`Status` (rows read back from a table hold plain strings)."""
    return Status(row["status"])


def number(v):
    """A finite float, or None (rows read back from CSV carry NaN for missing numbers)."""
    if v is None or isinstance(v, bool):
        return None
    try:
        v = float(v)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _truthy(v) -> bool:
    return v is True or (isinstance(v, str) and v.strip().lower() == "true")


def lower_bound(r) -> float | None:
    """The row's proven lower bound on the optimum: the dual bound, else objective - gap."""
    if status_of(r) not in (Status.OPTIMAL, Status.TIME_LIMIT, Status.GAP_LIMIT):
        return None
    d = number(r.get("dual_bound"))
    if d is not None:
        return d
    obj, gap = number(r.get("objective")), number(r.get("gap"))
    if obj is None or gap is None:
        return None
    return obj - gap * max(1.0, abs(obj))


def label(r) -> str:
    """The row's configuration in a few words: the encoding, and the formulation and the
    solver where they are not the defaults."""
    parts = [str(r.get("encoding"))]
    for key, default in (("formulation", DEFAULT_FORMULATION), ("solver", DEFAULT_SOLVER)):
        if r.get(key, default) != default:
            parts.append(str(r[key]))
    return "/".join(parts)


def _allowance(p: float, res: float, sigma, rtol: float) -> tuple[float, float]:
    scale = max(1.0, abs(p))
    extra = 0.0 if res == 0.0 else (sigma * res if sigma is not None else math.inf)
    return rtol * scale + extra, ALLOWANCE_CAP * scale


def allowance(plan_row) -> tuple[float, float]:
    """(allowance, cap) of bounds compared with ``plan_row``'s judged objective p:
    BOUND_RTOL |p| + sensitivity * residual (inf when the residual is positive and the
    sensitivity unknown), and ALLOWANCE_CAP |p|."""
    return _allowance(float(plan_row["objective_judged"]), number(plan_row.get("judged_residual")) or 0.0,
                      number(plan_row.get("polish_sensitivity")), BOUND_RTOL)


def proof_allowance(row) -> tuple[float, float]:
    """(allowance, cap) of an optimal row's judged objective p above its own lower bound d:
    BOUND_RTOL |p| + the proof's own slack (objective - d) + sensitivity * the
    larger residual of the solver's plan and the judged point (the solver's plan, in the same
    discrete plan, violates the rows by its residual: the plan's optimum is at most sensitivity
    times that above its cost); inf when a residual is positive and the sensitivity unknown."""
    res = max(number(row.get("judged_residual")) or 0.0, number(row.get("plan_residual")) or 0.0)
    p = float(row["objective_judged"])
    allow, cap = _allowance(p, res, number(row.get("polish_sensitivity")), BOUND_RTOL)
    return allow + _proof_slack(row), cap


def _proof_slack(row) -> float:
    """How far the row's own proof leaves its plan above its bound: objective - lower bound,
    from the row's numbers (not its gap column), never negative."""
    obj, d = number(row.get("objective")), lower_bound(row)
    return 0.0 if obj is None or d is None else max(0.0, obj - d)


def judge(rows: list[dict]) -> Verdict:
    """The verdict on the rows of one instance (see the module's docstring)."""
    problems, reasons, pairs = [], [], []
    rows = [r for r in rows if status_of(r).answered]  # a licence refusal: nothing to compare
    proven = [r for r in rows if status_of(r).proven]
    for r in rows:
        st = status_of(r)
        if st == Status.ERROR:
            problems.append(f"{label(r)}: error: {r.get('message', '')}")
        if st == Status.OPTIMAL and not _truthy(r.get("trace_ok")):
            problems.append(f"{label(r)}: plan's trace fails the checkers")
        if st.has_plan and st != Status.ERROR:
            if "objective_judged" not in r:
                reasons.append(f"{label(r)}: no judged objective (a table written by an older version)")
            elif _truthy(r.get("polish_cached")):
                reasons.append(f"{label(r)}: its polished value was taken from another row")
            elif number(r.get("objective_judged")) is None:
                reasons.append(f"{label(r)}: optimal without a verified plan to judge")
    if len({status_of(r) for r in proven}) > 1:
        problems.append("status differs: " + ", ".join(f"{label(r)}={r['status']}" for r in proven))
    planned = [r for r in rows if status_of(r) != Status.ERROR and number(r.get("objective_judged")) is not None
               and not _truthy(r.get("polish_cached"))]
    for a in rows:
        d = lower_bound(a)
        if d is None:
            continue
        for b in planned:
            p = float(b["objective_judged"])
            allow, cap = allowance(b)
            excess = d - p
            pairs.append({"bound": label(a), "plan": label(b), "lower_bound": d, "plan_cost": p,
                          "allowance": min(allow, cap), "excess": excess})
            if excess <= min(allow, cap):
                continue
            if excess > allow:
                problems.append(f"{label(a)} bounds the optimum below by {d:.10g}, above the verified "
                                f"plan of {label(b)} at {p:.10g} (allowance {allow:.3g})")
            else:
                reasons.append(f"{label(a)}'s bound {d:.10g} lies above {label(b)}'s plan at {p:.10g} by "
                               f"{excess:.3g}: within that plan's residual allowance {allow:.3g} but above "
                               f"the cap {cap:.3g}")
    for r in planned:
        if status_of(r) != Status.OPTIMAL or (d := lower_bound(r)) is None:
            continue
        p = float(r["objective_judged"])
        allow, cap = proof_allowance(r)
        # within the cap, or explained by the solver plan's residual (a finite allowance): the
        # judged cost is the optimum the row proved; an unknown sensitivity explains nothing
        if p - d > cap and (not math.isfinite(allow) or p - d > allow):
            why = "its sensitivity is unknown" if not math.isfinite(allow) else f"its allowance is {allow:.3g}"
            reasons.append(f"{label(r)} proved the optimum {d:.10g}, but its plan judged by {r.get('judged_by')} "
                           f"costs {p:.10g}, above by {p - d:.3g}: more than the cap {cap:.3g}, and {why}, "
                           f"so that cost is not shown to be the optimum")
    for a, b in itertools.combinations(planned, 2):
        pa, pb = number(a.get("objective_polished")), number(b.get("objective_polished"))
        if pa is None or pb is None or not a.get("discrete_plan") or a.get("discrete_plan") != b.get("discrete_plan"):
            continue
        if a.get("polish_route") == b.get("polish_route") and abs(pa - pb) > SAME_PLAN_RTOL * max(1.0, abs(pa)):
            problems.append(f"same discrete plan, polished objectives differ: {label(a)}={pa:.12g} "
                            f"{label(b)}={pb:.12g}")
    for r in planned:
        for o in proven:
            if status_of(o) == Status.INFEASIBLE:
                problems.append(f"{label(r)} found a plan, {label(o)} proved infeasibility")
    if len(rows) < 2:
        reasons.append(f"{len(rows)} answered row{'s' if len(rows) != 1 else ''}: nothing to compare")
    elif not proven and not pairs:
        reasons.append("no row proved an answer, and no bound meets a plan")
    verdict = DISAGREE if problems else (CANNOT_JUDGE if reasons else AGREE)
    return Verdict(verdict, problems, list(dict.fromkeys(reasons)), pairs)
