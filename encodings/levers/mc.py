"""``mc``: piecewise-linear sin and cos in the multiple-choice (disaggregated) form."""
from __future__ import annotations

from ..model import sum_exprs
from .base import LEVERS, Lever


@LEVERS.register
class MultipleChoice(Lever):
    """theta_k = sum_l t_l,  lo_l S_l <= t_l <= hi_l S_l,  value = sum_l (g_l t_l + h_l S_l).
    With S one-hot, t_l = theta_k on the chosen segment and 0 elsewhere, so value = g_l theta_k
    + h_l exactly; its LP relaxation is the convex hull of the graph of the piecewise-linear
    function (ideal), where the big-M rows it replaces are weaker."""

    name = "mc"

    order = 30  # see the package docstring
    needs_heading = True
    description = ("piecewise sin/cos in the multiple-choice (disaggregated) form instead of big-M: "
                   "theta = sum_l theta_l, lo_l S_l <= theta_l <= hi_l S_l, s = sum_l g_l theta_l + h_l S_l")
    replaces_segment_rows = True

    def sincos(self, fm, k, segments, S, value, name):
        m = fm.model
        parts = []
        for l, ((lo, hi, g, h), z) in enumerate(zip(segments, S)):
            if m.ub[m.var_index(z)] == 0.0:
                continue
            t = m.add_var(f"{name}_t[{l},{k}]", "C", min(lo, 0.0), max(hi, 0.0), "footstep")
            m.ge(t, lo * z, f"{name}_mc_lo[{l},{k}]")
            m.le(t, hi * z, f"{name}_mc_hi[{l},{k}]")
            parts.append((t, g, h, z))
        m.eq(fm.theta[k], sum_exprs(t for t, _, _, _ in parts), f"{name}_mc_theta[{k}]")
        m.eq(value, sum_exprs(g * t + h * z for t, g, h, z in parts), f"{name}_mc_val[{k}]")
