"""``product-relaxed``: the automaton product with a continuous run."""
from __future__ import annotations

from ..encodings.base import ENCODINGS
from .product import ProductEncoding


@ENCODINGS.register
class ProductRelaxedEncoding(ProductEncoding):
    """``product-relaxed``: the same rows with z and w continuous in [0, 1].

    Exact: with H integral and one-hot, the coupling row leaves flow only on the one letter
    R* with H[R*, k] = 1, and a deterministic automaton sends all of z[k-1, q] along the single
    transition delta(q, R*); from z[-1] = e_{q0} the flow is integral at every position. (A
    nondeterministic automaton, which Spot may return for some formulas under stutter
    semantics, keeps binary variables: there a fractional flow could split over runs.)
    """

    name = "product-relaxed"
    binary = False
