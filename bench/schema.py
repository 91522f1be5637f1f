"""Types of the suite files' keys, checked before a suite runs: a wrong type is one line
naming the file, the table and the key."""
from __future__ import annotations

import math

from ..errors import InputError
from ..scenario import MAX_HORIZON

from ..limits import MAX_SEED, MAX_TIME_LIMIT
MAX_REPEAT = 1000


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def string(v):
    return "a string" if not isinstance(v, str) or not v else None


def boolean(v):
    return "true or false" if not isinstance(v, bool) else None


def strings(v):
    ok = isinstance(v, list) and v and all(isinstance(x, str) and x for x in v)
    return "a non-empty list of strings" if not ok else None


def int_in(lo, hi):
    def check(v):
        return f"an integer from {lo} to {hi}" if not (_is_int(v) and lo <= v <= hi) else None
    return check


def ints_in(lo, hi):
    one = int_in(lo, hi)

    def check(v):
        vals = v if isinstance(v, list) else [v]
        return f"an integer from {lo} to {hi}, or a list of them" if not vals or any(one(x) for x in vals) else None
    return check


def time_limit(v):
    ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and 0 < v <= MAX_TIME_LIMIT
    return f"a number of seconds above 0 and at most {MAX_TIME_LIMIT:g}" if not ok else None


def table(v):
    return "a table" if not isinstance(v, dict) else None


def parameters(v):
    """Solver settings: a table of SCIP parameter names to values (a string, a number, or
    true/false; ``branch_priority`` a table of integers); a date or list means nothing to a
    solver."""
    def value(k, x):
        if k == "branch_priority":
            return isinstance(x, dict) and all(_is_int(p) for p in x.values())
        return isinstance(x, (str, int, float, bool))
    ok = isinstance(v, dict) and all(value(k, x) for k, x in v.items())
    return "a table of parameter names to strings, numbers or true/false" if not ok else None


def tables(v):
    return "an array of tables" if not (isinstance(v, list) and all(isinstance(x, dict) for x in v)) else None


def numbers(n):
    def check(v):
        ok = isinstance(v, list) and len(v) == n and all(
            isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in v)
        return f"a list of {n} finite numbers" if not ok else None
    return check


def size_range(v):
    ok = isinstance(v, list) and len(v) == 2 and all(_is_int(x) for x in v) and 1 <= v[0] <= v[1] <= 1000
    return "a list [a, b] of tree sizes with 1 <= a <= b <= 1000" if not ok else None


SUITE = {"name": string, "description": lambda v: "a string" if not isinstance(v, str) else None,
         "encodings": strings, "formulations": strings, "repeat": int_in(1, MAX_REPEAT),
         "seeds": int_in(1, MAX_REPEAT), "warm_starts": strings,
         "time_limit": time_limit, "solver": string, "solvers": strings, "settings": parameters,
         "cases": tables, "cross": lambda v: None if isinstance(v, dict) else tables(v), "floor": boolean}
CASE = {"name": string, "scenario": string, "formula": string, "horizon": int_in(3, MAX_HORIZON),
        "horizons": ints_in(3, MAX_HORIZON), "goal": numbers(3), "encodings": strings,
        "formulations": strings, "generator": string, "time_limit": time_limit, "settings": parameters,
        "mission": tables, "warm_starts": strings, "seeds": int_in(1, MAX_REPEAT),
        "portfolio": int_in(1, 64)}
CROSS = {"name": string, "scenario": string, "horizon": int_in(3, MAX_HORIZON),
         "random": int_in(1, 100_000), "seed": int_in(0, MAX_SEED), "size": size_range,
         "patterns": string, "formulas": string, "semantics": string, "encodings": strings,
         "part": lambda v: None if (isinstance(v, list) and len(v) == 2 and all(_is_int(x) for x in v)
                                    and 0 <= v[0] < v[1]) else "a list [first, end] of formula indices",
         "time_limit": time_limit, "formulation": string, "solver": string, "settings": parameters,
         "reference": string, "goal_seed": int_in(0, MAX_SEED), "configurations": strings}


def check(data: dict, schema: dict, where: str, extra: set[str] = frozenset()) -> None:
    """Unknown keys and wrong types of one table, each an InputError naming ``where``."""
    unknown = sorted(set(data) - set(schema) - set(extra))
    if unknown:
        raise InputError(f"{where}: unknown key(s): {', '.join(unknown)}")
    for key, fn in schema.items():
        if key in data:
            why = fn(data[key])
            if why:
                raise InputError(f"{where}: {key} must be {why}, got {data[key]!r}"[:300])
