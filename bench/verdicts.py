"""The verdicts of a table's groups of runs: every encoding, formulation, solver and repeat
of one instance must give the same answer (:func:`footstep_ltl.api.agree`)."""
from __future__ import annotations

import math

from .. import api
from ..status import Status


def group_verdicts(rows: list[dict], by=("suite", "case")) -> list[tuple]:
    """(group key, Verdict) for each group of rows: every encoding, formulation, solver and
    repeat of one instance (a case of one content: its instance digest) must give the same
    answer. Rows of infrastructure errors are not compared (:func:`infra_failures` lists them)."""
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        groups.setdefault(tuple(r.get(k) for k in by) + (r.get("instance_digest"),), []).append(r)
    out = []
    for key, rs in groups.items():
        for r in rs:  # rows read back from CSV carry NaN for missing numbers
            for k in ("objective", "gap"):
                if isinstance(r.get(k), float) and math.isnan(r[k]):
                    r[k] = None
        out.append((key[:-1], api.agree(rs)))
    return out


def group_agreement(rows: list[dict], by=("suite", "case")) -> list[tuple]:
    """(group key, problems) for each group of rows that disagree."""
    return [(key, v.problems) for key, v in group_verdicts(rows, by) if v.disagree]


def infra_failures(rows: list[dict]) -> list[dict]:
    """The rows that failed for the machine's sake (status infra_error)."""
    return [r for r in rows if r.get("status") == Status.INFRA_ERROR]
