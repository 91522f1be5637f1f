"""``direct``: the paper's recursive encoding, with its constants (big-M M = 1000, small m = 0.001).

Every conjunction, disjunction and temporal indicator is a new binary z defined by the paper's
two-sided implication pair over the sum of its n inputs (threshold t = n for AND, 1 for OR):

    sum x_i >= t - M (1 - z)      (z = 1  =>  sum x_i >= t)
    sum x_i <= t - m + M z        (z = 0  =>  sum x_i <= t - m, i.e. < t for integral inputs)

Exact because the inputs are integral: sum x_i takes integer values, so "< t" is "<= t - 1".
The until of scenario 2 gives the paper's vectors T (N), B (N - 1) and P_phi1 (N - 1): 3N - 2.
"""
from __future__ import annotations

from .base import ENCODINGS, RecursiveEncoding
from .model import sum_exprs

M = 1000.0
SMALL_M = 0.001


@ENCODINGS.register
class DirectEncoding(RecursiveEncoding):
    name = "direct"

    def _threshold(self, xs, t: float, name: str):
        z = self.new_var(name, binary=True)
        s = sum_exprs(xs)
        self.m.ge(s, t - M * (1 - z), f"{name}.on")
        self.m.le(s, t - SMALL_M + M * z, f"{name}.off")
        return z

    def conj(self, xs, name):
        return self._threshold(xs, float(len(xs)), name)

    def disj(self, xs, name):
        return self._threshold(xs, 1.0, name)

    def base(self, x, name):
        """The paper's base case T^N = P_phi2^N: a binary of its own, equal to its input."""
        z = self.new_var(name, binary=True)
        self.m.eq(z, x, f"{name}.base")
        return z
