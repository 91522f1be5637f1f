"""footstep-ltl: LTL specifications encoded into the Deits & Tedrake MIQCQP footstep planner.

Layers, each importing only those below it: ``formula``, ``scenario`` (and ``errors``,
``registry``, ``timelimit``) at the bottom; ``encodings`` (model description, footstep model
and its levers, direct encodings) and ``automata`` (Spot automata, product encodings) over
them, ``solvers`` (backends) beside; ``api`` and ``verify`` over all of them; ``bench``
(harness, cross-check, tables, figures) over the API; ``cli`` and ``dataframes`` on top. The
functions below return pandas DataFrames; ``footstep_ltl.api`` has the same operations
returning plain dicts.

The names below are imported on first use, so that code reading saved tables (figures,
summaries, ``report``) imports no solver and no Spot.
"""
import importlib

__version__ = "0.1.0"

from .errors import InputError  # noqa: E402
from .status import Status  # noqa: E402

#: public name -> the module that defines it
_LAZY = {"Scenario": "scenario", "load": "scenario", "compare": "dataframes", "cross": "dataframes",
         "reach": "dataframes", "read_table": "dataframes", "run_suite": "dataframes", "solve": "dataframes"}


def __getattr__(name):
    if name in _LAZY:
        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

__all__ = ["InputError", "Scenario", "Status", "load", "solve", "compare", "cross", "reach", "run_suite",
           "read_table", "__version__"]
