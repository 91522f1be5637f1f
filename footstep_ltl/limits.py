"""Every limit of the tool's inputs and defaults, named, in one place (beside
:mod:`footstep_ltl.tolerances`, which holds the numerical tolerances).

The modules that use a limit import it from here under the same name.
"""
from __future__ import annotations

#: the largest time limit a flag or a suite may set (seconds)
MAX_TIME_LIMIT = 1e7
#: the largest seed, of a solver or of a formula source (SCIP's seeds are C ints)
MAX_SEED = 2 ** 31 - 1
#: the time limit of each cross-check run when none is given (seconds)
CROSS_TIME_LIMIT = 60.0
#: Spot's time per translation when the run has no time limit, and the trace check's own
#: bound: the check of a plan runs after the search with this many seconds (or the run's
#: ``translate_time_limit``) whatever the search left of the budget, so that a plan found at
#: the limit is checked like any other
DEFAULT_TRANSLATE_LIMIT = 60.0
