"""footstep-ltl: LTL specifications encoded into the Deits & Tedrake MIQCQP footstep planner.

Layers, each importing only those below it: ``formula``, ``scenario`` (and ``errors``,
``registry``, ``timelimit``) at the bottom; ``encodings`` (model description, footstep model
and its levers, direct encodings) and ``automata`` (Spot automata, product encodings) over
them, ``solvers`` (backends) beside; ``api`` and ``verify`` over all of them; ``bench``
(harness, cross-check, tables, figures) over the API; ``cli`` and ``dataframes`` on top. The
functions below return pandas DataFrames; ``footstep_ltl.api`` has the same operations
returning plain dicts.
"""
__version__ = "0.1.0"

from .errors import InputError  # noqa: E402
from .scenario import Scenario, load  # noqa: E402
from .solvers import Status  # noqa: E402
from .dataframes import compare, cross, reach, read_table, run_suite, solve  # noqa: E402

__all__ = ["InputError", "Scenario", "Status", "load", "solve", "compare", "cross", "reach", "run_suite",
           "read_table", "__version__"]
