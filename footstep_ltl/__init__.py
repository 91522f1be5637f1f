"""footstep-ltl: LTL specifications encoded into the Deits & Tedrake MIQCQP footstep planner.

Layers: ``formula`` (Spot formulas, LTLf semantics), ``encodings`` (footstep model, model
description, direct encodings), ``automata`` (Spot DFA, product encodings), ``solvers``
(backends), ``bench`` (scenarios, harness, CLI, tables, figures).
"""
__version__ = "0.1.0"

from .errors import InputError  # noqa: E402
from .scenario import Scenario, load  # noqa: E402

__all__ = ["InputError", "Scenario", "load", "__version__"]
