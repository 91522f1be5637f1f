"""``prune``: regions out of reach of a footstep."""
from __future__ import annotations

from ..geometry import distance_to_region, max_stride
from .base import LEVERS, Lever
from ...tolerances import ROUNDING_EPS


@LEVERS.register
class Prune(Lever):
    """Footstep k is k - 1 strides from footstep 1, each at most ``max_stride`` long (no circle
    ties footstep 1 to footstep 0, so footstep 0 gives no bound): H[r, k] = 0 for a region r
    farther than that."""

    name = "prune"

    order = 20  # see the package docstring
    description = ("H[r, k] = 0 when region r is farther from the second fixed footstep than k - 1 "
                   "of the longest strides the circles allow (implied by reachability)")

    def __init__(self):
        self.stride = None  # computed once per model, on first use

    def prune(self, fm, k, region):
        sc = fm.scenario
        if self.stride is None:
            self.stride = max_stride(sc)
        return distance_to_region(region, *sc.start_right[:2]) > (k - 1) * self.stride + ROUNDING_EPS
