"""Every class of bad input: one line on stderr naming the file or flag, exit code 2, no
traceback, no hang, and nothing written or deleted."""
import os
from pathlib import Path
import re
import time
from unittest import mock

import pytest

from footstep_ltl.cli import main

pytestmark = pytest.mark.fast  # the inner loop (pytest -m fast)

DATA = Path(__file__).parent / "data"
QUAD = str(DATA / "quad.toml")
GOOD = (DATA / "quad.toml").read_text()


def _no_solve(*args, **kwargs):
    raise AssertionError("a refused command started a solve")


def refused(capsys, tmp_path, *argv, names=None, within=None):
    """Run the command in tmp_path; it must exit 2 with one line naming ``names`` (a file or a
    flag), before any solve (the solver backends' entry point raises if it is called: that,
    not a clock, says the refusal came first), and leave tmp_path as it was. ``within`` is
    kept for the callers and unused."""
    before = {p: p.lstat().st_mtime_ns for p in tmp_path.rglob("*")}
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        with mock.patch("footstep_ltl.solvers.solve", _no_solve):
            code = main([str(a) for a in argv])
    finally:
        os.chdir(cwd)
    out = capsys.readouterr()
    lines = out.err.strip().splitlines()
    assert code == 2, (code, out.out, out.err)
    assert len(lines) == 1 and lines[0].startswith("footstep-ltl: error: "), out.err
    assert "Traceback" not in out.err
    if names is not None:
        assert str(names) in lines[0], (names, lines[0])
    after = {p: p.lstat().st_mtime_ns for p in tmp_path.rglob("*")}
    assert after == before, "a refused command wrote or deleted files"
    return lines[0]


