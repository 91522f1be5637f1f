"""The package's shape: imports go one way through the layers, with no cycle; the footstep
model builder is short functions; library errors name parameters, not flags; the README and
the code cite nothing a user cloning the repository does not have."""
import ast
from graphlib import CycleError, TopologicalSorter
from pathlib import Path
import re

import pytest

import footstep_ltl
from footstep_ltl.bench.harness import suite_dir

pytestmark = pytest.mark.fast  # the inner loop (pytest -m fast)

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = Path(footstep_ltl.__file__).parent

#: layer -> the layers it may import from (itself included)
ALLOWED = {
    "core": {"core"},
    "encodings": {"core", "encodings"},
    "automata": {"core", "encodings", "automata"},
    "solvers": {"core", "solvers"},
    "api": {"core", "encodings", "automata", "solvers", "api"},
    "bench": {"core", "encodings", "automata", "solvers", "api", "bench"},
    "top": {"core", "encodings", "automata", "solvers", "api", "bench", "top"},
}
CORE = {"errors", "registry", "tolerances", "limits", "timelimit", "formula", "patterns", "scenario", "status", "anytime", "inputs"}
API = {"api", "verify", "warmstart", "gcs", "polish", "agreement", "portfolio"}
TOP = {"cli", "dataframes"}


def modules() -> dict[str, Path]:
    """Every module of the installed package, by dotted name (packages by their __init__)."""
    import importlib
    out = {}
    for sub in ("", "encodings", "automata", "solvers", "bench"):
        pkg = importlib.import_module("footstep_ltl" + (f".{sub}" if sub else ""))
        base = Path(pkg.__file__).parent
        for path in sorted(base.rglob("*.py")):
            rel = path.relative_to(base).with_suffix("").parts
            if rel[-1] == "__init__":
                rel = rel[:-1]
            if sub == "" and rel and rel[0] in ("encodings", "automata", "solvers", "bench"):
                continue  # a non-editable install nests them; they are listed under their own name
            name = ".".join(("footstep_ltl",) + ((sub,) if sub else ()) + rel)
            out[name] = path
    return out


def layer(name: str) -> str:
    parts = name.split(".")
    if len(parts) == 1:
        return "top"  # the package's facade
    if parts[1] in ("encodings", "automata", "solvers", "bench"):
        return parts[1]
    if parts[1] in CORE:
        return "core"
    if parts[1] in API:
        return "api"
    assert parts[1] in TOP, f"{name}: give the module a layer in test_layers.py"
    return "top"


def imports(name: str, path: Path, known: set[str]) -> set[str]:
    """The package modules ``name`` imports (``from pkg import mod`` counts as ``pkg.mod``)."""
    is_pkg = path.name == "__init__.py"
    here = name.split(".") if is_pkg else name.split(".")[:-1]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = ".".join(here[:len(here) - node.level + 1]) if node.level else ""
            mod = ".".join(p for p in (base, node.module or "") if p)
            targets = [f"{mod}.{a.name}" if f"{mod}.{a.name}" in known else mod for a in node.names]
        else:
            continue
        out |= {t for t in targets if t in known and t != name}
    return out


def graph() -> dict[str, set[str]]:
    mods = modules()
    return {n: imports(n, p, set(mods)) for n, p in mods.items()}


def test_every_import_goes_down_the_layers():
    bad = [f"{a} ({layer(a)}) imports {b} ({layer(b)})" for a, deps in graph().items() for b in deps
           if layer(b) not in ALLOWED[layer(a)]]
    assert not bad, "\n".join(bad)


def test_no_import_cycle():
    try:
        tuple(TopologicalSorter(graph()).static_order())
    except CycleError as exc:  # pragma: no cover - the failure message
        raise AssertionError(f"import cycle: {' -> '.join(exc.args[1])}") from None


def test_the_graph_sees_the_known_edges():
    g = graph()
    assert "footstep_ltl.api" in g["footstep_ltl.cli"]
    assert "footstep_ltl.encodings.base" in g["footstep_ltl.automata.product"]
    assert "footstep_ltl.encodings.levers.base" in g["footstep_ltl.encodings.levers.theta"]
    assert "footstep_ltl.bench.harness" in g["footstep_ltl.dataframes"]


def test_nothing_below_the_harness_looks_into_it():
    for name, path in modules().items():
        if layer(name) in ("core", "encodings", "automata", "solvers", "api"):
            assert "footstep_ltl.bench" not in path.read_text(), name


def test_library_errors_name_no_flag():
    flag = re.compile(r"--[a-z]")
    for name, path in modules().items():
        if name == "footstep_ltl.cli":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "InputError":
                texts = [c.value for a in node.args for c in ast.walk(a)
                         if isinstance(c, ast.Constant) and isinstance(c.value, str)]
                assert not any(flag.search(t) for t in texts), f"{name}:{node.lineno}: {texts}"


