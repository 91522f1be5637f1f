"""The ``footstep-ltl`` command line: solve, compare, cross, bench, figures, report.

Exit codes: 0 proven (optimal or infeasible; for compare and cross: all agree), 1 a limit left
an answer unproven, 2 bad input (one line on stderr, no traceback), 3 an internal error such
as a plan that failed verification, 4 encodings disagree, 5 an infrastructure error (a run
failed outside the encodings: a lost worker, a killed process, no child process).
"""
from __future__ import annotations

import argparse
from pathlib import Path
import json
import math
import re
import sys

from . import api, warmstart
from .agreement import label
from .encodings.footstep import DEFAULT_FORMULATION
from .scenario import MAX_HORIZON
from .encodings.levers import LEVERS
from .errors import InfrastructureError, InputError, TableRefused
from .inputs import check_output
from .solvers import DEFAULT_SOLVER, Status, parse_solver, usages

from .limits import CROSS_TIME_LIMIT, MAX_SEED, MAX_TIME_LIMIT

EXIT_PROVEN, EXIT_UNPROVEN, EXIT_INPUT, EXIT_ERROR, EXIT_DISAGREE, EXIT_INFRA = 0, 1, 2, 3, 4, 5


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2
        raise InputError(message)


def _goal(text: str):
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        raise InputError(f"--goal: expected x,y,theta, got {text!r}") from None
    if len(vals) != 3 or not all(math.isfinite(v) for v in vals):
        raise InputError(f"--goal: expected three finite numbers x,y,theta, got {text!r}")
    return tuple(vals)


def _positive(flag):
    def conv(text):
        try:
            v = float(text)
        except ValueError:
            raise InputError(f"{flag}: expected a number, got {text!r}") from None
        if not (v > 0 and math.isfinite(v)) or v > MAX_TIME_LIMIT:
            raise InputError(f"{flag}: must be a positive number of at most {MAX_TIME_LIMIT:g}, got {text[:40]!r}")
        return v
    return conv


def _int_in(flag, lo, hi):
    def conv(text):
        try:
            v = int(text)
        except ValueError:
            raise InputError(f"{flag}: expected an integer, got {text[:40]!r}") from None
        if not lo <= v <= hi:
            raise InputError(f"{flag}: must be from {lo} to {hi}, got {text[:40]}")
        return v
    return conv


def _instance_args(p, many_encodings=False, cross=False):
    p.add_argument("scenario", help="scenario TOML file (or the name of a shipped one)")
    p.add_argument("--formula", help="LTLf formula in Spot syntax (default: the scenario's)")
    p.add_argument("--horizon", type=_int_in("--horizon", 3, MAX_HORIZON), help="N, footsteps including the two fixed")
    p.add_argument("--goal", type=_goal, help="x,y,theta")
    if many_encodings:
        p.add_argument("--encodings", default=",".join(api.default_encodings()), help="comma-separated encodings")
    else:
        p.add_argument("--encoding", default=api.DEFAULT_ENCODING, help=f"one of {api.ENCODINGS.choices()}")
    _formulation_arg(p)
    p.add_argument("--solver", default=DEFAULT_SOLVER, help=usages())
    p.add_argument("--time-limit", type=_positive("--time-limit"), default=None,
                   help="seconds per run, shared by Spot's translation, the solve, the plan's checks and the "
                        "relaxation (solver CPU time)" + (f"; default {CROSS_TIME_LIMIT:g}" if cross else ""))
    p.add_argument("--semantics", default="ltlf", help="ltlf (finite traces, default) or stutter "
                   "(the last stance held forever: infinite-word LTL)")
    p.add_argument("--warm-start", default="auto", choices=warmstart.MODES,
                   help="a first plan with the heading fixed along a few profiles before the search: "
                        f"auto (from horizon {warmstart.AUTO_HORIZON} on, default), on, off; auto+shift "
                        "and on+shift then improve its plan where turns come a footstep sooner or later")
    p.add_argument("--solver-seed", type=_int_in("--solver-seed", 0, MAX_SEED),
                   help="the solver's random seeds (0: SCIP's default path; s >= 1 shifts SCIP's seeds "
                        "and permutes constraints and variables)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a summary")


def _formulation_arg(p):
    p.add_argument("--formulation", default=DEFAULT_FORMULATION,
                   help=f"paper, tight, or tight+LEVER+... with levers {LEVERS.choices()} "
                        f"(default {DEFAULT_FORMULATION})")


def _load(args):
    from .scenario import load
    sc = load(args.scenario)
    return sc.with_(formula=args.formula, horizon=args.horizon, goal=args.goal)


