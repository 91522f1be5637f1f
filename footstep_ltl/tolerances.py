"""Every tolerance of the tool, named, in one place.

Three families, from the solver outwards:

* **Solving**: what the MIP solvers are asked for (their own names in brackets). A reported
  optimum is within ``MIP_GAP`` of the best bound; its rows hold to ``SOLVER_FEASTOL``.
* **Checking a plan**: the verifier re-checks every reported plan outside the solver, from
  its footsteps alone (regions, reachability, turning, the formula on the trace, the cost);
  the polish re-solves a plan's fixed convex problem and checks that point more strictly.
* **Judging agreement**: how far a lower bound may lie above a verified plan's cost before
  two encodings disagree (see :mod:`footstep_ltl.agreement`).

Below these, two slacks for floating-point rounding in exact tests of the model's own data
(``GEOMETRY_EPS`` and ``ROUNDING_EPS``): they make a test robust to the last bits of a
computation, they never loosen a check of a solver's answer.

The modules that use a tolerance import it from here under the same name.
"""
from __future__ import annotations

# --- solving -------------------------------------------------------------------------------
#: relative MIP gap at which a solve counts as optimal (SCIP ``limits/gap``; Gurobi
#: ``MIPGap``; CPLEX ``mip.tolerances.mipgap``). A gap limit reached above it is ``gap_limit``
MIP_GAP = 1e-6
#: primal feasibility of the solver's rows (SCIP ``numerics/feastol``, Gurobi
#: ``FeasibilityTol``, CPLEX ``simplex.tolerances.feasibility``). SCIP's default 1e-6 lets a
#: plan lean on the reachability circles, so that objectives of one instance spread by ~3e-6
#: relative across encodings; 1e-8 brings them within 1e-7
SOLVER_FEASTOL = 1e-8
#: integrality of binaries in the commercial solvers (Gurobi ``IntFeasTol``, CPLEX
#: ``mip.tolerances.integrality``)
SOLVER_INTFEASTOL = 1e-9
#: CPLEX's barrier convergence on quadratic constraints (``barrier.qcpconvergetol``)
SOLVER_QCP_CONVERGE = 1e-9

# --- checking a plan -----------------------------------------------------------------------
#: how far a value may lie from a bound, or a binary from 0 or 1, and still be rounded onto it
#: (every place a solution's binaries are read or a variable is fixed to a solution's value)
FIX_TOL = 1e-6
#: the verifier's geometric feasibility: a footstep in its region, inside its reachability
#: circles, within the turning bound, by this (the solvers' rows hold to SOLVER_FEASTOL on
#: scaled rows, so an honest plan passes by orders of magnitude)
VERIFY_TOL = 1e-5
#: the verifier's objective: the cost recomputed from the footsteps against the solver's
#: reported objective, relative (the epigraph rows of the cost hold to 1e-6 each)
VERIFY_OBJ_RTOL = 1e-4
#: the verifier's reading of H: every entry within this of 0 or 1, exactly one 1 per footstep
VERIFY_ONEHOT_TOL = 1e-4
#: the polished plan's geometric check, a hundred times stricter than VERIFY_TOL
POLISH_TOL = 1e-7
#: the polished objective recomputed from the footsteps against the conic solver's value
POLISH_OBJ_RTOL = 1e-7
#: Clarabel's own tolerances in the polish (absolute and relative gap, feasibility)
POLISH_SOLVER_TOL = 1e-10
#: Clarabel's KKT ratio (``tol_ktratio``) in the polish
POLISH_KTRATIO = 1e-8
#: Clarabel's static regularisation in the polish's second route (Clarabel's default is 1e-8)
POLISH_REGULARISATION = 1e-10
#: SCIP's feasibility tolerance in the polish's third route, ten times below the MIP's, so
#: that its point verifies at POLISH_TOL
POLISH_SCIP_FEASTOL = 1e-9
#: SCIP's relative gap in the polish's third route (a convex problem: its bound is tight)
POLISH_SCIP_GAP = 1e-7

# --- judging agreement ---------------------------------------------------------------------
#: rounding in the solvers' bounds: a lower bound may exceed a verified plan's cost by this,
#: relative, besides the plan's own residual times its sensitivity
BOUND_RTOL = 1e-7
#: the largest allowance, relative to the plan's cost, under which a bound above a plan is
#: still judged; beyond it (within the computed allowance) the pair cannot be judged
ALLOWANCE_CAP = 1e-6
#: two rows with the same discrete plan polish the same convex problem: their costs agree to this
SAME_PLAN_RTOL = 1e-9
#: two incumbents of an anytime profile with the same value, relative
INCUMBENT_RTOL = 1e-9

# --- the model's own data ------------------------------------------------------------------
#: a heading counts as inside a sin/cos segment (or theta's range) when it comes this close
#: to it (the footstep model and the warm start use the same, so the warm start never picks a
#: segment the model fixed to 0)
SEGMENT_TOL = 1e-9
#: two regions overlap when a disc of more than this radius fits in their intersection (a
#: shared edge is allowed)
OVERLAP_TOL = 1e-9
#: rounding in exact geometric tests of the scenario (degenerate edges, convexity, a point on
#: a circle or at a segment's end)
GEOMETRY_EPS = 1e-12
#: rounding in distances and counts derived from the scenario (a stride, a big-M that never
#: binds, a number of footsteps to turn or to reach a region)
ROUNDING_EPS = 1e-9
#: a region contains a point when its rows hold to this (scenario checks, not plan checks)
REGION_CONTAINS_TOL = 1e-6
#: a region's boundary winds once: its turning angles sum to 2 pi to this
WINDING_TOL = 1e-6
#: a new incumbent of an anytime profile improves on the last by more than this
IMPROVEMENT_EPS = 1e-12
#: a paired difference counts as a tie (dropped by the signed-rank test) below this
TIE_EPS = 1e-12

#: two continuous relaxation bounds within this relative distance count as equal in the
#: field's claims (``bench/field.py``): Clarabel's accuracy on these models is about 1e-8 to
#: 1e-6 relative (one big-M bound in encoding-field lies 1.0e-6 above the hull's)
RELAXATION_BOUND_RTOL = 1e-6

#: the graph of convex sets' relaxation (the ``gcs`` method): Clarabel's gap and feasibility
#: tolerances (at its default 1e-8 it ends "almost solved" on most footstep instances)
GCS_SOLVER_TOL = 1e-7
#: a relaxed flow below this is zero for the rounding
GCS_FLOW_EPS = 1e-6
