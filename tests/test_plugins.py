"""A variant is one file: an encoding, a backend, a lever and a suite generator dropped into
a copy of the installed package are picked up by every command and by the registry-driven
tests (operators, agreement, model fingerprints), with no other file changed."""
import importlib
import json
import os
from pathlib import Path
import shutil
import subprocess
import sys
import textwrap

import footstep_ltl
from footstep_ltl import api
from footstep_ltl.encodings.footstep import STEPS, parse_formulation
from footstep_ltl.encodings.levers import LEVERS
from footstep_ltl.registry import Registry
from footstep_ltl.solvers import Status

QUAD = Path(__file__).parent / "data" / "quad.toml"
TESTS = Path(__file__).parent
#: the harness's commands run on the fixed-heading map; the new lever (on the sin rows) on QUAD
QUAD_FIXED = Path(__file__).parent / "data" / "quad-fixed.toml"

PLUGINS = {
    "encodings/direct_tighter.py": '''
        from .base import ENCODINGS
        from .direct_tight import DirectTightEncoding


        @ENCODINGS.register
        class DirectTighter(DirectTightEncoding):
            name = "direct-tighter"
    ''',
    "solvers/scip_echo.py": '''
        from .base import SOLVERS
        from .scip import ScipBackend


        @SOLVERS.register
        class ScipEcho(ScipBackend):
            """SCIP, saying which settings it got (it accepts the suites' SCIP dialect)."""
            name = "scip-echo"
            usage = "scip-echo"

            def solve(self, model, time_limit=None, relax=False, settings=None, initial=None, seed=None):
                res = super().solve(model, time_limit, relax, settings, initial, seed)
                res.message = "settings " + ",".join(sorted(settings or {}))
                return res
    ''',
    "encodings/levers/again.py": '''
        from ..model import sum_exprs
        from .base import LEVERS, Lever


        @LEVERS.register
        class Again(Lever):
            name = "again"
            description = "the one-hot sin rows once more, as <= 1"
            needs_heading = True  # it reads S: nothing to do under a fixed heading

            def add_rows(self, fm):
                for k in range(fm.N):
                    fm.model.le(sum_exprs(fm.S[k]), 1.0, f"again[{k}]")
    ''',
    "bench/generators/stones_again.py": '''
        from .base import GENERATORS
        from .stones import Stones


        @GENERATORS.register
        class StonesAgain(Stones):
            name = "stones-again"
    ''',
}

SUITE = f'''
name = "plug"
solvers = ["scip-echo"]
time_limit = 60.0
settings = {{ "limits/gap" = 1e-6 }}

[[cases]]
name = "quad"
scenario = "{QUAD_FIXED}"
formula = "F R4"
horizon = 5

[[cases]]
generator = "stones-again"
encodings = ["direct-tighter"]
regions = [3]
horizons = [5]
size = 1
'''

DRIVER = f'''
import contextlib, io, json, sys
import footstep_ltl
from footstep_ltl.cli import main
from footstep_ltl.encodings.footstep import build
from footstep_ltl import load

def run(*argv):
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        try:
            code = main(list(argv))
        except SystemExit as exc:  # --help
            code = exc.code
    return {{"code": code, "out": out.getvalue()}}

sc = load("{QUAD}").with_(horizon=5)
res = {{
    "package": footstep_ltl.__file__,
    "compare": run("compare", "{QUAD_FIXED}", "--horizon", "5", "--formula", "F R4", "--json"),
    "solve": run("solve", "{QUAD}", "--horizon", "5", "--encoding", "direct-tighter",
                 "--formulation", "tight+again", "--solver", "scip-echo", "--json"),
    "help": run("solve", "--help"),
    "bench": run("bench", "plug.toml", "--out", "plug.csv", "--quiet"),
    "cross": run("cross", "{QUAD_FIXED}", "--random", "1", "--formula-seed", "3", "--horizon", "5", "--size", "3:5",
                 "--out", "cross.csv", "--quiet"),
    "figures": run("figures", "plug.csv", "--out", "fig"),
    "rows": [build(sc, f).model.constraints for f in ("tight", "tight+again")],
}}

# the registry-driven test modules, imported against this package: their encoding lists hold the
# new encoding, and the operator test runs it (it raises where any encoding disagrees)
import importlib.util
def module(path):
    spec = importlib.util.spec_from_file_location("probe_" + path.rsplit("/", 1)[1][:-3], path)
    m = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(m)
    return m
tests = {{name: module("{TESTS}/" + name + ".py")
         for name in ("test_encodings", "test_agreement", "test_model_fingerprints")}}
res["lists"] = {{"operators": list(tests["test_encodings"].ALL), "agreement": list(tests["test_agreement"].ALL),
                "fingerprints": list(tests["test_model_fingerprints"].ENCODINGS)}}
rows = tests["test_encodings"]._agree(load("{QUAD}").with_(heading="fixed"), "R1 U R2")
tests["test_encodings"].test_encodings_agree_on_every_operator(load("{QUAD}"), "fixed", "GF R2")
res["operator_rows"] = [r["encoding"] for r in rows]
json.dump(res, open("result.json", "w"))
'''


