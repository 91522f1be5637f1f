"""Python API: build, solve and compare instances; every reported plan is verified."""
from __future__ import annotations

from dataclasses import dataclass
import math
import time

from . import anytime
from . import formula as fl
from . import solvers
from .encodings import ENCODINGS
from .encodings.base import DEFAULT_ENCODING
from .encodings.footstep import DEFAULT_FORMULATION, build_cached as build_footstep, canonical_formulation, parse_formulation
from .encodings.levers import LEVERS
from .encodings.model import Expr, sum_exprs
from .errors import EncodingTooLarge, InputError, TranslationTimeout
from .scenario import MAX_HORIZON, Scenario, load
from .solvers import DEFAULT_SOLVER, Status, clock_of, defaults_of
from .polish import polish
from .solvers.base import SolveResult, relative_gap
from .timelimit import Budget
from .verify import extract_plan, prefetch, residual, verify
from .agreement import Verdict, judge, status_of
from . import gcs, warmstart
from .warmstart import wanted
from .formula import size as formula_size
from .tolerances import IMPROVEMENT_EPS, MIP_GAP
from .limits import DEFAULT_TRANSLATE_LIMIT

#: a part left with less than SKIP_BELOW seconds of the budget (the relaxation) is not started
SKIP_BELOW = 0.05


def encoding_groups() -> set[str]:
    """The variable groups of the encodings' own variables (counted as encoding_binaries)."""
    return {cls.group for cls in ENCODINGS.values()}


@dataclass
class Instance:
    """A built instance: the footstep model with one encoding's rows, and its sizes."""

    scenario: Scenario
    formula: object
    encoding: str
    formulation: str
    fm: object
    facts: dict
    build_seconds: float

    @property
    def model(self):
        return self.fm.model


def default_encodings() -> list[str]:
    """The encodings compare, cross and bench run when none are named: every registered one
    but the selectors (``auto``), in registry order."""
    return [n for n, cls in ENCODINGS.items() if cls.default]


def exact_encodings() -> list[str]:
    """Every registered encoding but the selectors, in registry order: the encodings whose
    rows the tests of semantics, agreement and model fingerprints run."""
    return [n for n, cls in ENCODINGS.items() if not cls.selector]


def extra_levers(formulation: str) -> list[str]:
    """The registered levers ``formulation`` lacks (none for ``paper``, which takes none), in
    registry order: the lever rows compare adds by default."""
    base, levers = parse_formulation(formulation)
    return [] if base != "tight" else [n for n in LEVERS if n not in levers]


def parse_configurations(items, formulation: str) -> list[tuple[str, str]]:
    """["lnf", "direct/tight+hull"] -> [("lnf", formulation), ("direct", "tight+hull")], each
    part checked; the same configuration twice is refused."""
    out = []
    for item in items:
        e, _, form = str(item).partition("/")
        out.append((check_encoding(e), check_formulation(form or formulation)))
    if len(set(out)) != len(out):
        raise InputError(f"configurations: {items!r} names one configuration twice", "configurations")
    return out


def check_encoding(name: str) -> str:
    return ENCODINGS.check(name, "encoding")


def check_semantics(name: str) -> str:
    if name not in fl.SEMANTICS:
        raise InputError(f"unknown semantics {name!r} (ltlf or stutter)", "semantics")
    return name


def check_warm_start(mode) -> str:
    """The warm start's mode as rows write it: a name of warmstart.MODES (True is "on" and
    False "off"), or InputError."""
    try:
        wanted(mode, 0)
    except ValueError as exc:
        raise InputError(str(exc), "warm_start") from None
    return warmstart.mode_name(mode)


def check_formulation(name: str) -> str:
    """The formulation's canonical name (:func:`canonical_formulation`), or InputError."""
    try:
        return canonical_formulation(name)
    except ValueError as exc:
        raise InputError(str(exc), "formulation") from None