def scenario(tmp_path, text, name="bad.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def with_region_name(name):
    return GOOD.replace('name = "R4"', f'name = "{name}"').replace('formula = "F R4"', 'formula = "F R1"')


# ---- region names that Spot does not read as one atom ----------------------------------
@pytest.mark.parametrize("name", ["X", "U", "F", "G", "R", "W", "xor", "TRUE", "True", "FALSE",
                                  "FR4", "XR1", "__alive", "Rä", "R 4", "left"])
def test_region_names_spot_reads_otherwise_are_refused(capsys, tmp_path, name):
    p = scenario(tmp_path, with_region_name(name))
    line = refused(capsys, tmp_path, "solve", p, names=p)
    assert "regions[3]" in line


# ---- formulas Spot accepts leniently -----------------------------------------------------
@pytest.mark.parametrize("formula, why", [
    ("F R4 R1", "as written"), ("H R1", "as written"), ("G !FR4 & F R4", "as written"),
    ("F[3:1] R4", "empty range"), ("{R1}!", "SERE"), ("F[0:100000] R4", "beyond"),
    ("", "empty"), ("F (R4", "cannot parse"),
])
def test_lenient_formulas_are_refused(capsys, tmp_path, formula, why):
    line = refused(capsys, tmp_path, "solve", QUAD, "--formula", formula, names="--formula")
    assert why in line


def test_spots_own_printing_is_not_needed():
    """Formulas the tool makes are printed with operators apart from names, and mean what
    Spot meant: F(R4) is written F R4, never FR4."""
    import spot
    from footstep_ltl import formula as fl
    from footstep_ltl.bench.cross import random_formulas
    for text in random_formulas(["R1", "R2", "R3", "R4"], 200, 3):
        assert fl.parse(text, ["R1", "R2", "R3", "R4"]) == spot.formula(text)
    f = spot.formula("G F R4 & X[!] !R1 & (R2 M R3)")
    assert fl.parse(fl.to_text(f), ["R1", "R2", "R3", "R4"]) == f


# ---- numbers -------------------------------------------------------------------------------
@pytest.mark.parametrize("old, new", [
    ("left = [0.8, 0.7, 0.0]", "left = [0.8, 0.7, 3.5]"),
    ("left = [0.8, 0.7, 0.0]", "left = [0.8, 0.7, 100]"),
    ("goal = [1.35, 0.3, 0.0]", "goal = [1e200, 0.3, 0.0]"),
    ("goal = [1.35, 0.3, 0.0]", "goal = [1e308, 0.3, 0.0]"),
    ("goal = [1.35, 0.3, 0.0]", "goal = [1" + "0" * 400 + ", 0.3, 0.0]"),
    ("box = [0.0, 1.0, 0.0, 1.0]", "box = [0.0, 1e300, 0.0, 1.0]"),
    ('formula = "F R4"', 'formula = "F R4"\n[cost]\ngoal_weight = [1e300, 300.0, 300.0]'),
    ('formula = "F R4"', 'formula = "F R4"\ncontact_ordering = 1'),
    ('formula = "F R4"', 'formula = "F R4"\ncontact_ordering = 0.0'),
    ("horizon = 6", "horizon = 1000000000"),
    ("horizon = 6", "horizon = 4.5"),
])
def test_numbers_out_of_range_are_refused(capsys, tmp_path, old, new):
    p = scenario(tmp_path, GOOD.replace(old, new))
    refused(capsys, tmp_path, "solve", p, names=p)


@pytest.mark.parametrize("argv, flag", [
    (["solve", QUAD, "--goal", "1e300,0,0"], "--goal"),
    (["solve", QUAD, "--time-limit", "1e300"], "--time-limit"),
    (["solve", QUAD, "--horizon", "1e20"], "--horizon"),
    (["solve", QUAD, "--horizon", "1000000000"], "--horizon"),
    (["cross", QUAD, "--random", "3", "--formula-seed", str(10 ** 30)], "--formula-seed"),
    (["cross", QUAD, "--random", "1000000000", "--formula-seed", "1"], "--random"),
    (["cross", QUAD, "--patterns", "nope"], "--patterns"),
    (["cross", QUAD, "--random", "3"], "--formula-seed"),
    (["cross", QUAD, "--random", "3", "--formula-seed", "1", "--patterns", "dac"], "--patterns"),
    (["reach", QUAD, "--region", "R4", "--within", "1000000"], "--within"),
    (["bench", "random", "--jobs", "0"], "--jobs"),
])
def test_flags_out_of_range_are_refused(capsys, tmp_path, argv, flag):
    refused(capsys, tmp_path, *argv, names=flag)


# ---- sizes that would hang or exhaust memory -----------------------------------------------
def test_deep_and_large_formulas_are_refused(capsys, tmp_path):
    refused(capsys, tmp_path, "solve", QUAD, "--formula", "X " * 5000 + "R1", names="--formula")  # too long
    assert "deep" in refused(capsys, tmp_path, "solve", QUAD, "--formula", "X " * 300 + "R1", names="--formula")
    wide = " | ".join(f"X[{i % 150}] (R{1 + i % 4} & X[{i // 150}] R{1 + (i // 4) % 4})" for i in range(2000))
    refused(capsys, tmp_path, "solve", QUAD, "--formula", wide[:9000], names="--formula")


def test_fifo_and_devices_are_refused_without_blocking(capsys, tmp_path):
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    refused(capsys, tmp_path, "solve", fifo, names=fifo)
    refused(capsys, tmp_path, "solve", "/dev/zero", names="/dev/zero")
    refused(capsys, tmp_path, "bench", "/dev/zero", names="/dev/zero")


# ---- polygons ------------------------------------------------------------------------------
@pytest.mark.parametrize("vertices, why", [
    ("[[0.0, 0.0], [2.0, 1.0], [-1.0, 1.0], [1.0, 0.0], [0.5, 2.0]]", "not simple"),  # pentagram
    ("[[1.05, 0.65], [1.6, 0.65], [1.6, 1.4], [1.05, 1.4]] + [[1.05, 0.65], [1.6, 0.65], [1.6, 1.4], [1.05, 1.4]]",
     "not simple"),
])
def test_self_crossing_polygons_are_refused(capsys, tmp_path, vertices, why):
    if "+" in vertices:  # the square wound twice
        a, b = vertices.split(" + ")
        vertices = a[:-1] + ", " + b[1:]
    p = scenario(tmp_path, GOOD.replace("vertices = [[1.05, 0.65], [1.6, 0.65], [1.6, 1.4], [1.05, 1.4]]",
                                        f"vertices = {vertices}"))
    assert why in refused(capsys, tmp_path, "solve", p, names=p)


# ---- paths ---------------------------------------------------------------------------------
def test_bad_scenario_paths_are_refused(capsys, tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    refused(capsys, tmp_path, "solve", f / "x.toml", names=f / "x.toml")
    loop = tmp_path / "loop.toml"
    os.symlink(loop, loop)
    refused(capsys, tmp_path, "solve", loop, names=loop)
    long = tmp_path / ("a" * 300 + ".toml")
    refused(capsys, tmp_path, "solve", long, names="aaaa")
    refused(capsys, tmp_path, "solve", tmp_path, names=tmp_path)


@pytest.mark.parametrize("plot", ["missing/plan.png", "plan.jpeg", ".", "plan"])
def test_bad_plot_paths_are_refused_before_solving(capsys, tmp_path, plot):
    refused(capsys, tmp_path, "solve", QUAD, "--plot", plot, names="--plot")
    refused(capsys, tmp_path, "reach", QUAD, "--region", "R4", "--within", "5", "--plot", plot, names="--plot")


@pytest.mark.parametrize("out", [".", "afile/t.csv", "afile/sub/t.csv", "t.txt"])
def test_bad_out_paths_are_refused(capsys, tmp_path, out):
    (tmp_path / "afile").write_text("x")
    refused(capsys, tmp_path, "cross", QUAD, "--random", "1", "--formula-seed", "1", "--out", out, names="--out")
    refused(capsys, tmp_path, "bench", "random", "--out", out, names="--out")


def test_a_scenario_name_cannot_escape_the_results_folder(capsys, tmp_path):
    p = scenario(tmp_path, GOOD.replace('name = "quad"', 'name = "x/../../../escape"'))
    refused(capsys, tmp_path, "cross", p, "--random", "1", "--formula-seed", "1", names=p)


# ---- data loss -----------------------------------------------------------------------------
def test_a_failing_cross_keeps_the_existing_table(capsys, tmp_path):
    table = tmp_path / "existing.csv"
    table.write_text("suite,case\nx,y\n")
    refused(capsys, tmp_path, "cross", QUAD, "--random", "1", "--formula-seed", "1", "--formulation", "bogus",
            "--out", table, names="--formulation")
    refused(capsys, tmp_path, "cross", QUAD, "--random", "1", "--formula-seed", "1", "--encodings", "nope",
            "--out", table, names="--encodings")
    assert table.read_text() == "suite,case\nx,y\n"


# ---- suites --------------------------------------------------------------------------------
SUITE = f'''name = "s"
time_limit = 60.0

[[cases]]
scenario = "{QUAD}"
horizon = 5
'''


@pytest.mark.parametrize("old, new, key", [
    ("[[cases]]", "cases = 5\n[[cross]]", "cases"),
    ('time_limit = 60.0', 'time_limit = 60.0\nrepeat = "x"', "repeat"),
    ('time_limit = 60.0', 'time_limit = 60.0\nrepeat = 1.7', "repeat"),
    ('time_limit = 60.0', 'time_limit = nan', "time_limit"),
    ('time_limit = 60.0', 'time_limit = 60.0\nsettings = "abc"', "settings"),
    ('time_limit = 60.0', 'time_limit = 60.0\nsettings = { "bogus/param" = 1 }', "bogus/param"),
    ('time_limit = 60.0', 'time_limit = 60.0\nsettings = { "limits/gap" = "abc" }', "limits/gap"),
    ("horizon = 5", "horizon = 4.5", "horizon"),
    ("horizon = 5", "horizons = [5, 1000000]", "horizons"),
    ("horizon = 5", "goal = [1, 2]", "goal"),
    ("horizon = 5", 'encodings = ["nope"]', "nope"),
    (f'scenario = "{QUAD}"', 'generator = "stones"\nregions = [1]', "between 2 and 100"),
    (f'scenario = "{QUAD}"', 'generator = "stones"\nregions = ["a"]', "regions"),
    ("[[cases]]", '[cross]\nscenario = "paper-until"\nrandom = "many"\n[[cases]]', "random"),
    ("[[cases]]", '[cross]\nscenario = "paper-until"\nsemantics = "weird"\n[[cases]]', "semantics"),
    ("[[cases]]", '[cross]\nscenario = "paper-until"\nrandom = 3\npatterns = "dac"\n[[cases]]', "patterns"),
    ("[[cases]]", '[cross]\nscenario = "paper-until"\nsettings = { "bogus/x" = 1 }\n[[cases]]', "bogus/x"),
])
def test_bad_suites_are_refused_naming_the_file(capsys, tmp_path, old, new, key):
    p = tmp_path / "suite.toml"
    p.write_text(SUITE.replace(old, new))
    line = refused(capsys, tmp_path, "bench", p, names=p)
    assert key in line and "--" not in line.replace(str(p), "")  # blames the file, not a flag


def test_a_bad_cluster_address_is_refused(capsys, tmp_path, monkeypatch):
    from footstep_ltl.bench import executor
    monkeypatch.setattr(executor, "CLUSTER_TIMEOUT", 2)  # the same refusal, sooner than the 10 s default
    p = tmp_path / "suite.toml"
    p.write_text(SUITE)
    refused(capsys, tmp_path, "bench", p, "--cluster", "not an address", "--out", "t.csv", names="--cluster")
    refused(capsys, tmp_path, "bench", p, "--cluster", "tcp://127.0.0.1:9", "--out", "t.csv",
            names="--cluster", within=20)


def test_resume_refuses_a_foreign_table(capsys, tmp_path):
    p = tmp_path / "suite.toml"
    p.write_text(SUITE)
    garbage = tmp_path / "garbage.csv"
    garbage.write_bytes(b"\x00\x01garbage\nnot,a,table")
    refused(capsys, tmp_path, "bench", p, "--resume", "--out", garbage, names=garbage)
    assert garbage.read_bytes() == b"\x00\x01garbage\nnot,a,table"


# ---- figures on tables that are not results tables -----------------------------------------
HEADER = "suite,case,encoding,formulation,repeat,status,solve_seconds,horizon\n"


@pytest.mark.parametrize("content", [
    b"just some text\n", b"", "suite,case\n".encode("utf-16"), HEADER.encode(),
    (HEADER + "s,c,direct,tight,0,opt").encode(),           # truncated
    b"name,value\na,1\nb,2\n",                               # foreign
    (HEADER + "s,c,direct,tight,0,optimal,fast,6\n").encode(),  # text for a number
])
def test_figures_refuse_what_is_not_a_results_table(capsys, tmp_path, content):
    t = tmp_path / "t.csv"
    t.write_bytes(content)
    refused(capsys, tmp_path, "figures", t, "--out", tmp_path / "figs", names=t)
    assert not (tmp_path / "figs").exists()


# ---- the translation's limits follow the run's ---------------------------------------------
def test_translation_is_bounded_by_the_runs_limit_and_in_memory():
    from footstep_ltl.errors import TranslationTimeout
    from footstep_ltl.timelimit import with_time_limit
    t0 = time.monotonic()
    with pytest.raises(TranslationTimeout, match="within 0.5 s"):
        with_time_limit(time.sleep, (30,), 0.5, "sleeping")
    assert time.monotonic() - t0 < 5
    with pytest.raises(TranslationTimeout, match="memory limit"):
        with_time_limit(bytearray, (4 * 1024 ** 3,), 30, "allocating", memory_limit=256 * 1024 ** 2)


def test_a_solve_passes_its_time_limit_to_spot(monkeypatch, quad):
    import importlib
    from footstep_ltl import api
    tr = importlib.import_module("footstep_ltl.automata.translate")
    seen = []
    real = tr.with_time_limit

    def spy(fn, args, limit, what, memory_limit=None):
        seen.append((limit, memory_limit))
        return real(fn, args, limit, what, memory_limit=memory_limit)
    monkeypatch.setattr(tr, "with_time_limit", spy)
    tr._CACHE.clear()
    api.solve(quad.with_(formula="F(R4 & X R2)", horizon=5), "product", time_limit=7.5, relaxation=False)
    # what the run's 7.5 s left when Spot started (the build before it takes a few milliseconds)
    assert len(seen) == 1 and seen[0][1] == tr.MEMORY_LIMIT and 7.45 <= seen[0][0] <= 7.5


def test_errors_are_one_line_even_for_huge_inputs(capsys, tmp_path):
    line = refused(capsys, tmp_path, "solve", QUAD, "--formula", "R9 & " * 1500 + "R1", names="--formula")
    assert len(line) < 600 and not re.search(r"\n", line)


@pytest.mark.parametrize("form", ["tight+sector+sector", "tight+theta+mc+theta", "paper+sector",
                                  "tight+", "tight+Sector"])
def test_formulations_that_name_a_lever_twice_or_wrongly_are_refused(capsys, tmp_path, form):
    line = refused(capsys, tmp_path, "solve", QUAD, "--formulation", form)
    assert form in line


def test_a_translation_stopped_by_the_limit_keeps_its_time_and_the_formulas_size(monkeypatch, quad):
    """The row of a run whose translation hit the limit says so, with the time the translation
    was given and the formula's size (the encoding study compares them against k)."""
    import importlib
    from footstep_ltl import api
    from footstep_ltl.errors import TranslationTimeout
    from footstep_ltl.timelimit import timeout_error
    tr = importlib.import_module("footstep_ltl.automata.translate")

    def never(fn, args, limit, what, memory_limit=None):
        raise timeout_error(what, limit)
    monkeypatch.setattr(tr, "with_time_limit", never)
    tr._CACHE.clear()
    row = api.solve(quad.with_(formula="F(R4 & X R2)", horizon=5), "product", time_limit=4.0, relaxation=False)
    assert row["status"] == "time_limit" and row["translate_seconds"] == pytest.approx(4.0, abs=0.05)
    assert (row["formula_length"], row["formula_subformulas"]) == (5, 5)  # F, &, R4, X, R2
    assert isinstance(timeout_error("x", 1.0), TranslationTimeout)