def _copy_package(dest: Path) -> Path:
    """The installed package assembled under ``dest`` (its subpackages may live elsewhere)."""
    skip = shutil.ignore_patterns("__pycache__")
    root = dest / "footstep_ltl"
    shutil.copytree(Path(footstep_ltl.__file__).parent, root, ignore=skip)
    for sub in ("encodings", "automata", "solvers", "bench"):
        src = Path(importlib.import_module(f"footstep_ltl.{sub}").__file__).parent
        if not (root / sub).exists():
            shutil.copytree(src, root / sub, ignore=skip)
    return root


def test_one_new_file_per_variant_reaches_every_command(tmp_path):
    site = tmp_path / "site"
    root = _copy_package(site)
    for rel, text in PLUGINS.items():
        (root / rel).write_text(textwrap.dedent(text))
    (tmp_path / "plug.toml").write_text(SUITE)
    (tmp_path / "driver.py").write_text(DRIVER)
    env = dict(os.environ, PYTHONPATH=str(site))
    proc = subprocess.run([sys.executable, "driver.py"], cwd=tmp_path, env=env, capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    res = json.loads((tmp_path / "result.json").read_text())
    assert res["package"].startswith(str(site))

    # compare: the new encoding is one of the defaults, and agrees
    cmp = json.loads(res["compare"]["out"])
    assert res["compare"]["code"] == 0 and cmp["agree"]
    defaults = list(api.default_encodings())
    defaults.insert(defaults.index("direct-tight") + 1, "direct-tighter")  # its file sorts there
    main_rows = [r["encoding"] for r in cmp["rows"] if r["formulation"] == cmp["rows"][0]["formulation"]]
    assert main_rows == defaults
    # then a direct row per lever the formulation lacks (the new lever among them), the reference last
    levers = [r["formulation"].rsplit("+", 1)[1] for r in cmp["rows"][len(defaults):-1]]
    assert "again" in levers and cmp["rows"][-1]["formulation"] == "paper"
    # solve: the new encoding, lever and backend together; the lever's rows are in the model
    row = json.loads(res["solve"]["out"])
    assert res["solve"]["code"] == 0 and row["status"] == "optimal" and row["trace_ok"]
    assert row["formulation"] == "tight+again" and row["solver"] == "scip-echo"
    assert res["rows"][1] == res["rows"][0] + 5
    assert "again" in res["help"]["out"] and "scip-echo" in res["help"]["out"]
    # bench: default encodings include the new one, the suite's settings reach the new backend,
    # and the new generator makes its case
    from footstep_ltl.bench.table import read
    assert res["bench"]["code"] == 0, res["bench"]
    df = read(tmp_path / "plug.csv")
    quad = df[df["case"] == "quad"]
    assert list(quad["encoding"]) == defaults
    assert set(df["solver"]) == {"scip-echo"} and set(df["message"]) == {"settings limits/gap"}
    assert list(df[df["case"] != "quad"]["case"]) == ["eventually-sequence-1-stones3-N5"]
    # cross: every default encoding, the new one included
    cross = read(tmp_path / "cross.csv")
    assert res["cross"]["code"] == 0 and "direct-tighter" in set(cross["encoding"]) and len(cross) == len(defaults) + 1  # + the reference row
    # the operator, agreement and fingerprint tests read the registry: the new encoding is in
    # their lists, and the operator test ran it (and it agreed)
    assert all("direct-tighter" in names for names in res["lists"].values()), res["lists"]
    assert res["operator_rows"] == res["lists"]["operators"] and "direct-tighter" in res["operator_rows"]
    # figures: drawn from the table, with the new encoding in the summary
    assert res["figures"]["code"] == 0
    assert "| quad | direct-tighter |" in (tmp_path / "fig" / "summary.md").read_text()


def test_registries_refuse_a_second_class_under_one_name():
    reg = Registry("thing")

    class A:
        name = "a"

    class B:
        name = "a"

    reg.register(A)
    reg.register(A)  # the same class again (a module imported twice) is fine
    try:
        reg.register(B)
    except TypeError as exc:
        assert "two things named 'a'" in str(exc)
    else:  # pragma: no cover
        raise AssertionError("a second class under one name was accepted")


def test_every_lever_is_described_and_placed_at_a_step():
    assert list(LEVERS) == ["adj", "hull", "log", "mc", "prune", "sector", "theta"]
    for name, cls in LEVERS.items():
        assert cls.name == name and cls.description and "\n" not in cls.description
        assert cls.rows_after in STEPS
        assert parse_formulation(f"tight+{name}") == ("tight", frozenset({name}))


def test_status_is_typed_and_writes_its_value():
    assert Status("optimal") is Status.OPTIMAL and Status.OPTIMAL == "optimal"
    assert json.dumps({"s": Status.TIME_LIMIT}) == '{"s": "time_limit"}' and f"{Status.ERROR}" == "error"
    assert [s.value for s in Status if s.proven] == ["optimal", "infeasible"]
    assert [s.value for s in Status if s.limited] == ["time_limit", "gap_limit", "licence_limit", "size_limit"]
    assert [s.value for s in Status if s.has_plan] == ["optimal", "gap_limit"]
    assert [s.value for s in Status if not s.answered] == ["licence_limit", "size_limit", "infra_error"]


def test_levers_run_in_the_order_their_classes_state():
    """``Lever.order`` (distinct per lever) decides the order of ``fm.levers`` and so of every
    hook: not the files' names (the registry's order) nor the formulation's spelling."""
    from footstep_ltl.encodings.footstep import build
    orders = [cls.order for cls in LEVERS.values()]
    assert len(set(orders)) == len(orders), {n: c.order for n, c in LEVERS.items()}
    sc = footstep_ltl.load("paper-until")
    stated = [n for n, _ in sorted(LEVERS.items(), key=lambda kv: kv[1].order)]
    assert stated[:2] == ["theta", "prune"] and stated != sorted(stated)  # not the file names' order
    for spelling in (stated, stated[::-1], sorted(stated)):
        fm = build(sc, "+".join(["tight"] + spelling))
        assert [lv.name for lv in fm.levers] == stated


def test_the_encodings_registry_holds_every_encoding_whatever_was_imported_first():
    """The encodings live in two packages; the registry imports both when it is first read,
    so a program that imports only the encodings package (or only its base module) sees the
    automaton encodings and auto too, in the same order as the CLI (fresh interpreters: this
    process has imported everything already)."""
    import subprocess
    import sys
    probes = ["from footstep_ltl.encodings import ENCODINGS as E",
              "from footstep_ltl.encodings.base import ENCODINGS as E",
              "import footstep_ltl.automata; from footstep_ltl.encodings import ENCODINGS as E",
              "from footstep_ltl.api import ENCODINGS as E"]
    seen = [subprocess.run([sys.executable, "-c", f"{p}; print(','.join(E))"], capture_output=True, text=True,
                           check=True).stdout.strip() for p in probes]
    assert len(set(seen)) == 1, seen
    assert {"direct", "product", "product-relaxed", "product-gcs", "auto"} <= set(seen[0].split(","))