def build(scenario: Scenario, encoding: str = DEFAULT_ENCODING, formulation: str = DEFAULT_FORMULATION,
          translate_time_limit: float | None = DEFAULT_TRANSLATE_LIMIT, semantics: str = "ltlf") -> Instance:
    """The solver-neutral model of (scenario, its formula, encoding, formulation)."""
    t0 = time.perf_counter()  # the build's time includes Spot's parse of the formula
    check_encoding(encoding)
    formulation = check_formulation(formulation)
    f = scenario.parsed_formula()
    fm = build_footstep(scenario, formulation)
    footstep_rows = fm.model.constraints
    facts = ENCODINGS[encoding]().encode(fm, f, translate_time_limit=translate_time_limit,
                                         semantics=semantics) or {}
    facts["encoding_constraints"] = fm.model.constraints - footstep_rows
    # the translation's wall time is inside t0..now (none on a cache hit); build time is the rest
    secs = time.perf_counter() - t0 - facts.get("translate_wall_seconds", 0.0)
    return Instance(scenario, f, encoding, formulation, fm, facts, secs)


def size_row(inst: Instance) -> dict:
    m = inst.model
    return {"binaries": m.binaries, "continuous": m.continuous, "constraints": m.constraints,
            "encoding_binaries": m.count("B", encoding_groups()),
            "encoding_continuous": m.count("C", encoding_groups()),
            "encoding_constraints": inst.facts.get("encoding_constraints"),
            **{k: inst.facts[k] for k in ("auto_choice", "auto_reason") if k in inst.facts},
            "network_edges": inst.facts.get("lnf_edges"),
            "automaton_states": inst.facts.get("automaton_states"),
            "automaton_transitions": inst.facts.get("automaton_transitions"),
            "translate_seconds": inst.facts.get("translate_seconds", 0.0),
            # its wall time (with the bounded child's start): the part of the run's wall time
            "translate_wall_seconds": inst.facts.get("translate_wall_seconds", 0.0),
            "translation_cached": inst.facts.get("translation_cached"),
            **formula_size(str(inst.formula))}


