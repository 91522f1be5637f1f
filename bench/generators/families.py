"""``families``: the encoding study's instances, a formula family of size k on a two-lane
stepping-stone map with 2k + 2 stones (:mod:`footstep_ltl.bench.families`).

``lanes(k)``: columns 0..k of two square stones each (side 0.45 m, pitch 0.5 m): Ai on the
right lane (y in [0, 0.45]), Bi on the left lane (y in [0.5, 0.95]); the start's left foot
on B0, its right foot on A0, heading 0 (walking along x); the goal at the far end of the map,
between Bk and Ak. The regions in walking order, [B0, A0, B1, A1, ...], are the families'
locations.

Horizons. Under a fixed heading each footstep lands at most ``REACH`` ahead (along x) of
the previous one (the lens of the paper's two circles is widest at sqrt(0.55^2 - 0.45^2) =
0.316 m), so reaching column c takes ceil((c PITCH - 0.2) / REACH) footsteps after the
start's right foot (at x = 0.2), one more for a family whose stones are the right lane's, and
2 (k - 1) more for the re-entries of restricted avoidance; ``ccj-alpha`` needs 2k + 2 (each
foot lands in each column 1..k, a column per stride) and ``window`` its window, 3 + k.
This is ``minimal_horizon``: the smallest feasible horizon of the fixed-heading model for
k = 1, 2, 4 and 8, found by solving (strict-ordered and fair visits at k = 8 need one more).
The feasible instance has ``minimal_horizon + MARGIN``; the infeasible variant has
``minimal_horizon - 1`` (none for ``window``, which holds when the plan's end cuts its window,
nor where that is below 3). Under the free heading the robot may turn and reach farther, so
the infeasible variant may be feasible there; the rows say which.
"""
from __future__ import annotations

import math

from ...errors import InputError
from ..families import FAMILIES, WINDOW_START, family
from ...tolerances import ROUNDING_EPS
from .base import GENERATORS, Generator, as_list

STONE = 0.45
PITCH = 0.5
#: the farthest a footstep lands ahead of the previous one along the heading (m): the lens of
#: the paper's circles (offsets (0, 0.1), (0, -0.8), radii 0.55) at its widest
REACH = math.sqrt(0.55 ** 2 - 0.45 ** 2)
MARGIN = 2
INFEASIBLE_BELOW = 1
HEADINGS = ("fixed", "free")
VARIANTS = ("feasible", "infeasible")


def lanes(k: int, horizon: int, formula: str = "true", heading: str = "fixed") -> dict:
    """Scenario data (the TOML format, as a dict) for the two-lane map with columns 0..k."""
    if not 1 <= k <= 49:
        raise InputError(f"families: k must be from 1 to 49, got {k}")
    regions = []
    for i in range(k + 1):
        x0 = i * PITCH
        regions.append({"name": f"B{i}", "box": [x0, x0 + STONE, PITCH, PITCH + STONE]})
        regions.append({"name": f"A{i}", "box": [x0, x0 + STONE, 0.0, STONE]})
    return {
        "name": f"lanes-{k}-N{horizon}",
        "description": f"two lanes of {k + 1} stepping stones each",
        "horizon": horizon,
        "formula": formula,
        "goal": [k * PITCH + STONE / 2, PITCH - (PITCH - STONE) / 2, 0.0],
        "start": {"left": [0.2, 0.6, 0.0], "right": [0.2, 0.2, 0.0]},
        "regions": regions,
        "heading": heading,
    }


def locations(k: int) -> list[str]:
    return [f"{lane}{i}" for i in range(k + 1) for lane in "BA"]


def reach(name: str, k: int) -> int:
    """The farthest column the family must visit."""
    if name in ("u-right", "u-left", "tv-uu"):
        return k // 2  # the zig-zag's stone k: column k // 2
    if name in ("restricted-avoidance", "window"):
        return 1
    return k


def minimal_horizon(name: str, k: int) -> int:
    """The horizon below which the family is infeasible on the map under the fixed heading
    (the rule in the module docstring; measured to be the smallest feasible one for k = 1,
    2, 4 and, but for strict-ordered and fair visits, which need one more, k = 8)."""
    if name == "window":
        return WINDOW_START + k + 1  # the window fits in the plan
    if name == "ccj-alpha":
        return 2 * k + 2  # each foot lands in each column 1..k, one column per stride
    c = reach(name, k)
    dist = max(0.0, c * PITCH - 0.2)  # from the right foot (x = 0.2) to column c's near edge
    steps = math.ceil(dist / REACH - ROUNDING_EPS)  # footsteps after footstep 1 to get there
    if name == "restricted-avoidance":
        steps += 2 * (k - 1)  # out of A1 and back in, k - 1 times
    if name not in ("u-right", "u-left", "tv-uu"):
        steps += 1  # the right foot's stone: a right footstep, one after the left's
    return max(3, 2 + steps)


@GENERATORS.register
class Families(Generator):
    """Case keys: ``family`` (a name or a list), ``k`` (an integer or a list, default 1..8),
    ``heading`` ("fixed", "free" or both, default both), ``variant`` ("feasible",
    "infeasible" or both, default both)."""

    name = "families"
    keys = frozenset({"family", "k", "heading", "variant"})

    def cases(self, case):
        names = as_list(case.get("family", list(FAMILIES)))
        ks = as_list(case.get("k", list(range(1, 9))))
        heads = as_list(case.get("heading", list(HEADINGS)))
        variants = as_list(case.get("variant", list(VARIANTS)))
        for n in names:
            if not isinstance(n, str):
                raise InputError(f"families: family must be a name or a list of names, got {n!r}")
            family(n)
        if not ks or not all(isinstance(k, int) and not isinstance(k, bool) and 1 <= k <= 49 for k in ks):
            raise InputError(f"families: k must be an integer from 1 to 49 or a list of them, got {ks!r}")
        for h in heads:
            if h not in HEADINGS:
                raise InputError(f"families: heading must be fixed or free (or a list), got {h!r}")
        for v in variants:
            if v not in VARIANTS:
                raise InputError(f"families: variant must be feasible or infeasible (or a list), got {v!r}")
        for n in names:
            for k in ks:
                text = family(n).formula(k, locations(k))
                low = minimal_horizon(n, k)
                for v in variants:
                    N = low + MARGIN if v == "feasible" else low - INFEASIBLE_BELOW
                    if v == "infeasible" and (N < 3 or n == "window"):
                        continue  # no such horizon (a window cut by the plan's end holds)
                    for h in heads:
                        yield lanes(k, N, text, h), f"{n}-k{k}-{v}-{h}-N{N}"
