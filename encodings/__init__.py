"""The MIP side: the solver-neutral model description (``model``), the footstep model
(``footstep``, with its levers under ``levers/``), the encoding interface and the recursion
the direct encodings share (``base``), and the direct encodings, one file each.

Every module here is imported with the package, so each encoding registers itself in
:data:`ENCODINGS`: a new encoding is one new file (see ``base``).
"""
from ..registry import discover
from .base import ENCODINGS, Encoding, RecursiveEncoding
from .model import Expr, Model

discover(__name__, __path__)

__all__ = ["ENCODINGS", "Encoding", "RecursiveEncoding", "Expr", "Model"]