def solve(scenario: Scenario, encoding: str = DEFAULT_ENCODING, formulation: str = DEFAULT_FORMULATION,
          solver: str = DEFAULT_SOLVER, time_limit: float | None = None,
          settings: dict | None = None, translate_time_limit: float | None = None,
          relaxation: bool = True, floor: bool = False, semantics: str = "ltlf",
          warm_start: str | bool = "auto", seed: int | None = None) -> dict:
    """Solve one instance and verify its plan; returns one result row (a dict).

    With ``warm_start`` ("on", or "auto": from horizon 12 on; "+shift" improves that plan in
    its shift neighbourhood) the solver first gets a plan found with the heading fixed along a
    few profiles (:mod:`footstep_ltl.warmstart`) as its first incumbent; ``solve_seconds``
    counts that time too (``warmstart_seconds`` is its share), the time limit covers both, and
    the anytime figures count from the warm start's beginning.

    ``seed`` selects the solver's random seeds (0: its default path), in the warm start too.
    The row carries the solver's effort where the backend reports it (:data:`EFFORT_COLUMNS`)
    and the anytime figures of the solve (:func:`anytime_row`).

    With ``relaxation`` the row also carries the continuous relaxation's optimum of exactly
    the model the solver got (every binary relaxed to [0, 1], solved by RELAXATION_SOLVER),
    SCIP's root dual bound, and both gaps to the optimum when it is known. With
    ``floor`` it carries the time of the same instance with every discrete variable fixed at
    the plan's values (a convex QCQP): the distance of the MIP time to its limit.

    ``time_limit`` bounds the whole call: Spot's translation, the build, the warm start and the
    solve, the trace checks and the relaxation share it, each getting what the parts before it
    left (the floor and the polish are not bounded; the trace checks of the plans have their
    own bound, ``translate_time_limit`` or DEFAULT_TRANSLATE_LIMIT), on the solver's clock (the row's ``clock``: "cpu" or "wall", SCIP's
    ``timing/clocktype``; :class:`footstep_ltl.timelimit.Budget`).
    ``run_seconds`` is the call's CPU time, ``run_wall_seconds`` its wall time; the parts' own
    columns (translate, build, warm start, solve, verify, polish, relaxation) say where it went.
    """
    check_semantics(semantics)
    warm_start = check_warm_start(warm_start)  # a name in every row
    formulation = check_formulation(formulation)  # one name per model in every row
    clock = clock_of(solver, settings)
    budget = Budget(time_limit, clock)  # the run's clocks start here
    t_setup = time.perf_counter()

    def spot_limit(at_least=0.01):  # Spot's translation and trace check: what is left of the limit
        left = budget.left(at_least)
        limit = translate_time_limit if translate_time_limit is not None else (
            left if left is not None else DEFAULT_TRANSLATE_LIMIT)
        return limit if left is None else min(limit, left)
    check_limit = translate_time_limit if translate_time_limit is not None else DEFAULT_TRANSLATE_LIMIT
    row = {"scenario": scenario.name, "formula": scenario.formula, "mission": scenario.mission_label,
           "horizon": scenario.horizon, "heading": scenario.heading,
           "encoding": encoding, "formulation": formulation, "solver": solver, "semantics": semantics,
           "warm_start": warm_start, "clock": clock, "solver_seed": seed,
           "solver_defaults": defaults_of(solver)}
    row["setup_seconds"] = time.perf_counter() - t_setup  # the row begun, the limits set
    try:
        inst = build(scenario, encoding, formulation, spot_limit(), semantics)
    except TranslationTimeout as exc:
        row.update(status=Status.TIME_LIMIT, message=f"translation: {exc}", objective=None,
                   dual_bound=None, gap=None, trace=None, trace_ok=False, footsteps=None,
                   build_seconds=None, solve_seconds=None, nodes=None, run_seconds=budget.cpu(),
                   run_wall_seconds=budget.wall(),
                   # what the translation was given: its whole budget went to it
                   translate_seconds=getattr(exc, "seconds", None),
                   **formula_size(str(scenario.parsed_formula())))
        return row
    except EncodingTooLarge as exc:  # a size cap: no model, no answer (not an error of the encoding)
        row.update(status=Status.SIZE_LIMIT, message=f"build: {exc}", objective=None,
                   dual_bound=None, gap=None, trace=None, trace_ok=False, footsteps=None,
                   build_seconds=None, solve_seconds=None, nodes=None, run_seconds=budget.cpu(),
                   run_wall_seconds=budget.wall(), **formula_size(str(scenario.parsed_formula())))
        return row
    t0 = time.perf_counter()
    row.update(size_row(inst))
    row["build_seconds"] = inst.build_seconds + (time.perf_counter() - t0)  # and the model's counts
    left = budget.left(0.01)  # the warm start and the solve share what the build left
    search_start = time.perf_counter()
    if warm_start == "gcs":
        ws = gcs.certify(inst, lambda: build(scenario, gcs.ENCODING, formulation, spot_limit(), semantics),
                         solver, left, settings, seed, semantics)
        row.update(ws.columns())
        res = _from_certificate(inst, solver, left, settings, ws, seed)
    else:
        ws = (_warm_start(inst, solver, left, settings, row, seed, warmstart.shifts(warm_start))
              if wanted(warm_start, inst.fm.N) and warmstart.applies(inst.fm) else None)
        res = _solve_from(inst, solver, left, settings, ws, seed)
    search_wall = time.perf_counter() - search_start
    row["solver_seed"] = seed
    row.update({k: res.extra.get(k) for k in EFFORT_COLUMNS})
    t0 = time.perf_counter()
    row.update(anytime_row(inst, semantics, res, ws, check_limit))
    row["anytime_seconds"] = time.perf_counter() - t0
    solve_seconds = res.solve_seconds + (ws.seconds if ws else 0.0)
    # the search's wall time outside the solver's own clock: the model handed to the solver
    # and its answer read back (and, on a loaded machine, the CPU the process did not get)
    row["load_seconds"] = max(0.0, search_wall - solve_seconds)
    row.update(status=res.status, objective=res.objective, dual_bound=res.dual_bound, gap=res.gap,
               solve_seconds=solve_seconds, nodes=res.nodes,
               root_bound=res.root_bound,
               solver_version=res.solver_version, message=res.message,
               trace=None, trace_ok=False, footsteps=None, plan_ok=None,
               solver_vars=res.extra.get("solver_vars"), solver_iterations=res.extra.get("solver_iterations"),
               solver_constraints=res.extra.get("solver_constraints"))
    if res.values is not None:
        t0 = time.perf_counter()
        poses, trace, feet = extract_plan(inst.fm, res.values)
        chk = verify(scenario, inst.formula, poses, trace, res.objective, feet, semantics,
                     check_limit, optimal=res.status == Status.OPTIMAL)
        row.update(trace=trace, feet=feet, trace_ok=chk["trace_ok"], plan_ok=chk["plan_ok"],
                   footsteps=[list(p) for p in poses], objective_check=chk["objective_check"],
                   verify_seconds=time.perf_counter() - t0)
        if not chk["plan_ok"]:
            row["status"] = Status.ERROR
            row["message"] = "plan failed verification: " + "; ".join(chk["errors"])
        row["plan_residual"] = residual(scenario, poses, trace, feet)
        row.update(polish(scenario, formulation, inst.model, res.values, trace, feet)
                   if trace is not None else {"polish_ok": False, "objective_polished": None})
        row.update(judged(row))
    elif res.status.has_plan:
        row["status"] = Status.ERROR
        row["message"] = "solver reported optimal without a solution"
    if relaxation:
        row.update(relaxation_row(inst, budget.left(), row))
    if floor and res.values is not None:
        row.update(floor_row(inst, solver, settings, res.values))
    row.update(run_seconds=budget.cpu(), run_wall_seconds=budget.wall())
    return row


