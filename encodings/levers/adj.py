"""``adj``: a footstep's sin or cos segment is next to the previous footstep's."""
from __future__ import annotations

from ..geometry import COS_SEGMENTS, SIN_SEGMENTS
from ..model import sum_exprs
from .base import LEVERS, Lever


@LEVERS.register
class Adjacency(Lever):
    """theta moves by at most max_turn per step; a segment wider than that cannot be jumped
    over, so the segment of step k is the one of step k-1 or a neighbour (both directions):
    S[l, a] <= S[l-1, b] + S[l, b] + S[l+1, b] for (a, b) = (k, k-1) and (k-1, k)."""

    name = "adj"

    order = 40  # see the package docstring
    needs_heading = True
    description = ("segment adjacency: S[l, k] <= S[l-1, k-1] + S[l, k-1] + S[l+1, k-1] (and for "
                   "C, and backwards), valid when every segment is wider than max_turn")
    rows_after = "sincos"

    def add_rows(self, fm):
        sc, m = fm.scenario, fm.model
        for segs, B in ((SIN_SEGMENTS, fm.S), (COS_SEGMENTS, fm.C)):
            inner = segs[1:-1]  # the end segments have only one neighbour: no jump to check
            if any(hi - lo <= sc.max_turn for lo, hi, _, _ in inner):
                continue
            L = len(segs)
            for k in range(1, fm.N):
                for a, b in ((k, k - 1), (k - 1, k)):
                    for l in range(L):
                        if m.ub[m.var_index(B[a][l])] == 0.0:
                            continue
                        near = [B[b][j] for j in (l - 1, l, l + 1) if 0 <= j < L]
                        m.le(B[a][l], sum_exprs(near), f"adj[{l},{a},{b}]")
