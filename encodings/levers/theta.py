"""``theta``: the heading range of each footstep from the turning bound."""
from __future__ import annotations

from .base import LEVERS, Lever


@LEVERS.register
class ThetaRange(Lever):
    """|theta_k - theta_1| <= (k - 1) max_turn follows from the turning rows, with footstep 1
    fixed; a narrower theta range narrows the s and c bounds and fixes the segments outside it."""

    name = "theta"

    order = 10  # see the package docstring
    needs_heading = True
    description = ("theta_k within start +- (k-1) max_turn (implied by the turning rows); s, c "
                   "bounds and segment binaries from that range")

    def theta_range(self, fm, k, lo, hi):
        sc = fm.scenario
        t1 = sc.start_right[2]
        return max(lo, t1 - (k - 1) * sc.max_turn), min(hi, t1 + (k - 1) * sc.max_turn)