def judged(row: dict) -> dict:
    """The value the agreement criterion judges a row's plan by, and where it comes from: the
    polished plan's cost when a polish verified (``polish:ROUTE``), else the solver's own plan,
    verified at verify.TOL, with its cost recomputed from the footsteps (``solver plan``); its
    residual (largest row violation) sets the allowance of every bound compared with it.
    None for a row without a verified plan. A polish that fails never makes the plan an error."""
    if row.get("polish_ok"):
        return {"objective_judged": row["objective_polished"], "judged_by": f"polish:{row['polish_route']}",
                "judged_residual": row["polish_residual"]}
    if row.get("plan_ok") and row.get("objective_check") is not None:
        return {"objective_judged": row["objective_check"], "judged_by": "solver plan",
                "judged_residual": row.get("plan_residual")}
    return {"objective_judged": None, "judged_by": None, "judged_residual": None}


#: the effort columns a backend may report in ``SolveResult.extra`` (None where it does not)
EFFORT_COLUMNS = ("presolved_vars", "presolved_binaries", "presolved_integers", "presolved_constraints",
                  "lp_iterations", "root_lp_iterations", "presolve_seconds", "root_seconds", "tree_seconds",
                  "scip_primal_dual_integral", "dual_trace")


def first_verified(inst: Instance, semantics: str, incumbents,
                   check_limit: float | None = DEFAULT_TRANSLATE_LIMIT) -> tuple | None:
    """The first of the solver's improving solutions whose plan passes the verifier (each
    trace check within ``check_limit`` seconds): (time, objective), or None."""
    plans = [(t, z, *extract_plan(inst.fm, values)) for t, z, values in incumbents]
    # every incumbent's word against one translation of the formula
    prefetch(inst.formula, [(trace, feet) for *_, trace, feet in plans], inst.scenario.region_names,
             semantics, check_limit)
    for t, z, poses, trace, feet in plans:
        if verify(inst.scenario, inst.formula, poses, trace, z, feet, semantics, check_limit,
                  optimal=False)["plan_ok"]:
            return t, z
    return None


def anytime_row(inst: Instance, semantics: str, res, ws=None,
                check_limit: float | None = DEFAULT_TRANSLATE_LIMIT) -> dict:
    """The solve's anytime behaviour from its incumbents: the trace ``[[t, objective], ...]``,
    the number of improving solutions, the time of the first verified plan, the time to
    within 1 % of the final objective, and the primal integral against the final objective
    (Berthold 2013) up to the end of the solve. With a warm start ``ws`` the clock starts at
    its beginning: its plan is the first incumbent, at the warm start's end, and the solver's
    times are shifted by the warm start's. None where there are no incumbents at all."""
    offset = ws.seconds if ws is not None else 0.0
    incumbents = ([(offset, ws.objective, ws.values)] if ws is not None and ws.values is not None else [])
    for t, z, values in res.incumbents or []:
        if not incumbents or z < incumbents[-1][1] - IMPROVEMENT_EPS:
            incumbents.append((t + offset, z, values))
    if not incumbents:
        return dict.fromkeys(("incumbent_trace", "improving_solutions", "first_plan_seconds",
                              "first_plan_objective", "within_1pct_seconds", "primal_integral"))
    trace = anytime.rounded([(t, z) for t, z, _ in incumbents])
    first = first_verified(inst, semantics, incumbents, check_limit)
    final = res.objective if res.objective is not None else trace[-1][1]
    return {"incumbent_trace": trace, "improving_solutions": len(trace),
            # at the trace's resolution, as every time read from it
            "first_plan_seconds": round(first[0], anytime.TIME_DECIMALS) if first else None,
            "first_plan_objective": first[1] if first else None,
            "within_1pct_seconds": anytime.time_within(trace, final),
            "primal_integral": anytime.primal_integral(trace, final, res.solve_seconds + offset)}


