"""The automaton side: Spot translation to tabulated automata (``translate``) and the product
encodings, one file each; every module is imported with the package, so each encoding
registers itself in ``footstep_ltl.encodings.ENCODINGS``."""
from ..registry import discover
from .translate import DFA, translate

discover(__name__, __path__)

__all__ = ["DFA", "translate"]
