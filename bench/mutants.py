"""Mutation check: the power of a cross-check, measured. Each planted bug (a *mutant*) is
applied to a copy of the installed package, and a cross-check suite's first formulas are run
by that copy until the first disagreement: a mutant is *caught* when the cross-check
disagrees, *missed* when every formula agrees. The unmutated copy (``none``) must agree on
every formula, or the check itself is broken.

The bugs are faults an encoding or a lever could really have: an OR of ``direct-tight``
without its upper row (z <= sum x), weak X read as false at the last position in the direct
encodings, the product's final acceptance ignored, ``prune`` twice too aggressive, and
``theta``'s heading range ten times too narrow. These last two change the shared footstep
model, so only a comparison with an independent formulation (the reference row) can see them.
Two more are faults of ``product-gcs``: its automaton's acceptance ignored, and its
automaton moved on the wrong footstep's letter.
"""
from __future__ import annotations

from dataclasses import dataclass
import json
import os
from pathlib import Path
import shutil
import subprocess
import sys
import tempfile

from ..errors import InputError


@dataclass(frozen=True)
class Mutant:
    name: str
    description: str
    #: (file under the installed package, text, replacement): each text must occur exactly once
    edits: tuple


MUTANTS = {m.name: m for m in (
    Mutant("none", "the package as it is (the control: every formula must agree)", ()),
    Mutant("or-no-upper", "direct-tight's OR without its upper row z <= sum x",
           (("encodings/direct_tight.py", '        self.m.le(z, sum_exprs(xs), f"{name}.le")\n', ""),)),
    Mutant("weak-x-false", "weak X read as false past the last position (direct encodings)",
           (("encodings/base.py", 'e = Expr.constant(1.0 if kind == "X" else 0.0)', "e = Expr.constant(0.0)"),)),
    Mutant("product-no-final", "the product encodings ignore the automaton's final acceptance",
           (("automata/product.py", "any(aut.final_ok(q, a) for a in aut.letters)", "True"),
            ("automata/product.py", "(k + 1 < N - 1 or aut.final_ok(t, a))", "True"),
            ("automata/product.py", "(k < N - 1 or aut.final_ok(t, a))", "True"))),
    Mutant("prune-half", "prune with half the longest stride (regions in reach pruned)",
           (("encodings/levers/prune.py", "> (k - 1) * self.stride + ROUNDING_EPS", "> (k - 1) * self.stride / 2 + ROUNDING_EPS"),)),
    Mutant("lnf-leaky-split", "lnf's OR lets flow vanish: sum_b f_b <= f_OR instead of =",
           (("encodings/lnf.py", "self.m.eq(sum_exprs(branches), flow,", "self.m.le(sum_exprs(branches), flow,"),)),
    Mutant("lnf-lt-link-flipped", "lnf-lt links a negated node's flow to its indicator, not to 1 - it",
           (("encodings/lnf.py", "self.m.le(flow, ind if pos else 1 - ind,", "self.m.le(flow, ind,"),)),
    Mutant("hull-first-copy", "hull ties x_k to the first region's copy only (the others' copies dropped)",
           (("encodings/levers/hull.py", 'm.eq(fm.x[k], sum_exprs(us), f"hull_x[{k}]")',
             'm.eq(fm.x[k], sum_exprs(us[:1]), f"hull_x[{k}]")'),)),
    Mutant("log-no-off-rows", "log without the rows of each bit's 0 side (codes no longer exclusive)",
           (("encodings/levers/log.py", "1 - w,\n", "1.0 + 0 * w,\n"),)),
    Mutant("gcs-no-final", "product-gcs ignores the automaton's acceptance (every state may end the path)",
           (("automata/product_gcs.py", "if t not in Z[k] or (k == N - 1 and not aut.final_ok(t, a)):",
             "if False:"),)),
    Mutant("gcs-letter-shift", "product-gcs moves the automaton on the tail's letter, not the head's (off by one position)",
           (("automata/product_gcs.py", "for s in aut.succ(t, b):", "for s in aut.succ(t, a):"),)),
    Mutant("theta-tenth", "theta's upper range cut to a tenth of what the turning rows allow",
           (("encodings/levers/theta.py", "min(hi, t1 + (k - 1) * sc.max_turn)", "min(hi, t1 + (k - 1) * sc.max_turn / 10)"),)),
)}