def floor_row(inst: Instance, solver: str, settings, values) -> dict:
    """Solve the instance with every binary fixed at ``values`` (a convex QCQP)."""
    m = inst.model
    fixed = m.fixed({i: round(values[i]) for i, t in enumerate(m.vtype) if t == "B"})
    res = solvers.solve(fixed, solver, settings=settings, relax=True)
    return {"floor_seconds": res.solve_seconds, "floor_objective": res.objective,
            "floor_status": res.status}


def _warm_start(inst: Instance, solver: str, time_limit, settings, row: dict, seed=None, shift=False):
    """Run the warm start and note it in the row."""
    ws = warmstart.warm_start(inst, solver, time_limit, settings, seed, shift=shift)
    row.update(warmstart_seconds=ws.seconds, warmstart_objective=ws.objective,
               warmstart_profile=ws.profile, warmstart_clock_bound=ws.clock_bound)
    return ws


def _solve_from(inst: Instance, solver: str, time_limit, settings, ws, seed=None):
    """The full solve, from the warm start's plan when there is one; the time limit covers
    both. A backend that cannot take a first incumbent and stops at its limit with no plan
    still returns the warm start's plan (a plan of this very model) as its incumbent."""
    if ws is None:
        return solvers.solve(inst.model, solver, time_limit=time_limit, settings=settings, seed=seed)
    left = None if time_limit is None else max(0.01, time_limit - ws.seconds)
    res = solvers.solve(inst.model, solver, time_limit=left, settings=settings, initial=ws.values, seed=seed)
    if res.values is None and ws.values is not None and res.status is Status.TIME_LIMIT:
        res.values, res.objective = ws.values, ws.objective
        res.gap = relative_gap(res.objective, res.dual_bound)
    return res


def _from_certificate(inst: Instance, solver: str, time_limit, settings, cert, seed=None):
    """The gcs method's result: the certified plan when its gap is within MIP_GAP, else the
    run's solver from the plan, with the better of the two dual bounds (a time-limited run
    whose gap the relaxation's bound closes is then optimal: both bounds are proofs)."""
    if cert.certified:
        return SolveResult(status=Status.OPTIMAL, objective=cert.objective, dual_bound=cert.bound,
                           gap=cert.gap, nodes=0, values=cert.values, solver="gcs",
                           solver_version=f"{gcs.ENCODING} relaxation by clarabel",
                           message="certified by the graph of convex sets' relaxation")
    if cert.values is not None:
        res = _solve_from(inst, solver, time_limit, settings, cert, seed)
    else:  # no plan to start from: the solver gets what the stage left of the limit
        left = None if time_limit is None else max(0.01, time_limit - cert.seconds)
        res = _solve_from(inst, solver, left, settings, None, seed)
    if cert.bound is not None and cert.relaxation_status == "Solved" and res.objective is not None:
        if res.dual_bound is None or cert.bound > res.dual_bound:
            res.dual_bound = cert.bound
        res.gap = relative_gap(res.objective, res.dual_bound)
        if res.status is Status.TIME_LIMIT and res.gap is not None and res.gap <= MIP_GAP:
            res.status = Status.OPTIMAL
            res.message = "optimal: the solver's plan within the gap of the relaxation's bound"
    return res


#: the solver of the relaxation rows. With integrality dropped the model is a convex conic
#: problem, which Clarabel (an interior-point solver, through cvxpy) solves in a fraction of a
#: second in every formulation; SCIP's outer approximation can stall at its root on it (the
#: paper formulation on map A: primal 1.2502561, dual bound still 0 after 268 s), and one
#: relaxation solver for every row keeps the bounds comparable across the runs' solvers
RELAXATION_SOLVER = "cvxpy:CLARABEL"


