"""``direct-tight-binary``: ``direct-tight``'s rows with every indicator declared binary.

The rows are ``direct-tight``'s convex hulls of each Boolean operator (for AND,
z <= x_i and z >= sum x_i - (n - 1); for OR, z >= x_i and z <= sum x_i), so the LP relaxation
is the same polytope and the encoding is exact for the same reason: with H integral, the rows
force every indicator to min or max of its inputs, an integer. Declaring the indicators
binary changes no feasible plan, only what SCIP may do with them: branch on a subformula's
truth at a footstep, propagate and learn conflicts over it, as it does with ``direct``'s
big-M binaries, while keeping the hull's relaxation (``direct``'s big-M pairs are weaker).
"""
from __future__ import annotations

from .base import ENCODINGS
from .direct_tight import DirectTightEncoding


@ENCODINGS.register
class DirectTightBinaryEncoding(DirectTightEncoding):
    name = "direct-tight-binary"
    #: not in the default list of encodings: it is measured beside the four (the suite
    #: ``encoding-binary``), not part of every comparison
    default = False

    def new_var(self, name: str, binary: bool):
        """Every indicator binary: z in {0, 1} with the hull's rows."""
        return self.m.binary(name, self.group)