#: the installed package's parts (module -> folder in the copy)
PARTS = {"footstep_ltl": "", "footstep_ltl.encodings": "encodings", "footstep_ltl.automata": "automata",
         "footstep_ltl.solvers": "solvers", "footstep_ltl.bench": "bench"}


def check_mutants(names) -> list[str]:
    names = list(names)
    bad = [n for n in names if n not in MUTANTS]
    if bad:
        raise InputError(f"unknown mutant(s) {', '.join(bad)} (known: {', '.join(MUTANTS)})", "mutants")
    return names


def make_copy(mutant: Mutant, dest: Path) -> Path:
    """The installed package copied to ``dest/footstep_ltl`` (its import layout) with the
    mutant's edits applied; returns ``dest``. An edit whose text does not occur exactly once
    is an error (the mutant no longer fits the code)."""
    import importlib
    root = dest / "footstep_ltl"
    for mod, sub in PARTS.items():
        src = Path(importlib.import_module(mod).__file__).parent
        target = root / sub if sub else root
        shutil.copytree(src, target, dirs_exist_ok=True, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    for rel, old, new in mutant.edits:
        f = root / rel
        text = f.read_text()
        if text.count(old) != 1:
            raise RuntimeError(f"mutant {mutant.name}: {rel} holds {text.count(old)} copies of {old.strip()!r}")
        f.write_text(text.replace(old, new))
    return dest


def run_mutant(name: str, suite: str, formulas: int, time_limit: float | None = None) -> dict:
    """Run the first ``formulas`` formulas of the cross-check ``suite`` (in its entries'
    order) with the mutant ``name`` applied to a copy of the package, in a fresh Python
    process, stopping at the first disagreement. Returns {'mutant', 'caught', 'formulas_run',
    'first_disagreement', 'problems', 'verdicts', 'seconds', 'imported_from'}."""
    mutant = MUTANTS[name]
    with tempfile.TemporaryDirectory(prefix=f"mutant-{name}-") as tmp:
        make_copy(mutant, Path(tmp))
        env = {**os.environ, "PYTHONPATH": tmp + os.pathsep + os.environ.get("PYTHONPATH", "")}
        code = ("import json, sys; from footstep_ltl.bench.mutants import _check; "
                f"print(json.dumps(_check({suite!r}, {int(formulas)}, {time_limit!r})))")
        proc = subprocess.run([sys.executable, "-c", code], env=env, cwd=tmp, capture_output=True, text=True)
        if proc.returncode != 0:
            tail = (proc.stderr.strip().splitlines() or ["no output"])[-1]
            raise RuntimeError(f"mutant {name}: the copy failed ({tail})")
        out = json.loads(proc.stdout.strip().splitlines()[-1])
        if not out["imported_from"].startswith(tmp):
            raise RuntimeError(f"mutant {name}: the process imported {out['imported_from']}, not the copy")
    return {"mutant": name, "description": mutant.description, **out}


def _check(suite: str, formulas: int, time_limit) -> dict:
    """In the mutant's process: the suite's formulas in order until the first disagreement."""
    import time
    from .suites import load_suite
    from .cross import CrossCheck, cross, entry_formulas
    t0 = time.perf_counter()
    s = load_suite(suite)
    if s.kind != "cross":
        raise InputError(f"{suite}: not a cross-check suite")
    run, verdicts = 0, {}
    first, problems = None, []
    for c in s.cross:
        sc = c["scenario_obj"]
        fs = entry_formulas(c)
        lo, hi = c.get("part", (0, len(fs)))
        for i in range(lo, min(hi, len(fs))):
            if run >= formulas:
                break
            res = cross(sc, check=CrossCheck.of_entry(c, fs, "cross", time_limit, part=(i, i + 1)),
                        quiet=True)
            run += 1
            cnt = res["counts"]
            key = "disagree" if cnt["disagree"] else ("cannot_judge" if cnt["cannot_judge"] else "agree")
            verdicts[key] = verdicts.get(key, 0) + 1
            if cnt["disagree"]:
                first = f"{c['name']}#{i}: {fs[i]}"
                problems = res["disagreements"][0]["problems"]
                break
        if first or run >= formulas:
            break
    return {"caught": first is not None, "formulas_run": run, "first_disagreement": first,
            "problems": problems[:3], "verdicts": verdicts, "seconds": time.perf_counter() - t0,
            "imported_from": str(Path(__file__).resolve().parent)}