def relaxation_row(inst: Instance, time_limit, row) -> dict:
    """Relaxation strength: the relaxed model's optimum (by RELAXATION_SOLVER, whatever the
    run's solver) and the root bound of ``row``, with their gaps. A relaxation solver that fails
    leaves the row's relaxation columns empty with its message; the run's answer stands."""
    out = {"relaxation_bound": None, "relaxation_status": Status.TIME_LIMIT, "relaxation_seconds": 0.0,
           "relaxation_solver": f"{RELAXATION_SOLVER} (integrality dropped)", "relaxation_gap": None,
           "root_gap": None}
    if time_limit is not None and time_limit < SKIP_BELOW:  # the run's budget is spent
        return {**out, "relaxation_message": "not solved: the run's time limit was spent"}
    try:
        rel = solvers.solve(inst.model, RELAXATION_SOLVER, time_limit=time_limit, relax=True)
    except InputError as exc:  # e.g. Clarabel not installed
        return {**out, "relaxation_status": Status.ERROR, "relaxation_message": str(exc)}
    bound = {Status.OPTIMAL: rel.objective, Status.INFEASIBLE: math.inf}.get(rel.status)
    out.update(relaxation_bound=bound, relaxation_status=rel.status, relaxation_seconds=rel.solve_seconds)
    if rel.message:
        out["relaxation_message"] = rel.message
    opt = row.get("objective") if row.get("status") == Status.OPTIMAL else None
    if opt is not None:
        scale = max(1.0, abs(opt))
        if bound is not None and math.isfinite(bound):
            out["relaxation_gap"] = (opt - bound) / scale
        if row.get("root_bound") is not None:
            out["root_gap"] = (opt - row["root_bound"]) / scale
    return out


def agree(rows: list[dict]) -> Verdict:
    """The agreement criterion on the rows of one instance (:mod:`footstep_ltl.agreement`)."""
    return judge(rows)


#: the formulation every comparison adds as an independent reference: the paper's own (its
#: scripts' big-M rows, no lever), so that a fault of a lever shared by every encoding of the
#: default formulation shows as a disagreement with it
REFERENCE_FORMULATION = "paper"
#: the encoding the reference formulation is solved with
REFERENCE_ENCODING = "direct"


def compare(scenario: Scenario, encodings=None, formulation: str = DEFAULT_FORMULATION,
            solver: str = DEFAULT_SOLVER, time_limit: float | None = None, settings: dict | None = None,
            semantics: str = "ltlf", warm_start: str | bool = "auto", seed: int | None = None,
            reference: str | None = REFERENCE_FORMULATION, relaxation: bool = True,
            levers=None) -> dict:
    """Solve the same instance with every encoding (default: every registered one), ``seed``
    the solver's seeds; with each of ``levers`` (default: every registered lever that
    ``formulation`` lacks, :func:`extra_levers`) once more with REFERENCE_ENCODING in
    ``formulation`` plus that lever; and, with ``reference`` (a formulation other than ``formulation``;
    None for none), once more with REFERENCE_ENCODING in that formulation (``relaxation``:
    each row with its continuous relaxation's bound, see :func:`solve`); {'agree': bool,
    'verdict': 'agree' | 'disagree' | 'cannot judge', 'problems': [...], 'reasons': [...],
    'pairs': [...], 'formula': ..., 'mission': ..., 'rows': [...]}."""
    encodings = default_encodings() if encodings is None else list(encodings)
    for e in encodings:
        check_encoding(e)
    check_warm_start(warm_start)
    formulation = check_formulation(formulation)
    if reference is not None:
        reference = check_formulation(reference)
    levers = extra_levers(formulation) if levers is None else list(levers)
    forms = [check_formulation(formulation + "+" + lv) for lv in levers]
    rows = [solve(scenario, e, formulation, solver, time_limit, settings, semantics=semantics,
                  warm_start=warm_start, seed=seed, relaxation=relaxation) for e in encodings]
    rows += [solve(scenario, REFERENCE_ENCODING, form, solver, time_limit, settings, semantics=semantics,
                   warm_start=warm_start, seed=seed, relaxation=relaxation) for form in forms]
    if reference is not None and reference != formulation:
        rows.append(solve(scenario, REFERENCE_ENCODING, reference, solver, time_limit, settings,
                          semantics=semantics, warm_start="off", seed=seed, relaxation=relaxation))
    v = judge(rows)
    return {"agree": v.agree, "verdict": v.verdict, "problems": v.problems, "reasons": v.reasons,
            "pairs": v.pairs, "formula": scenario.formula, "mission": scenario.mission_label, "rows": rows}


