"""Cross-checking encodings on random formulas, like Spot's ltlcross for MIP encodings.

Formulas come from Spot's ``randltl`` over the scenario's region propositions, reproducible
from the seed, never passed through Spot's simplifier (its rules are for infinite words and
change LTLf meaning). Every formula is solved by every encoding on the same instance; any
difference of status or objective, or a plan whose trace fails the checkers, is a disagreement.
"""
from __future__ import annotations

from pathlib import Path

import spot

from .. import api
from ..encodings.footstep import DEFAULT_FORMULATION
from ..solvers import DEFAULT_SOLVER, Status
from .harness import execute, _progress
from .runs import Run
from .table import CsvAppender

#: randltl priorities: every LTL operator this project encodes (strong next comes from !X)
PRIORITIES = {"ap": 3, "false": 1, "true": 1, "not": 1, "F": 1, "G": 1, "X": 1, "equiv": 1,
              "implies": 1, "xor": 1, "R": 1, "U": 1, "W": 1, "M": 1, "and": 1, "or": 1}


#: randltl's own atoms, made here once and in order and never freed: Spot keeps a formula's
#: identity only while it is alive, and randltl draws atoms in the order of their identities,
#: so atoms named after the regions would make the draw depend on what the process parsed
#: before (a region atom freed and made again moves behind the others). These do not.
_ATOMS: list = []


def _atoms(n: int) -> list:
    while len(_ATOMS) < n:
        _ATOMS.append(spot.formula.ap(f"__randltl{len(_ATOMS)}"))
    return _ATOMS[:n]


def random_formulas(props, k: int, seed: int, size=(5, 15)) -> list[str]:
    """k formulas of randltl over ``props``, the same for a seed whatever ran before."""
    # Spot's priority parser writes into the string it is given (it tokenises the buffer in
    # place), so a shared constant string is corrupted after its first use: build a new one.
    priorities = ",".join(f"{op}={w}" for op, w in PRIORITIES.items())
    props = list(props)
    atoms = _atoms(len(props))
    names = spot.relabeling_map()
    for a, p in zip(atoms, props):
        names[a] = spot.formula.ap(p)
    gen = spot.randltl([str(a) for a in atoms], k, seed=seed, tree_size=tuple(size), simplify=0,
                       ltl_priorities=priorities)
    return [str(spot.relabel_apply(f, names)) for f in gen]


def cross(scenario, k: int, seed: int, size=(5, 15), encodings=None, formulation=DEFAULT_FORMULATION,
          solver=DEFAULT_SOLVER, time_limit=None, out=None, quiet=False, formulas=None,
          semantics="ltlf") -> dict:
    """Run the cross-check with ``encodings`` (default: every registered one); returns
    {'rows', 'disagreements', 'counts', 'formulas'}; rows appended to ``out``."""
    encodings = list(api.ENCODINGS) if encodings is None else list(encodings)
    if formulas is None:  # with contact ordering the feet are propositions too
        props = scenario.propositions if scenario.contact_ordering else scenario.region_names
        formulas = random_formulas(props, k, seed, size)
    if out and Path(out).exists() and str(out) != "/dev/null":
        Path(out).unlink()  # a cross-check run is one table: start it afresh (rows still land one by one)
    table = CsvAppender(out) if out else None
    rows, disagreements = [], []
    counts = {"satisfiable": 0, "unsatisfiable": 0, "time_limit": 0, "disagree": 0}
    bar = _progress(len(formulas), quiet)
    try:
        for i, text in enumerate(formulas):
            sc = scenario.with_(formula=text)
            bar.set_description_str(f"formula {i + 1}: {text[:40]}")
            group = [execute(Run(suite="cross", case=f"{scenario.name}#{i}", encoding=e,
                                 formulation=formulation, repeat=0, solver=solver,
                                 scenario_data=sc.to_dict(), time_limit=time_limit, seed=seed,
                                 semantics=semantics))
                     for e in encodings]
            ok, problems = api.agree(group)
            for r in group:
                r.update(formula=text, agree=ok, problems=problems, formula_index=i)
                if table:
                    table.append(r)
            rows += group
            statuses = {api.status_of(r) for r in group}
            if not ok:
                counts["disagree"] += 1
                disagreements.append({"formula": text, "problems": problems, "rows": group})
            elif Status.TIME_LIMIT in statuses:
                counts["time_limit"] += 1
            elif statuses == {Status.OPTIMAL}:
                counts["satisfiable"] += 1
            elif statuses == {Status.INFEASIBLE}:
                counts["unsatisfiable"] += 1
            bar.update(1)
    finally:
        bar.close()
    return {"rows": rows, "disagreements": disagreements, "counts": counts, "formulas": formulas}
