"""``stones``: generated stepping-stone maps and formula families (the scaling suite).

``stones(n)``: n square stepping stones on a grid, row by row, the start stance on stone R1;
the goal on the last stone. Formula families over the stones, each with a size parameter:

* ``eventually-sequence`` (d): F(Ra & F(Rb & ... F Rz)), d stones visited in order
* ``nested-until`` (d): C1 U (C2 U (... U Rz)), Ci a stone on the path or a neighbour
* ``window`` (d): F[a:a+d] Rx & G[0:a-1] !Rx, arrive within a window of d positions
"""
from __future__ import annotations

import math

from ...errors import InputError
from .base import GENERATORS, Generator, as_list, horizons

STONE = 0.45      # side of a stone (m)
PITCH = 0.5       # centre distance between neighbouring stones (m)


def stones(n: int, horizon: int, formula: str = "true") -> dict:
    """Scenario data (the TOML format, as a dict) for an n-stone map."""
    if not 2 <= n <= 100:
        raise InputError(f"stones: the number of regions must be between 2 and 100, got {n}")
    cols = math.ceil(math.sqrt(n))
    regions = []
    for i in range(n):
        r, c = divmod(i, cols)
        x0, y0 = c * PITCH, r * PITCH
        regions.append({"name": f"R{i + 1}", "box": [x0, x0 + STONE, y0, y0 + STONE]})
    last = regions[-1]["box"]
    return {
        "name": f"stones-{n}-N{horizon}",
        "description": f"{n} stepping stones in a {cols}-column grid",
        "horizon": horizon,
        "formula": formula,
        "goal": [(last[0] + last[1]) / 2, (last[2] + last[3]) / 2, 0.0],
        "start": {"left": [0.2, 0.4, 0.0], "right": [0.2, 0.05, 0.0]},
        "regions": regions,
    }


def _path(n: int, d: int) -> list[str]:
    """d + 1 stones from R1 towards the last stone, evenly spread over the numbering."""
    idx = sorted({round(i * (n - 1) / d) for i in range(d + 1)})
    return [f"R{i + 1}" for i in idx]


def family(name: str, n: int, d: int, horizon: int) -> str:
    if d < 1:
        raise InputError(f"formula family {name}: size must be at least 1, got {d}")
    stones_on_path = _path(n, d)
    if name == "eventually-sequence":
        seq = stones_on_path[1:]
        text = seq[-1]
        for s in reversed(seq[:-1]):
            text = f"({s} & F {text})"
        return f"F {text}" if len(seq) > 1 else f"F {seq[0]}"
    if name == "nested-until":
        text = stones_on_path[-1]
        for s in reversed(stones_on_path[:-1]):
            text = f"{_near(s, n)} U ({text})"
        return text
    if name == "window":
        target = stones_on_path[-1]
        a = max(2, horizon - d - 1)
        return f"F[{a}:{a + d - 1}] {target} & G[0:{a - 1}] !{target}"
    raise InputError(f"unknown formula family {name!r} (eventually-sequence, nested-until, window)")


def _near(stone: str, n: int) -> str:
    """A stone or any of the stones numbered next to it (a corridor, not a single stone)."""
    i = int(stone[1:])
    return "(" + " | ".join(f"R{j}" for j in range(max(1, i - 1), min(n, i + 1) + 1)) + ")"


@GENERATORS.register
class Stones(Generator):
    """Case keys: ``regions`` (stone counts, default [5]), ``horizons`` (default 12),
    ``family`` (default eventually-sequence) and ``size`` (default 2)."""

    name = "stones"
    keys = frozenset({"regions", "family", "size"})

    def cases(self, case):
        counts, size, fam = as_list(case.get("regions", [5])), case.get("size", 2), case.get("family",
                                                                                          "eventually-sequence")
        if not counts or not all(isinstance(n, int) and not isinstance(n, bool) for n in counts):
            raise InputError(f"stones: regions must be an integer or a list of integers, got {counts!r}")
        for n in counts:
            if not 2 <= n <= 100:
                raise InputError(f"stones: the number of regions must be between 2 and 100, got {n}")
        if isinstance(size, bool) or not isinstance(size, int) or not 1 <= size <= 100:
            raise InputError(f"stones: size must be an integer from 1 to 100, got {size!r}")
        if not isinstance(fam, str):
            raise InputError(f"stones: family must be a string, got {fam!r}")
        for n in counts:
            for N in horizons(case, 12):
                yield stones(n, int(N), family(fam, n, size, int(N))), f"{fam}-{size}-stones{n}-N{N}"