def reach(scenario: Scenario, region: str, within: int, minimal: bool = False,
          encoding: str = "direct-tight", formulation: str = DEFAULT_FORMULATION, solver: str = DEFAULT_SOLVER,
          time_limit: float | None = None) -> dict:
    """The paper's accessibility query: can footstep ``within`` (1-based) or an earlier one be
    in ``region``?  A feasibility problem: F[0:K-1] region on a horizon of K footsteps (at
    least 3) with a zero objective, so the solver stops at its first plan. Reachable as soon
    as one plan is found and verified (even when a limit stopped the solver), unreachable only
    when the solver proves infeasibility. With ``minimal``, one model on the horizon
    ``within`` minimises the first footstep in the region: the answer is the smallest K such
    that a plan of ``within`` footsteps has footstep K in the region.
    Returns {'region', 'within', 'reachable': True | False | None, 'minimal_proven', 'rows'}."""
    if region not in scenario.region_names:
        raise InputError(f"{region!r} is not a region of {scenario.name} "
                         f"(regions: {', '.join(scenario.region_names)})", "region")
    if not 1 <= within <= MAX_HORIZON:
        raise InputError(f"must be from 1 to {MAX_HORIZON}, got {within}", "within")
    check_encoding(encoding)
    sc = scenario.with_(formula=f"F[0:{within - 1}] {region}", horizon=max(3, within))
    inst = build(sc, encoding, formulation, time_limit or DEFAULT_TRANSLATE_LIMIT)
    m = inst.model
    m.objective = Expr()
    if minimal:  # u_k <= sum_{j<=k} H[region, j]; minimise the footsteps before the first arrival
        H = inst.fm.H[region]
        for k in range(sc.horizon):
            u = m.add_var(f"arrived[{k}]", "C", 0.0, 1.0, "reach")
            m.le(u, sum_exprs(H[: k + 1]), f"arrived[{k}]")
            m.objective = m.objective + (1 - u)
    res = solvers.solve(m, solver, time_limit=time_limit)
    row = {"scenario": sc.name, "formula": sc.formula, "horizon": sc.horizon, "encoding": encoding,
           "formulation": formulation, "solver": solver, "status": res.status, "objective": res.objective,
           "solve_seconds": res.solve_seconds, "nodes": res.nodes, "message": res.message,
           "build_seconds": inst.build_seconds, "trace": None, "trace_ok": False, "footsteps": None}
    if res.values is not None:
        poses, trace, feet = extract_plan(inst.fm, res.values)
        chk = verify(sc, inst.formula, poses, trace, None, feet, translate_time_limit=DEFAULT_TRANSLATE_LIMIT)
        row.update(trace=trace, feet=feet, trace_ok=chk["trace_ok"], plan_ok=chk["plan_ok"],
                   footsteps=[list(p) for p in poses])
        if not chk["plan_ok"]:
            row.update(status=Status.ERROR, message="plan failed verification: " + "; ".join(chk["errors"]))
    verified = bool(row.get("plan_ok"))
    verdict = True if verified else (False if row["status"] == Status.INFEASIBLE else None)
    K = within
    if verified:
        K = next(k for k, r in enumerate(row["trace"]) if r == region) + 1
        if minimal and K < sc.horizon:  # the witness up to its first arrival
            row.update(trace=row["trace"][:max(K, 3)], footsteps=row["footsteps"][:max(K, 3)],
                       feet=row["feet"][:max(K, 3)])
    row["within"] = K if minimal else within
    return {"region": region, "within": row["within"], "reachable": verdict,
            "minimal_proven": bool(minimal and verified and row["status"] == Status.OPTIMAL),
            "first": K if verified else None, "rows": [row]}


__all__ = ["reach", "ENCODINGS", "default_encodings", "exact_encodings", "Instance", "build", "solve", "compare", "agree", "judge", "Verdict", "load",
           "size_row", "Status", "status_of", "REFERENCE_FORMULATION"]
