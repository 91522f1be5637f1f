"""footstep-ltl: LTL specifications encoded into the Deits & Tedrake MIQCQP footstep planner.

Layers: ``formula`` (Spot formulas, LTLf semantics), ``encodings`` (footstep model, model
description, direct encodings), ``automata`` (Spot automata, product encodings), ``solvers``
(backends), ``bench`` (scenarios, harness, CLI, tables, figures). The functions below return
pandas DataFrames; ``footstep_ltl.api`` has the same operations returning plain dicts.
"""
__version__ = "0.1.0"

from .errors import InputError  # noqa: E402
from .scenario import Scenario, load  # noqa: E402
from .frames import compare, cross, reach, read_table, run_suite, solve  # noqa: E402

__all__ = ["InputError", "Scenario", "load", "solve", "compare", "cross", "reach", "run_suite",
           "read_table", "__version__"]
