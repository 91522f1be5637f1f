"""Anytime behaviour of one solve, from its incumbent trace: the primal gap function and its
integral (T. Berthold, "Measuring the impact of primal heuristics", Operations Research
Letters 41(6), 2013), the time to get within a tolerance of a value, and the thinning of a
dual-bound trace for storage. Pure Python over lists of (time, value) pairs: the tables keep
the traces, so every number here can be recomputed from a saved table without a solver.

A trace is a list of ``[t, z]``: the solver's clock at each improving solution (or dual bound
change), in seconds from the start of the solve, presolve included, and the value then.
"""
from __future__ import annotations

import math

from .tolerances import INCUMBENT_RTOL

#: "within 1 %" of a value: the primal gap at most this
WITHIN = 0.01


def primal_gap(z: float | None, best: float) -> float:
    """Berthold's primal gap of an incumbent ``z`` against the best known value ``best``:
    1 with no incumbent (or signs that differ), 0 when equal, else |best - z| / max(|best|, |z|)."""
    if z is None or not math.isfinite(z):
        return 1.0
    if abs(best - z) <= INCUMBENT_RTOL * max(1.0, abs(best)):
        return 0.0
    if best * z < 0:
        return 1.0
    return min(1.0, abs(best - z) / max(abs(best), abs(z)))


def primal_integral(trace, best: float | None, end: float) -> float | None:
    """The integral of the primal gap function over [0, end] (seconds): 1 until the first
    incumbent, then the gap of the incumbent in force, a step function changing at each
    improving solution. None without a reference value (no solution was ever found, so the
    integral is ``end`` only against a value found elsewhere: pass it as ``best``)."""
    if best is None or not math.isfinite(best):
        return None
    total, t_prev, gap = 0.0, 0.0, 1.0
    for t, z in trace or []:
        t = min(max(float(t), 0.0), end)
        total += gap * (t - t_prev)
        t_prev, gap = t, primal_gap(z, best)
    return total + gap * max(0.0, end - t_prev)


def time_within(trace, value: float | None, tol: float = WITHIN) -> float | None:
    """The first time an incumbent's primal gap against ``value`` is at most ``tol``; None if
    never."""
    if value is None or not math.isfinite(value):
        return None
    for t, z in trace or []:
        if primal_gap(z, value) <= tol:
            return float(t)
    return None


def thin(trace, keep: int = 200) -> list:
    """At most about ``keep`` points of a monotone trace, the first and last kept, evenly
    spaced in index (a dual-bound trace can change at every node)."""
    trace = list(trace or [])
    if len(trace) <= keep:
        return trace
    step = len(trace) / (keep - 1)
    idx = sorted({min(len(trace) - 1, round(i * step)) for i in range(keep)} | {len(trace) - 1})
    return [trace[i] for i in idx]


#: decimals of the seconds in a stored trace (milliseconds), and of the times read from it
TIME_DECIMALS = 3


def rounded(trace, digits: int = 10) -> list:
    """A trace with times to milliseconds and values to ``digits`` significant digits (compact
    JSON in a table cell)."""
    return [[round(float(t), TIME_DECIMALS), float(f"{float(z):.{digits}g}")] for t, z in trace or []]