def test_the_footstep_builder_is_short_functions():
    long = []
    mods = modules()
    for name in [n for n in mods if n == "footstep_ltl.encodings.footstep"
                 or n.startswith("footstep_ltl.encodings.levers") or n == "footstep_ltl.scenario"]:
        for node in ast.walk(ast.parse(mods[name].read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                if node.end_lineno - node.lineno + 1 > 60:
                    long.append(f"{name}.{node.name}: {node.end_lineno - node.lineno + 1} lines")
    assert not long, long
    steps = [n for n in ast.walk(ast.parse(mods["footstep_ltl.encodings.footstep"].read_text()))
             if isinstance(n, ast.FunctionDef) and n.name.startswith("add_")]
    assert len(steps) == 8 and all(ast.get_docstring(s) for s in steps)


def test_readme_links_stay_in_the_repository():
    text = (ROOT / "README.md").read_text()
    links = re.findall(r"\]\(([^)\s]+)\)", text)
    assert links, "the README's figures are links"
    for target in links:
        assert "://" not in target and not target.startswith(("/", "..")), target
        assert (ROOT / target.split("#")[0]).exists(), target


def test_docs_links_stay_in_the_repository():
    """Every link of a docs page names a file of the repository, relative to the page (the
    figures through docs/results, a link to the repository's results/)."""
    pages = sorted((ROOT / "docs").rglob("*.md"))
    pages = [p for p in pages if "results" not in p.relative_to(ROOT / "docs").parts]
    assert len(pages) >= 10, pages
    for page in pages:
        for target in re.findall(r"\]\(([^)\s]+)\)", page.read_text()):
            assert "://" not in target and not target.startswith("/"), (page.name, target)
            path = target.split("#")[0]
            if path:
                resolved = (page.parent / path).resolve()
                assert resolved.exists(), (page.name, target)
                assert resolved.is_relative_to(ROOT), (page.name, target)


def test_no_reference_to_notes_or_issues():
    """Nothing cites the project's private notes, its issues or its closing notes."""
    private = re.compile(r"\.\./shared|shared/reference|measurements\.md|spot-notes|paper-scenarios\.md"
                         r"|\bissues? \d|closing note|done-when", re.I)
    files = [ROOT / "README.md", ROOT / "mkdocs.yml"] + sorted((ROOT / "docs").glob("**/*.md"))
    files = [p for p in files if "results" not in p.relative_to(ROOT).parts[1:2]]
    files += list(modules().values()) + sorted((PACKAGE / "scenarios").glob("*.toml"))
    files += sorted(suite_dir().glob("*.toml"))
    hits = [f"{p.name}: {m.group(0)}" for p in files for m in private.finditer(p.read_text())]
    assert not hits, hits


def test_every_tolerance_is_named_in_one_place():
    """A float literal below 1e-3 in the package is a tolerance: it belongs in
    ``footstep_ltl.tolerances``, named and explained, not inline where it cannot be found."""
    from footstep_ltl import tolerances
    inline = []
    for name, path in modules().items():
        if name == "footstep_ltl.tolerances":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Constant) and isinstance(node.value, float) and 0 < abs(node.value) < 1e-3:
                inline.append(f"{name}:{node.lineno}: {node.value!r}")
    assert not inline, "tolerances written inline:\n" + "\n".join(inline)
    named = {k: v for k, v in vars(tolerances).items() if k.isupper()}
    assert named and all(isinstance(v, float) and 0 < v < 1e-3 for v in named.values()), named
    # every named tolerance is documented (a #: comment above it) and used somewhere
    text = Path(tolerances.__file__).read_text()
    sources = "\n".join(p.read_text() for n, p in modules().items() if n != "footstep_ltl.tolerances")
    for k in named:
        assert re.search(rf"#:.*\n(#:.*\n)*{k} = ", text), f"{k} has no #: comment"
        assert re.search(rf"\b{k}\b", sources), f"{k} is named but never used"


def test_no_private_name_is_imported_across_modules():
    """A name with a leading underscore is its module's own: another module that needs it
    needs a public name (a test may still reach in)."""
    bad = []
    for name, path in modules().items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").startswith("footstep_ltl")):
                bad += [f"{name}:{node.lineno}: {a.name} from {'.' * node.level}{node.module or ''}"
                        for a in node.names if a.name.startswith("_") and not a.name.startswith("__")]
    assert not bad, "\n".join(bad)


def test_the_documented_layout_names_every_module():
    """docs/adding-a-variant.md's layout table, folder by folder, against the package's files:
    every module is named in its folder's row, and every module the row names exists (plugin
    folders such as levers/ and generators/ are named as folders, one file per variant)."""
    text = (ROOT / "docs" / "adding-a-variant.md").read_text()
    rows = {m.group(1): m.group(2) for m in re.finditer(r"^\| `([a-z_]+)/` \| `[a-z_.]+` \| (.*) \|$", text, re.M)}
    assert set(rows) == {"footstep_ltl", "encodings", "automata", "solvers", "bench"}, sorted(rows)
    problems = []
    for folder, row in rows.items():
        base = ROOT / folder
        files = {p.name for p in base.glob("*.py") if p.name != "__init__.py"}
        named = set(re.findall(r"`([a-z_]+\.py)`", row))
        problems += [f"{folder}/{f}: not in the layout" for f in sorted(files - named)]
        problems += [f"{folder}/{f}: named in the layout, no such module" for f in sorted(named - files)]
        for sub in (p.name for p in base.iterdir() if p.is_dir() and (p / "__init__.py").exists()):
            if f"`{sub}/`" not in row:
                problems.append(f"{folder}/{sub}/: not in the layout")
    assert not problems, "\n".join(problems)
