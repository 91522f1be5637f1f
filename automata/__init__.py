"""The automaton side: Spot translation to a DFA and the product encodings."""
from .translate import DFA, translate
from .product import ProductEncoding, ProductRelaxedEncoding, unrolled_states

__all__ = ["DFA", "translate", "ProductEncoding", "ProductRelaxedEncoding", "unrolled_states"]