def _clean(obj):
    """JSON-safe: NaN and infinities become null."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    return obj


def _fmt(v, spec=".6g"):
    return "-" if v is None else format(v, spec)


def _exit_for(rows) -> int:
    statuses = [api.status_of(r) for r in rows]
    if Status.ERROR in statuses:
        return EXIT_ERROR
    if Status.INFRA_ERROR in statuses:
        return EXIT_INFRA
    if any(s.limited for s in statuses):
        return EXIT_UNPROVEN
    return EXIT_PROVEN


PLOT_SUFFIXES = (".png", ".pdf", ".svg")


def _header(sc, settings: str) -> None:
    """The instance line; with missions, their labels and then the formula they expand to."""
    print(f"{sc.name}: {sc.mission_label or sc.formula}  (N = {sc.horizon}, {settings})")
    if sc.missions:
        print(f"expands to {sc.formula}")


def cmd_solve(args) -> int:
    if args.plot:
        check_output(args.plot, "plot", PLOT_SUFFIXES)
    sc = _load(args)
    api.check_encoding(args.encoding)
    api.check_semantics(args.semantics)
    solver = parse_solver(args.solver)
    if args.method == "gcs":
        if args.warm_start not in ("auto", "gcs"):
            raise InputError(f"--method gcs makes its own first plan: it takes no --warm-start {args.warm_start}")
        args.warm_start = "gcs"
    kwargs = dict(encoding=args.encoding, formulation=args.formulation, solver=solver,
                  time_limit=args.time_limit, semantics=args.semantics, warm_start=args.warm_start)
    if args.portfolio > 1:
        from .portfolio import race
        first = args.solver_seed or 0
        try:
            row = race(sc, range(first, first + args.portfolio), **kwargs)
        except (InfrastructureError, RuntimeError) as exc:  # no member answered
            print(f"footstep-ltl: {exc}", file=sys.stderr)
            return EXIT_INFRA if isinstance(exc, InfrastructureError) else EXIT_ERROR
    else:
        row = api.solve(sc, seed=args.solver_seed, **kwargs)
    if args.json:
        print(json.dumps(_clean(row)))
    else:
        _header(sc, f"encoding {row['encoding']}, formulation {row['formulation']}, solver {row['solver']}"
                + (f", {args.semantics} semantics" if args.semantics != "ltlf" else ""))
        print(f"status {row['status']}  objective {_fmt(row.get('objective'), '.6f')}  "
              f"dual bound {_fmt(row.get('dual_bound'), '.6f')}  gap {_fmt(row.get('gap'), '.2e')}  "
              f"nodes {_fmt(row.get('nodes'), 'd') if row.get('nodes') is not None else '-'}")
        print(f"binaries {row.get('binaries')} (encoding {row.get('encoding_binaries')})  "
              f"continuous {row.get('continuous')}  constraints {row.get('constraints')}  "
              f"build {_fmt(row.get('build_seconds'), '.2f')} s  solve {_fmt(row.get('solve_seconds'), '.2f')} s")
        if row.get("warm_start") == "gcs":
            print(f"graph of convex sets ({row.get('gcs_vertices')} vertices, {row.get('gcs_edges')} edges): "
                  f"relaxation bound {_fmt(row.get('gcs_bound'), '.6f')} ({row.get('gcs_relaxation_status') or '-'}, "
                  f"{_fmt(row.get('gcs_relaxation_seconds'), '.2f')} s), best rounded plan "
                  f"{_fmt(row.get('gcs_objective'), '.6f')} ({row.get('gcs_plans')} of {row.get('gcs_candidates')} "
                  f"paths verified), gap {_fmt(row.get('gcs_gap'), '.2e')}, "
                  + ("certified" if row.get("gcs_certified") else "not certified: the solver went on from "
                     + ("the plan" if row.get("gcs_objective") is not None else "no plan"))
                  + (f"; {row['gcs_message']}" if row.get("gcs_message") else ""))
        elif row.get("warmstart_seconds") is not None:
            print(f"warm start {_fmt(row.get('warmstart_objective'), '.6f')} "
                  f"(profile {row.get('warmstart_profile') or '-'}) in {row['warmstart_seconds']:.2f} s, "
                  "included in the solve time"
                  + ("; cut by its time budget, so it may differ on another machine"
                     if row.get("warmstart_clock_bound") else ""))
        if row.get("trace"):
            if sc.contact_ordering:
                print("feet  " + " ".join("L" if f == "left" else "R" for f in row["feet"]))
            print("trace " + " ".join(row["trace"]) +
                  f"  (plan verified: {row.get('plan_ok')}, trace verified: {row.get('trace_ok')})")
        if row.get("portfolio"):
            print(f"portfolio of {row['portfolio']} seeds ({row['portfolio_seeds']}): seed "
                  f"{row['portfolio_winner']} answered in {row['portfolio_wall_seconds']:.2f} s of wall time "
                  f"({row['portfolio_statuses']})")
        if row.get("message"):
            print(row["message"])
    if args.plot and row.get("footsteps"):
        from .bench.plot import draw_plan
        draw_plan(sc, row["footsteps"], row.get("trace"), args.plot,
                  title=f"{sc.name}: {sc.mission_label or sc.formula} (cost {row['objective']:.4f})", feet=row.get("feet"))
    return _exit_for([row])


COMPARE_COLUMNS = [("configuration", "21"), ("status", "10"), ("objective", ">10.6f"),
                   ("objective_judged", ">12.8f"), ("judged_by", "15"), ("gap", ">8.1e"),
                   ("encoding_binaries", ">6d"), ("binaries", ">6d"), ("continuous", ">6d"),
                   ("constraints", ">6d"), ("automaton_states", ">4d"), ("automaton_transitions", ">5d"),
                   ("translate_seconds", ">7.3f"), ("build_seconds", ">6.2f"), ("solve_seconds", ">8.2f"),
                   ("nodes", ">7d"), ("trace_ok", ">5")]
HEADERS = {"objective_judged": "judged", "judged_by": "judged by", "encoding_binaries": "+bin", "binaries": "bin", "continuous": "cont", "constraints": "rows",
           "automaton_states": "Q", "automaton_transitions": "E", "translate_seconds": "transl",
           "build_seconds": "build", "solve_seconds": "solve", "trace_ok": "ok", "solver_seed": "seed"}


def _width(spec: str) -> str:
    """The alignment and width part of a format spec ('>10.5f' -> '>10')."""
    return re.match(r"[<>^]?\d*", spec).group(0)


def print_table(rows, columns=COMPARE_COLUMNS, file=None):
    def cell(v, spec):
        width = _width(spec)
        if v is None or (isinstance(v, float) and not math.isfinite(v)):
            return format("-", width or "")
        try:
            return format(v, spec)
        except (ValueError, TypeError):
            return format(str(v), width or "")
    rows = [{**r, "configuration": label(r) if "encoding" in r else None} for r in rows]
    # a text column (a spec that is only a width) widens to its longest cell: the columns stay aligned
    columns = [(k, str(max([int(s), *(len(str(r[k])) for r in rows if r.get(k) is not None)]))
                if s.isdigit() else s) for k, s in columns]
    print(" ".join(format(HEADERS.get(key, key), _width(spec)) for key, spec in columns), file=file)
    for r in rows:
        print(" ".join(cell(r.get(k), s) for k, s in columns), file=file)


def _reference(args):
    """The reference formulation of --reference (None for 'none')."""
    ref = getattr(args, "reference", api.REFERENCE_FORMULATION)
    if ref == "none":
        return None
    try:
        api.check_formulation(ref)
    except InputError as exc:
        raise InputError(f"{exc.message} (or none for no reference row)", "reference") from None
    return ref


def cmd_compare(args) -> int:
    sc = _load(args)
    encs = _encoding_list(args.encodings)
    solver = parse_solver(args.solver)
    api.check_semantics(args.semantics)
    out = api.compare(sc, encs, args.formulation, solver, args.time_limit, semantics=args.semantics,
                      warm_start=args.warm_start, seed=args.solver_seed, reference=_reference(args),
                      levers=_lever_list(args.levers, args.formulation))
    if args.json:
        print(json.dumps(_clean(out)))
    else:
        _header(sc, f"formulation {args.formulation}, solver {solver}")
        print_table(out["rows"])
        for r in out["rows"]:
            if r.get("auto_choice"):
                print(f"{r['encoding']} chose {r['auto_choice']}: {r['auto_reason']}")
        print({"agree": "agree: yes", "disagree": "agree: NO"}.get(out["verdict"], "agree: CANNOT JUDGE"))
        for p in out["problems"] or out["reasons"]:
            print("  " + p)
    if out["verdict"] == "disagree":
        return EXIT_DISAGREE
    code = _exit_for(out["rows"])
    return EXIT_UNPROVEN if code == EXIT_PROVEN and out["verdict"] != "agree" else code


def _size(text: str):
    try:
        a, b = (int(v) for v in text.split(":"))
    except ValueError:
        raise InputError(f"--size: expected a:b (tree sizes), got {text!r}") from None
    if not 1 <= a <= b:
        raise InputError(f"--size: need 1 <= a <= b, got {text!r}")
    return a, b


def _lever_list(text, formulation: str):
    """--levers: None (every registered lever the formulation lacks), "none", or a list."""
    if text is None:
        return None
    if text.strip() == "none":
        return []
    levers = [lv.strip() for lv in text.split(",") if lv.strip()]
    if not levers:
        raise InputError("--levers: give levers, or none")
    for lv in levers:
        if lv not in api.LEVERS:
            raise InputError(f"--levers: unknown lever {lv!r} (choose from {api.LEVERS.choices()})")
        if lv in formulation.split("+"):
            raise InputError(f"--levers: {lv} is already in the formulation {formulation}")
    return levers


def _encoding_list(text: str):
    encs = [e.strip() for e in text.split(",") if e.strip()]
    if not encs:
        raise InputError("--encodings: give at least one encoding")
    for e in encs:
        api.check_encoding(e)
    return encs


def _cross_formulas(args, sc):
    """The formulas of a cross-check from exactly one of --random, --patterns, --formulas."""
    from .bench import cross as cr
    given = [f for f, v in (("--random", args.random), ("--patterns", args.patterns),
                            ("--formulas", args.formulas)) if v is not None]
    if len(given) != 1:
        raise InputError("give exactly one of --random N, --patterns FAMILY or --formulas FILE"
                         + (f" (got {' and '.join(given)})" if given else ""))
    if args.random is None:
        for flag, v in (("--formula-seed", args.formula_seed), ("--size", args.size)):
            if v is not None:
                raise InputError(f"{flag}: only with --random (it draws the random formulas)")
    if args.random is not None:
        if args.formula_seed is None:
            raise InputError("--formula-seed: required with --random")
        props = sc.propositions if sc.contact_ordering else sc.region_names
        size = args.size or DEFAULT_SIZE
        texts = cr.random_formulas(props, args.random, args.formula_seed, size)
        _few(len(texts), args.random, size, len(props))
        return texts, f"random, seed {args.formula_seed}"
    if args.patterns is not None:
        return cr.pattern_formulas(args.patterns, sc.region_names), f"{args.patterns} patterns"
    texts = cr.file_formulas(args.formulas)
    for n, t in enumerate(texts, 1):  # every formula checked before anything runs
        try:
            sc.with_(formula=t)
        except InputError as exc:
            raise InputError(f"{args.formulas}: formula {n}: {exc.message}") from None
    return texts, args.formulas


#: randltl's tree sizes when --size is not given
DEFAULT_SIZE = (5, 15)


def _few(made: int, asked: int, size, props: int, where: str = "") -> None:
    """Say it when randltl made fewer distinct formulas than asked (small trees over few
    propositions have only so many)."""
    if made < asked:
        print(f"{where}randltl made only {made} distinct formulas of the {asked} asked (tree sizes "
              f"{size[0]}:{size[1]} over {props} propositions); cross-checking those {made}")


def _refuse_unused(args, flags: dict) -> None:
    """One line for the first flag given that this command does not use: {dest: why}."""
    for dest, why in flags.items():
        v = getattr(args, dest, None)
        if v is not None and v is not False:
            raise InputError(f"--{dest.replace('_', '-')}: {why}")


def _out_path(args, default: str) -> str:
    """The table's path: --out, or ``default`` (its folder made when missing); errors name
    --out only when the user gave it."""
    if args.resume and args.overwrite:
        raise InputError("give --resume (append the missing runs) or --overwrite (replace the table), not both")
    out = args.out or default
    check_output(out, "out" if args.out else None, (".csv",), create=True)
    return out


def _table_message(exc: TableRefused) -> str:
    if exc.missing:
        return (f"{exc.path}: not a results table of this version (no column {', '.join(exc.missing)}); "
                "give another file, or --overwrite to replace it")
    return f"{exc.path}: the table exists; add --resume to run only the runs it lacks, or --overwrite to replace it"


def _print_disagreements(res) -> None:
    for d in res.get("unjudged", []):
        print(f"CANNOT JUDGE {d['formula']}: " + "; ".join(d["reasons"]))
    for d in res["disagreements"]:
        print(f"DISAGREE on {d['formula']}")
        for p in d["problems"]:
            print("  " + p)
        for r in d["rows"]:
            print(f"    {r['encoding']}/{r.get('formulation')}: {r['status']} objective {_fmt(r.get('objective'), '.8g')} "
                  f"judged {_fmt(r.get('objective_judged'), '.10g')} ({r.get('judged_by')}) "
                  f"trace {' '.join(r['trace'] or []) or '-'} trace_ok {r.get('trace_ok')}")


def cmd_cross(args) -> int:
    from .bench.cross import CrossCheck, Execution, cross
    _refuse_unused(args, {
        "seed": "renamed: give --formula-seed (the random formulas' seed) or --solver-seed (the solver's)",
        "formula": "cross does not use it: the formulas come from --random, --patterns or --formulas",
        "json": "cross has no JSON output: it prints a summary and writes its table (--out)"})
    sc = _load(args)
    encs = _encoding_list(args.encodings)
    solver = parse_solver(args.solver)
    api.check_semantics(args.semantics)
    api.check_formulation(args.formulation)
    formulas, source = _cross_formulas(args, sc)
    out = _out_path(args, f"results/cross-{sc.name}.csv")
    ref = _reference(args)
    _check_cluster(args)
    check = CrossCheck(formulas=formulas, seed=args.formula_seed, encodings=encs, formulation=args.formulation,
                       solver=solver, time_limit=args.time_limit, semantics=args.semantics,
                       warm_start=args.warm_start, solver_seed=args.solver_seed, reference=ref,
                       goal_seed=args.goal_seed)
    res = cross(sc, check=check, execution=Execution(out=out, quiet=args.quiet, jobs=args.jobs, resume=args.resume,
                                                     overwrite=args.overwrite, cluster=args.cluster))
    _print_disagreements(res)
    c, dv = res["counts"], res["diversity"]
    refs = f" + {api.REFERENCE_ENCODING}/{ref}" if ref and ref != args.formulation else ""
    print(f"{len(res['formulas'])} formulas x {len(encs)} encodings{refs} on {sc.name} (N = {sc.horizon}, {source}, "
          f"{args.semantics}): {c['satisfiable']} satisfiable, {c['unsatisfiable']} unsatisfiable, "
          f"{c['time_limit']} time-limited, {c['disagree']} disagreements, {c['cannot_judge']} cannot be judged; "
          f"{dv['optimal_traces']} distinct optimal traces, {dv['discrete_plans']} distinct discrete plans; table {out}")
    return _cross_exit(c)


def _check_cluster(args) -> None:
    """--cluster answered, its workers fit (one line otherwise), and not given with --jobs."""
    if args.cluster is None:
        return
    if args.jobs != 1:
        raise InputError("a run on --cluster uses the cluster's workers; give --jobs or --cluster, not both",
                         param="jobs")
    from .bench.executor import check_cluster
    check_cluster(args.cluster)


def _cross_exit(c) -> int:
    if c["disagree"]:
        return EXIT_DISAGREE
    return EXIT_UNPROVEN if (c["time_limit"] or c["cannot_judge"]) else EXIT_PROVEN


def _bench_cross(suite, args) -> int:
    """A cross-check suite: every [[cross]] entry into one table."""
    from .bench import cross as cr
    from .bench.table import prepare
    why = "a cross-check suite does not use it (its entries give their own settings)"
    _refuse_unused(args, {"repeat": why, "seeds": why})
    out = _out_path(args, f"results/{suite.name}.csv")
    plans = []
    for c in suite.cross:  # every entry's formulas made and checked before the table is touched
        sc = c["scenario_obj"]
        formulas = cr.entry_formulas(c)
        if "patterns" not in c and "formulas" not in c:
            props = sc.propositions if sc.contact_ordering else sc.region_names
            _few(len(formulas), c["random"], c["size"], len(props), f"{c['name']}: ")
        for t in formulas:
            sc.with_(formula=t)
        plans.append((c, sc, formulas))
    _check_cluster(args)
    prepare(out, args.resume, args.overwrite)
    total = {"satisfiable": 0, "unsatisfiable": 0, "time_limit": 0, "disagree": 0, "cannot_judge": 0}
    run = cr.Execution(out=out, quiet=args.quiet, jobs=args.jobs, resume=True, fresh=False, cluster=args.cluster)
    for c, sc, formulas in plans:
        res = cr.cross(sc, check=cr.CrossCheck.of_entry(c, formulas, suite.name, args.time_limit), execution=run)
        _print_disagreements(res)
        cnt, dv = res["counts"], res["diversity"]
        label = c["name"] + (f" [{c['part'][0]}:{c['part'][1]}]" if "part" in c else "")
        print(f"{label}: {len(res['formulas'])} formulas: {cnt['satisfiable']} satisfiable, "
              f"{cnt['unsatisfiable']} unsatisfiable, {cnt['time_limit']} time-limited, "
              f"{cnt['disagree']} disagreements, {cnt['cannot_judge']} cannot be judged; "
              f"{dv['optimal_traces']} distinct optimal traces, {dv['discrete_plans']} discrete plans")
        total = {k: total[k] + cnt[k] for k in total}
    from .bench.table import read
    dv = cr.diversity(read(out).to_dict("records")) if Path(out).exists() else {}
    print(f"{suite.name}: {total}; diversity {dv}; table {out}")
    return _cross_exit(total)


def cmd_bench(args) -> int:
    from .bench import harness, verdicts as vd
    from .bench.executor import local_portfolios
    from .bench.suites import load_suite
    from .bench.table import prepare, read, write_parquet
    suite = load_suite(args.suite, args.repeat, args.time_limit, args.seeds, _command(args))
    if suite.kind == "cross":
        return _bench_cross(suite, args)
    out = _out_path(args, f"results/{suite.name}.csv")
    local_portfolios(suite.runs, args.cluster, args.jobs)  # before prepare may replace the table
    _check_cluster(args)
    prepare(out, args.resume, args.overwrite)
    rows = harness.run_runs(suite.runs, out, jobs=args.jobs, cluster=args.cluster,
                            resume=args.resume, quiet=args.quiet)
    df = read(out)
    print(f"{suite.name}: {len(rows)} runs this time, {len(df)} rows in {out}")
    cols = [("case", "24"), ("formulation", "6"), ("repeat", ">3d"), ("solver_seed", ">4d")] + COMPARE_COLUMNS[:5] + \
        [("encoding_binaries", ">6d"), ("binaries", ">6d"), ("solve_seconds", ">8.2f"), ("trace_ok", ">5")]
    print_table(rows, cols)
    pq = write_parquet(out)
    if pq:
        print(f"also {pq}")
    records = df.to_dict("records")
    verdicts = vd.group_verdicts(records)
    counts = {"agree": 0, "disagree": 0, "cannot judge": 0}
    for key, v in verdicts:
        counts[v.verdict] += 1
        if v.disagree:
            print(f"DISAGREE in {key}: " + "; ".join(v.problems))
        elif not v.agree and len(v.reasons) and not v.reasons[-1].endswith("nothing to compare"):
            print(f"CANNOT JUDGE {key}: " + "; ".join(v.reasons))
    print(f"verdicts over the table's cases: {counts['agree']} agree, {counts['disagree']} disagree, "
          f"{counts['cannot judge']} cannot be judged")
    infra = vd.infra_failures(records)
    for r in infra:
        print(f"INFRASTRUCTURE ERROR in {(r['suite'], r['case'])} {r['encoding']}: {r['message']}")
    if infra:
        print(f"{len(infra)} runs failed outside the encodings (not compared); "
              "run again with --resume to redo them")
    if counts["disagree"]:
        return EXIT_DISAGREE
    return EXIT_INFRA if infra else _exit_for(rows)


def _command(args) -> str:
    """The command line that was run, as a shell would take it back."""
    import shlex
    return " ".join(["footstep-ltl"] + [shlex.quote(a) for a in getattr(args, "argv", [])])


def cmd_reach(args) -> int:
    if args.plot:
        check_output(args.plot, "plot", PLOT_SUFFIXES)
    sc = _load(args)
    api.check_encoding(args.encoding)
    res = api.reach(sc, args.region, args.within, args.min, args.encoding, args.formulation,
                    parse_solver(args.solver), args.time_limit)
    last = res["rows"][-1]
    if args.json:
        print(json.dumps(_clean(res)))
    else:
        K = res["within"]
        if res["reachable"] is True:
            smallest = ""
            if args.min:
                smallest = (" (the smallest such K)" if res["minimal_proven"] else
                            " (a limit stopped the search: smaller K not excluded)")
            print(f"{args.region} is reachable within {K} footsteps{smallest}: footstep {res['first']} "
                  f"in {args.region}; witness plan (verified: {last['trace_ok']}):")
            print("trace " + " ".join(last["trace"]))
        elif res["reachable"] is False:
            print(f"{args.region} is not reachable within {K} footsteps (the solver proved infeasibility)")
        else:
            print(f"undecided within {K} footsteps: {last['status']} {last.get('message', '')}")
    if args.plot and last.get("footsteps"):
        from .bench.plot import draw_plan
        draw_plan(sc.with_(formula=last["formula"], horizon=len(last["footsteps"])), last["footsteps"],
                  last["trace"], args.plot, feet=last.get("feet"))
    if res["reachable"] is None:
        return EXIT_ERROR if api.status_of(last) == Status.ERROR else EXIT_UNPROVEN
    if args.min and res["reachable"] and not res["minimal_proven"]:
        return EXIT_UNPROVEN
    return EXIT_PROVEN


def cmd_auto_fit(args) -> int:
    from .bench.selector import (GRID, candidates, fit_by_model, held_out_families, joined, matrix, measured_auto,
                                 one_formulation, render_drift, render_models, render_trees, reproducible,
                                 tree_measure)
    from .bench.table import read_checked
    if args.write_trees:
        check_output(args.write_trees, "write_trees", (".json",))
    tables = []
    for path in args.table:
        df = read_checked(path)
        missing = [c for c in ("formula_subformulas", "automaton_states") if c not in df.columns]
        if missing:
            raise InputError(f"{path}: no column {', '.join(missing)} (the rule reads the formula's and the "
                             "automaton's sizes, which tables of older versions do not record)")
        tables.append((path, df))
    where = " + ".join(args.table)
    if len(tables) > 1:
        df, drift = joined(tables)
    else:
        df, drift = one_formulation(tables[0][1], where), []
    encs = candidates(df)
    if not set(encs) & set(GRID["fallback"]):
        raise InputError(f"{where}: no rows of {', '.join(GRID['fallback'])} (the rule's fallback "
                         "is one of them)")
    m = matrix(df, encs)
    if not len(m):
        raise InputError(f"{where}: no instance that every encoding ran")
    if drift:
        print(render_drift(drift))
    # a richer rule class, fitted in sample and held out (first: a bad formula cell fails early)
    trees = tree_measure(df, m) if {"formula", "horizon"} <= set(df.columns) else None
    res = fit_by_model(m)
    res["auto"] = measured_auto(df)
    print(render_models(res, reproducible(df, encs), held_out_families(m)))
    if trees is not None:
        print(render_trees(trees))
    if args.write_trees:
        from .automata.selector import trees_json
        if trees is None:
            raise InputError(f"{where}: no formula and horizon columns, so no trees to write", param="write_trees")
        Path(args.write_trees).write_text(trees_json(trees["trees"], args.table, _command(args)))
        print(f"wrote the trees to {args.write_trees}")
    if args.held_out:
        from .bench.selector import render_elsewhere, trees_elsewhere
        if trees is None:
            raise InputError(f"{where}: no formula and horizon columns, so no trees to time on {args.held_out}")
        other = trees_elsewhere(trees["trees"], read_checked(args.held_out))
        if other is None:
            raise InputError(f"{args.held_out}: no instance of a base model the trees cover, with every "
                             "encoding their leaves name")
        print(render_elsewhere(other, args.held_out))
    return 0


def cmd_figures(args) -> int:
    from .bench.figures import draw_all
    ref = None
    if Path(args.out).exists() and not Path(args.out).is_dir():
        raise InputError(f"--out: {args.out} is a file, not a folder")
    if args.reference:
        key, _, val = args.reference.partition("=")
        if key not in ("encoding", "formulation", "solver") or not val:
            raise InputError(f"--reference: expected encoding=NAME, formulation=NAME or solver=NAME, got {args.reference!r}")
        ref = {key: val}
    try:
        paths = draw_all(args.table, args.out, ref, per_case=args.per_case)
    except PermissionError as exc:
        raise InputError(f"--out: {args.out}: {exc.strerror}") from None
    for p in paths:
        print(p)
    return EXIT_PROVEN


def _pattern_dict(cls) -> dict:
    return {"name": cls.name, "family": cls.family, "intent": cls.intent, "takes": cls.signature(),
            "template": cls.template, "ltlf": cls.meaning["ltlf"], "stutter": cls.meaning["stutter"],
            "examples": [{"trace": t, "ltlf": a, "stutter": b, "locations": list(ls)}
                         for t, a, b, ls in cls.examples]}


def _print_catalogue() -> None:
    from .patterns import FAMILIES, PATTERNS
    origins = [c.origin for c in PATTERNS.values()]
    print(f"{origins.count('catalogue')} patterns of the catalogue of Menghi et al., \"Specification Patterns for "
          "Robotic Missions\" (IEEE TSE 47(10), 2021), with their LTL templates, and "
          f"{origins.count('extension')} extension(s) and {origins.count('variant')} variant(s) of this tool "
          "(marked):")
    for family in FAMILIES:
        print(f"\n{family}")
        for cls in (c for c in PATTERNS.values() if c.family == family):
            mark = "" if cls.origin == "catalogue" else f" [{cls.origin}]"
            print(f"  {cls.name}{mark} ({cls.signature()}): {cls.intent}\n      {cls.template}")


def _print_pattern(cls) -> None:
    print(f"{cls.name} ({cls.family}): {cls.intent}")
    for key, text in (("takes", cls.signature()), ("template", cls.template),
                      ("ltlf", cls.meaning["ltlf"]), ("stutter", cls.meaning["stutter"])):
        print(f"{key:9s} {text}")
    verdict = {True: "satisfies", False: "violates"}
    for trace, a, b, ls in cls.examples:
        print(f"example  {trace:16s} ltlf: {verdict[a]:9s}  stutter: {verdict[b]:9s}  "
              f"(locations {', '.join(ls)}" + ("; condition c" if cls.condition else "")
              + ("; times 2" if cls.times else "") + ")")


def cmd_patterns(args) -> int:
    from .patterns import PATTERNS, mission
    if args.name is None:
        if args.json:
            print(json.dumps([_pattern_dict(c) for c in PATTERNS.values()]))
        else:
            _print_catalogue()
        return EXIT_PROVEN
    try:
        cls = PATTERNS[PATTERNS.check(args.name)]
    except InputError as exc:
        raise InputError(f"patterns: {exc}") from None
    if not args.locations:
        _refuse_unused(args, {k: "only with locations (it goes into the pattern's formula)"
                              for k in ("condition", "times")})
        if args.json:
            print(json.dumps(_pattern_dict(cls)))
        else:
            _print_pattern(cls)
        return EXIT_PROVEN
    data = {"pattern": args.name, "locations": args.locations}
    data.update({k: getattr(args, k) for k in ("condition", "times") if getattr(args, k) is not None})
    m = mission(data, args.locations + ([args.condition] if args.condition else []), "patterns")
    print(json.dumps({"mission": m.label(), "formula": m.formula()}) if args.json else m.formula())
    return EXIT_PROVEN


def cmd_report(args) -> int:
    from .bench.report import write_report
    if not Path(args.table).exists():
        raise InputError(f"{args.table}: no such table")
    out = args.out or str(Path("results") / "reports" / Path(args.table).stem)
    for p in write_report(args.table, out, _command(args), per_case=args.per_case):
        print(p)
    return EXIT_PROVEN


def cmd_gcs_bounds(args) -> int:
    """product-gcs's relaxation bound on every instance of a saved table, beside the table's
    optimum and relaxation bounds; a CSV to --out and the summary to stdout."""
    from tqdm import tqdm
    import pandas as pd
    from .bench.gcs_bounds import each_bound, instances, summary
    from .bench.table import appender, read_checked
    if args.out:
        check_output(args.out, "out", (".csv",))
    df = read_checked(args.table)
    try:
        todo = instances(df)
    except InputError as exc:
        raise InputError(f"{args.table}: {exc.message}") from None
    rows, sink = [], None
    if args.resume and not args.out:
        raise InputError("--resume needs --out (the table to append to)", param="resume")
    if args.out and args.resume and Path(args.out).exists():
        try:
            done = pd.read_csv(args.out)
        except (OSError, ValueError) as exc:
            raise InputError(f"{args.out}: cannot be read as a table ({exc})", param="out") from None
        if not {"instance_digest", "semantics", "gcs_bound"} <= set(done.columns):
            raise InputError(f"{args.out}: not a gcs-bounds table (no instance_digest, semantics, gcs_bound)",
                             param="out")
        rows = done.to_dict("records")
        seen = set(zip(done.instance_digest, done.semantics))
        todo = todo[[(d, s) not in seen for d, s in zip(todo.instance_digest, todo.semantics)]]
    elif args.out:
        Path(args.out).unlink(missing_ok=True)
    if args.out:  # each instance's row is appended as it finishes: an interrupted run keeps them
        sink = appender(args.out)
    with tqdm(total=len(todo), disable=args.quiet or not sys.stderr.isatty(), unit="instance") as bar:
        for row in each_bound(todo, args.time_limit):
            rows.append(row)
            if sink:
                sink.append(row)
            bar.update(1)
    print(summary(pd.DataFrame(rows)))
    if args.out:
        print(f"wrote {args.out}")
    return 0


def cmd_field(args) -> int:
    """The field's claims (LNF against the Logic Tree, hull and log against big-M) from a
    saved table that ran them side by side; Markdown to stdout, and to --out."""
    from .bench import field
    from .bench.table import read_checked
    if args.figures and not args.out:
        raise InputError("--figures: draws beside the --out file; give --out too")
    if args.out:
        check_output(args.out, "out", (".md",))
    df = read_checked(args.table)
    missing = [c for c in field.COLUMNS if c not in df.columns]
    if missing:
        raise InputError(f"{args.table}: no column {', '.join(missing)} (the claims read the relaxation "
                         "bounds and the model sizes: a bench table, not a cross-check's)")
    if not len(field.parse(df)):
        raise InputError(f"{args.table}: no rows of the field's configurations (direct, direct-tight, lnf, "
                         "lnf-lt, direct with hull or log) on cases of the families generator")
    text = field.markdown(df, Path(args.table).name, _command(args))
    print(text)
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(text + "\n")
        if args.figures:
            for p in field.figures(df, Path(args.out).parent):
                print(p)
    return EXIT_PROVEN


def cmd_mutants(args) -> int:
    """Each planted bug applied to a copy of the package, the suite's first formulas run until
    the first disagreement: 0 when every bug is caught and the control agrees throughout, 1
    when a bug is missed, 4 when the control (no bug) disagrees."""
    from concurrent.futures import ThreadPoolExecutor
    from .bench import mutants as mt
    from .bench.suites import load_suite
    names = mt.check_mutants(["none"] + [m for m in (args.mutants.split(",") if args.mutants else mt.MUTANTS)
                                         if m and m != "none"])
    if load_suite(args.suite).kind != "cross":
        raise InputError(f"{args.suite}: not a cross-check suite ([[cross]] entries)")
    if args.out:
        check_output(args.out, "out", (".json",))
    with ThreadPoolExecutor(args.jobs) as pool:
        results = list(pool.map(lambda n: mt.run_mutant(n, args.suite, args.formulas, args.time_limit), names))
    for r in results:
        what = ("CAUGHT" if r["caught"] else "missed") if r["mutant"] != "none" else \
            ("control DISAGREES" if r["caught"] else "control agrees")
        at = f" at formula {r['formulas_run']}: {r['first_disagreement']}" if r["caught"] else f" over {r['formulas_run']} formulas"
        print(f"{r['mutant']:17} {what}{at} ({r['seconds']:.0f} s; verdicts {r['verdicts']})")
        for p in r["problems"][:1]:
            print(f"    {p[:160]}")
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps({"suite": args.suite, "formulas": args.formulas, "results": results}, indent=1))
    if results[0]["caught"]:
        return EXIT_DISAGREE
    return EXIT_PROVEN if all(r["caught"] for r in results[1:]) else EXIT_UNPROVEN


def _reference_arg(p):
    p.add_argument("--reference", default=api.REFERENCE_FORMULATION,
                   help=f"formulation of the independent reference row, solved with {api.REFERENCE_ENCODING} "
                        f"(default {api.REFERENCE_FORMULATION}; none for no reference)")


def _table_args(p, default: str, jobs_help: str) -> None:
    """The flags of a command that runs runs into a table (``cross``, ``bench``): where the
    table goes and what happens to one already there, and where the runs run."""
    p.add_argument("--out", help=f"CSV table (default {default})")
    p.add_argument("--jobs", type=_int_in("--jobs", 1, 64), default=1, help=jobs_help)
    p.add_argument("--cluster", help="address of a running Dask distributed scheduler (in place of --jobs)")
    p.add_argument("--resume", action="store_true", help="append to the table: run only the runs it lacks")
    p.add_argument("--overwrite", action="store_true", help="replace the table if it exists")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def _parser_solve(sub) -> None:
    """``footstep-ltl solve``."""
    s = sub.add_parser("solve", help="solve one scenario with one encoding")
    _instance_args(s)
    s.add_argument("--plot", help="draw the plan to FILE.png (or .pdf)")
    s.add_argument("--method", default="bnb", choices=("bnb", "gcs"),
                   help="bnb: the solver's branch and bound (default); gcs: first the graph of convex sets' "
                        "relaxation (product-gcs, by Clarabel) as a bound and its rounded plans, a certified "
                        "optimum when they meet within 1e-6, else the solver from the best plan (recorded "
                        "as warm start gcs)")
    s.add_argument("--portfolio", type=_int_in("--portfolio", 1, 64), default=1, metavar="K",
                   help="race K solver seeds (from --solver-seed on), one process each; the first proof "
                        "wins (wall-clock time on K cores)")
    s.set_defaults(func=cmd_solve)


def _parser_compare(sub) -> None:
    """``footstep-ltl compare``."""
    c = sub.add_parser("compare", help="solve one scenario with several encodings and check they agree")
    _instance_args(c, many_encodings=True)
    _reference_arg(c)
    c.add_argument("--levers", help="comma-separated levers, each run once more with direct in the "
                   "formulation plus that lever, or none (default: every registered lever the "
                   "formulation lacks)")
    c.set_defaults(func=cmd_compare)


def _parser_cross(sub) -> None:
    """``footstep-ltl cross``."""
    x = sub.add_parser("cross", help="cross-check encodings on random formulas")
    _instance_args(x, many_encodings=True, cross=True)
    x.set_defaults(time_limit=CROSS_TIME_LIMIT)
    x.add_argument("--random", type=_int_in("--random", 1, 100_000), help="number of random formulas")
    x.add_argument("--formula-seed", type=_int_in("--formula-seed", 0, MAX_SEED),
                   help="seed of the random formulas (with --random)")
    x.add_argument("--seed", help=argparse.SUPPRESS)
    x.add_argument("--size", type=_size, help="formula tree sizes a:b (with --random; default 5:15)")
    x.add_argument("--patterns", help="a family of Spot's patterns: dac, eh, sb or p")
    x.add_argument("--formulas", help="a file of formulas, one per line")
    _table_args(x, "results/cross-NAME.csv", "parallel local processes")
    x.add_argument("--goal-seed", type=_int_in("--goal-seed", 0, MAX_SEED),
                   help="give every formula its own goal, drawn from this seed (a point of a random region)")
    _reference_arg(x)
    x.set_defaults(func=cmd_cross)


def _parser_bench(sub) -> None:
    """``footstep-ltl bench``."""
    b = sub.add_parser("bench", help="run a benchmark suite (bench/suites/NAME.toml)")
    b.add_argument("suite")
    b.add_argument("--repeat", type=_int_in("--repeat", 1, 1000), help="clock repeats of each run (same path)")
    b.add_argument("--seeds", type=_int_in("--seeds", 1, 1000),
                   help="run each configuration with solver seeds 0..K-1 (default: the suite's seeds, or 1)")
    b.add_argument("--time-limit", type=_positive("--time-limit"))
    _table_args(b, "results/SUITE.csv", "parallel local processes (timings then disturb each other)")
    b.set_defaults(func=cmd_bench)


def _parser_mutants(sub) -> None:
    """``footstep-ltl mutants``."""
    mu = sub.add_parser("mutants", help="measure a cross-check suite's power: planted bugs it must catch")
    mu.add_argument("suite", help="a cross-check suite (bench/suites/NAME.toml or a path)")
    mu.add_argument("--formulas", type=_int_in("--formulas", 1, 100_000), default=100,
                    help="the suite's first K formulas (default 100)")
    mu.add_argument("--mutants", help="comma-separated planted bugs (default: all)")
    mu.add_argument("--jobs", type=_int_in("--jobs", 1, 64), default=1, help="mutants checked in parallel")
    mu.add_argument("--time-limit", type=_positive("--time-limit"), help="seconds per solve (default: the suite's)")
    mu.add_argument("--out", help="JSON file of the results")
    mu.set_defaults(func=cmd_mutants)


def _parser_reach(sub) -> None:
    """``footstep-ltl reach``."""
    r = sub.add_parser("reach", help="accessibility: can footstep K (or earlier) be in a region?")
    r.add_argument("scenario")
    r.add_argument("--region", required=True)
    r.add_argument("--within", type=_int_in("--within", 1, MAX_HORIZON), required=True, help="K, a footstep number (1-based)")
    r.add_argument("--min", action="store_true", help="search the smallest K up to --within")
    r.add_argument("--encoding", default="direct-tight", help=f"one of {api.ENCODINGS.choices()}")
    _formulation_arg(r)
    r.add_argument("--solver", default=DEFAULT_SOLVER, help=usages())
    r.add_argument("--time-limit", type=_positive("--time-limit"))
    r.add_argument("--json", action="store_true")
    r.add_argument("--plot", help="draw the witness plan to FILE.png")
    r.set_defaults(func=cmd_reach, formula=None, horizon=None, goal=None)


def _parser_patterns(sub) -> None:
    """``footstep-ltl patterns``."""
    t = sub.add_parser("patterns", help="the mission specification patterns: the catalogue, one "
                       "pattern, or its formula for given locations")
    t.add_argument("name", nargs="?", help="a pattern: show it (with locations: print its formula)")
    t.add_argument("locations", nargs="*", help="the locations l1 .. ln (region names)")
    t.add_argument("--condition", help="the condition c (avoidance) or stimulus p (trigger)")
    t.add_argument("--times", type=_int_in("--times", 1, MAX_HORIZON), help="the count n (restricted avoidance)")
    t.add_argument("--json", action="store_true")
    t.set_defaults(func=cmd_patterns)


def _parser_figures(sub) -> None:
    """``footstep-ltl figures``."""
    g = sub.add_parser("figures", help="draw every figure from a saved table")
    g.add_argument("table")
    g.add_argument("--out", default="results/figures")
    g.add_argument("--reference", help="configuration the summary's ratios are taken against, "
                   "e.g. formulation=paper (default: paper formulation if present, else encoding=direct)")
    g.add_argument("--per-case", action="store_true",
                   help="draw the per-case figures (plans, anytime plots, per-case panels) also for a table of "
                        "more than 40 cases")
    g.set_defaults(func=cmd_figures)


def _parser_auto_fit(sub) -> None:
    """``footstep-ltl auto-fit``."""
    af = sub.add_parser("auto-fit", help="the auto encoding's rule fitted on a saved table (single best, "
                        "virtual best, the gap the rule closes); no solver needed")
    af.add_argument("table", nargs="+", help="a saved table; several tables of the same instances are joined, "
                    "each encoding's runs taken from the first table that ran it (the drift of an encoding two "
                    "tables ran is printed)")
    af.add_argument("--held-out", metavar="TABLE", help="also time the trees fitted here, and auto's shipped "
                    "ones, on this table's runs (instances they were not fitted on)")
    af.add_argument("--write-trees", metavar="FILE.json", help="write the trees fitted here as auto reads them, "
                    "with the SHA-256 of each table (automata/auto_trees.json is the shipped file)")
    af.set_defaults(func=cmd_auto_fit)


def _parser_gcs_bounds(sub) -> None:
    """``footstep-ltl gcs-bounds``."""
    gb = sub.add_parser("gcs-bounds", help="product-gcs's relaxation bound (the gcs method's) on every instance "
                        "of a saved table, beside its optimum and its rows' relaxation bounds")
    gb.add_argument("table")
    gb.add_argument("--out", help="CSV of the bounds, one row per instance")
    gb.add_argument("--time-limit", type=_positive("--time-limit"), default=None, help="seconds of Clarabel per instance")
    gb.add_argument("--resume", action="store_true", help="append to --out: bound only the instances it lacks")
    gb.add_argument("--quiet", action="store_true", help="no progress bar")
    gb.set_defaults(func=cmd_gcs_bounds)


def _parser_field(sub) -> None:
    """``footstep-ltl field``."""
    fd = sub.add_parser("field", help="the field's claims (LNF, hull, log) tested on a saved table (no solver needed)")
    fd.add_argument("table")
    fd.add_argument("--out", help="also write the Markdown to this .md file")
    fd.add_argument("--figures", action="store_true",
                    help="with --out: also draw field-network, field-bounds and field-time beside it")
    fd.set_defaults(func=cmd_field)


def _parser_report(sub) -> None:
    """``footstep-ltl report``."""
    rp = sub.add_parser("report", help="a self-contained Markdown report of a saved table (no solver needed)")
    rp.add_argument("table")
    rp.add_argument("--out", help="folder of report.md and its figures (default results/reports/TABLE-NAME)")
    rp.add_argument("--per-case", action="store_true",
                    help="the per-case anytime plots and per-instance table also for a table of more than 40 cases")
    rp.set_defaults(func=cmd_report)


#: each command's parser, in the order ``--help`` lists them
PARSERS = (_parser_solve, _parser_compare, _parser_cross, _parser_bench, _parser_mutants, _parser_reach,
           _parser_patterns, _parser_figures, _parser_auto_fit, _parser_gcs_bounds, _parser_field, _parser_report)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="footstep-ltl", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", parser_class=_Parser)
    for add in PARSERS:
        add(sub)
    return p


def _flag_message(exc: InputError, parser, args) -> str:
    """The error with the flag of the command that passed the bad value (``param`` ``encoding``
    is ``--encoding``, or ``--encodings`` where the command takes a list)."""
    if exc.param is None:
        return exc.message
    sub = parser._subparsers._group_actions[0].choices.get(getattr(args, "command", None))
    flags = {a.dest: a.option_strings[0] for a in (sub._actions if sub else []) if a.option_strings}
    flag = flags.get(exc.param) or flags.get(exc.param + "s")
    return f"{flag}: {exc.message}" if flag else str(exc)


def main(argv=None) -> int:
    parser, args = build_parser(), None
    try:
        argv = sys.argv[1:] if argv is None else list(argv)
        args = parser.parse_args(argv)
        args.argv = argv
        if not getattr(args, "func", None):
            raise InputError("give a command: " + ", ".join(parser._subparsers._group_actions[0].choices))
        return args.func(args)
    except InputError as exc:
        text = _table_message(exc) if isinstance(exc, TableRefused) else _flag_message(exc, parser, args)
        print(f"footstep-ltl: error: {text}", file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print("footstep-ltl: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
