"""``direct-tight``: the paper's recursion with each Boolean operator in its convex-hull form.

For inputs x_1..x_n in [0, 1] and a new continuous z in [0, 1]:

    AND:  z <= x_i (each i),  z >= sum x_i - (n - 1)
    OR:   z >= x_i (each i),  z <= sum x_i
    NOT:  1 - x

These are the convex hulls of {(x, z) in {0,1}^(n+1) : z = min x} and {z = max x} (ideal
formulations), so no big-M and no small m. When every x_i is integral the rows force
z = min x (or max x) exactly, so by induction over the formula tree and (for temporal
operators) backwards from the last position, every indicator is integral once H is: the
indicators are continuous and the encoding adds zero binaries to the footstep model.
"""
from __future__ import annotations

from .base import ENCODINGS, RecursiveEncoding
from .model import sum_exprs


@ENCODINGS.register
class DirectTightEncoding(RecursiveEncoding):
    name = "direct-tight"

    def conj(self, xs, name):
        z = self.new_var(name, binary=False)
        for i, x in enumerate(xs):
            self.m.le(z, x, f"{name}.le{i}")
        self.m.ge(z, sum_exprs(xs) - (len(xs) - 1), f"{name}.ge")
        return z

    def disj(self, xs, name):
        z = self.new_var(name, binary=False)
        for i, x in enumerate(xs):
            self.m.ge(z, x, f"{name}.ge{i}")
        self.m.le(z, sum_exprs(xs), f"{name}.le")
        return z
