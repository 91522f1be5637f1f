"""The field's encodings and levers: Logic Network Flow (``lnf``, ``lnf-lt``), the region hull
(``hull``) and logarithmic regions (``log``): their rows, their sizes, their exactness against
the reference, the network's size cap, and LNF's relaxation against the Logic Tree's."""
import math

import pytest

from footstep_ltl import api
from footstep_ltl.encodings.footstep import DEFAULT_FORMULATION, build as build_footstep
from footstep_ltl.encodings.levers import LEVERS
from footstep_ltl.encodings.levers.log import gray
from footstep_ltl.errors import EncodingTooLarge
from footstep_ltl.solvers import Status

#: the levers a user adds to the default formulation (the registry's, minus the default's)
EXTRA_LEVERS = [n for n in LEVERS if n not in DEFAULT_FORMULATION.split("+")]


def test_the_field_variants_are_registered():
    assert {"lnf", "lnf-lt"} <= set(api.default_encodings())
    assert {"hull", "log"} <= set(EXTRA_LEVERS)


@pytest.mark.parametrize("lever", EXTRA_LEVERS)
@pytest.mark.parametrize("heading, formula", [("fixed", "F R4"), ("fixed", "(R1 | R4) U R2"),
                                              ("fixed", "G(R4 -> X R2)"), ("free", "R1 U R2")])
def test_each_extra_lever_keeps_the_optimum(quad, lever, heading, formula):
    """direct and direct-tight with the lever agree with the reference (direct, paper)."""
    sc = quad.with_(heading=heading, formula=formula)
    out = api.compare(sc, ("direct", "direct-tight"), f"{DEFAULT_FORMULATION}+{lever}", relaxation=False)
    assert out["agree"], out["problems"] + out["reasons"]
    assert all(r["status"] in ("optimal", "infeasible") for r in out["rows"])


def test_lnf_adds_no_binaries_and_reports_its_network(quad_fixed):
    sc = quad_fixed.with_(formula="F(R4 & F R2)")
    base = build_footstep(sc).model
    inst = api.build(sc, "lnf")
    assert inst.model.binaries == base.binaries  # only H (and the footstep model's) are binary
    # F(R4 & F R2) at N = 6: an OR of 6 branches (R4_k & F R2 from k), each an AND of 2, whose
    # F R2 from k < 5 is an OR of 6 - k literals: 6 + 6 * 2 + (6 + 5 + 4 + 3 + 2) = 38 edges
    assert sc.horizon == 6 and inst.facts["lnf_edges"] == 38
    assert api.size_row(inst)["network_edges"] == inst.facts["lnf_edges"]


def test_lnf_network_grows_with_nesting_where_direct_does_not(quad_fixed):
    """F(a & F(b & F c)): the network copies the inner eventualities at every outer position
    (O(N^3) leaves); direct-tight's indicators are one per (subformula, position)."""
    sizes = {}
    for n in (6, 10, 14):
        sc = quad_fixed.with_(formula="F(R1 & F(R2 & F R4))", horizon=n)
        sizes[n] = (api.build(sc, "lnf").facts["lnf_edges"],
                    api.build(sc, "direct-tight").model.n_vars - build_footstep(sc).model.n_vars)
    ratio_lnf = sizes[14][0] / sizes[6][0]
    ratio_lt = sizes[14][1] / sizes[6][1]
    assert ratio_lnf > 2 * ratio_lt


def test_a_network_past_its_cap_is_a_size_limit_not_an_error(quad_fixed, monkeypatch):
    from footstep_ltl.encodings import lnf
    sc = quad_fixed.with_(formula="F(R1 & F(R2 & F(R4 & F R1)))", horizon=8)
    monkeypatch.setattr(lnf, "MAX_EDGES", 50)
    with pytest.raises(EncodingTooLarge):
        api.build(sc, "lnf")
    row = api.solve(sc, "lnf", relaxation=False)
    assert row["status"] == Status.SIZE_LIMIT and "50 edges" in row["message"]
    assert Status(row["status"]).limited and not Status(row["status"]).answered
    verdict = api.agree([row, api.solve(sc, "direct", relaxation=False)])
    assert not verdict.disagree  # a size limit says nothing against the other rows


def test_lnf_relaxation_is_the_logic_trees_on_trees(quad_fixed):
    """With the formula a tree, the flow's projection onto H is the Logic Tree's (the
    max flow through an AND is the min of its children's, through an OR their sum; the
    Logic Tree's upper rows compute the same bound, capped at 1): the relaxations agree."""
    for f in ("F R4", "(R1 | R4) U R2", "F(R4 & X R2)", "G(R1 | R2) & F R2"):
        sc = quad_fixed.with_(formula=f)
        bounds = {}
        for e in ("direct-tight", "lnf", "lnf-lt"):
            row = api.solve(sc, e)
            bounds[e] = row["relaxation_bound"]
        assert bounds["lnf"] >= bounds["direct-tight"] - 1e-6 * max(1, abs(bounds["lnf"])), (f, bounds)
        assert bounds["lnf-lt"] >= max(bounds["lnf"], bounds["direct-tight"]) - 1e-6 * max(1, abs(bounds["lnf"]))


def test_hull_replaces_the_big_m_region_rows_and_tightens_the_relaxation(quad_fixed):
    sc = quad_fixed.with_(formula="F R4")
    big_m = build_footstep(sc).model
    hull = build_footstep(sc, f"{DEFAULT_FORMULATION}+hull").model
    assert any(r.name.startswith("region[") for r in big_m.rows)
    assert not any(r.name.startswith("region[") for r in hull.rows)
    assert any(r.name.startswith("hull[") for r in hull.rows)
    lo = api.solve(sc, "direct", relaxation=True)["relaxation_bound"]
    hi = api.solve(sc, "direct", f"{DEFAULT_FORMULATION}+hull", relaxation=True)["relaxation_bound"]
    assert hi >= lo - 1e-6 * max(1.0, abs(lo))


def test_log_has_ceil_log2_binaries_per_footstep(quad):
    fm = build_footstep(quad, f"{DEFAULT_FORMULATION}+log")
    m = fm.model
    expect = 0
    for k in range(fm.N):
        live = [r for r in quad.regions if m.ub[m.var_index(fm.H[r.name][k])] > 0]
        expect += math.ceil(math.log2(len(live))) if len(live) > 1 else 0
        assert all(m.vtype[m.var_index(fm.H[r.name][k])] == "C" for r in quad.regions)
    assert m.count("B", ["H"]) == expect
    assert expect < m.count("C", ["H"])  # fewer binaries than regions
    assert len({gray(i) for i in range(64)}) == 64  # distinct codes


def test_negation_under_both_semantics_matches_the_direct_encoding(quad_fixed):
    """lnf pushes negation to the literals with the finite-trace duals (not X = X[!] not,
    not U = R of the negations, ...): the same optimum as direct under ltlf and stutter."""
    for sem in ("ltlf", "stutter"):
        for f in ("!X R1", "!X[!] R1", "!(R1 U R2)", "!(R1 W R4)", "!G !R2", "!(F R4 -> G R1)"):
            sc = quad_fixed.with_(formula=f)
            rows = [api.solve(sc, e, relaxation=False, semantics=sem) for e in ("direct", "lnf", "lnf-lt")]
            v = api.agree(rows)
            assert v.agree, (sem, f, v.problems, v.reasons)


@pytest.mark.fast
def test_bad_levers_configurations_and_field_tables_are_one_line(capsys, tmp_path):
    from footstep_ltl.cli import main
    from footstep_ltl.errors import InputError
    assert main(["compare", "paper-until", "--levers", "nope"]) == 2
    assert "unknown lever 'nope'" in capsys.readouterr().err
    assert main(["compare", "paper-until", "--levers", "mc"]) == 2
    assert "already in the formulation" in capsys.readouterr().err
    assert main(["compare", "paper-until", "--levers", ","]) == 2
    assert "give levers" in capsys.readouterr().err
    with pytest.raises(InputError, match="unknown encoding"):
        api.parse_configurations(["lnf", "nope/tight"], DEFAULT_FORMULATION)
    with pytest.raises(InputError, match="formulation"):
        api.parse_configurations(["direct/tight+nope"], DEFAULT_FORMULATION)
    with pytest.raises(InputError, match="twice"):
        api.parse_configurations(["lnf", f"lnf/{DEFAULT_FORMULATION}"], DEFAULT_FORMULATION)
    assert main(["field", str(tmp_path / "none.csv")]) == 2
    assert "no such results table" in capsys.readouterr().err
    (tmp_path / "t.csv").write_text("case,encoding,formulation,status\nx,direct,paper,optimal\n")
    assert main(["field", str(tmp_path / "t.csv")]) == 2
    assert "not a results table of this tool" in capsys.readouterr().err
    from footstep_ltl.bench import field
    cols = ["case", "encoding", "formulation", "status", *field.COLUMNS]
    (tmp_path / "c.csv").write_text(",".join(cols[:4] + ["solve_seconds"]) + "\nx,direct,paper,optimal,1\n")
    assert main(["field", str(tmp_path / "c.csv")]) == 2  # a cross-check's table: no relaxation bounds
    assert "no column relaxation_bound" in capsys.readouterr().err
    (tmp_path / "p.csv").write_text(",".join(cols) + "\nx,direct,paper,optimal" + ",1" * len(field.COLUMNS) + "\n")
    assert main(["field", str(tmp_path / "p.csv")]) == 2
    assert "no rows of the field's configurations" in capsys.readouterr().err
    assert main(["field", str(tmp_path / "p.csv"), "--figures"]) == 2
    assert "give --out too" in capsys.readouterr().err
    assert main(["field", str(tmp_path)]) == 2
    assert "is a directory" in capsys.readouterr().err
    assert api.extra_levers("paper") == [] and set(api.extra_levers(DEFAULT_FORMULATION)) == {"hull", "log"}


def test_a_cross_suite_runs_configurations_beside_the_reference(tmp_path, quad_fixed):
    from footstep_ltl.bench.cross import cross
    res = cross(quad_fixed, formulas=["F R4", "G !R3 & F R2"], configurations=["lnf", f"direct/{DEFAULT_FORMULATION}+log"],
                quiet=True, out=str(tmp_path / "c.csv"))
    confs = {(r["encoding"], r["formulation"]) for r in res["rows"]}
    assert confs == {("lnf", DEFAULT_FORMULATION), ("direct", f"{DEFAULT_FORMULATION}+log"), ("direct", "paper")}
    assert res["counts"]["disagree"] == 0 and res["counts"]["satisfiable"] == 2


def test_field_reads_a_side_by_side_table_and_draws_its_figures(tmp_path):
    """A small encoding-field run (two families at k = 1 and 2, fixed heading): the claims'
    tables come from its rows, LNF's relaxation equals the Logic Tree's on every instance
    (the theorem on trees), and the three figures are drawn."""
    from footstep_ltl.bench import field, harness
    from footstep_ltl.bench.table import read
    D = DEFAULT_FORMULATION
    fams = '["visit", "u-right"]'
    suite = tmp_path / "f.toml"
    suite.write_text(f'name = "f"\ntime_limit = 60.0\n' + "".join(
        f'[[cases]]\ngenerator = "families"\nfamily = {fams}\nk = {k}\nheading = "fixed"\nseeds = 1\n{extra}\n'
        for k in (1, 2) for extra in ('encodings = ["direct", "direct-tight", "lnf", "lnf-lt"]',
                                      f'encodings = ["direct"]\nformulations = ["{D}+hull", "{D}+log"]')))
    s = harness.load_suite(str(suite))
    harness.run_runs(s.runs, tmp_path / "f.csv", quiet=True)
    df = read(tmp_path / "f.csv")
    b = field.bounds(field.parse(df))
    assert len(b) == len(set(r.case for r in s.runs))
    v = field.compare_bounds(b, "LT", "LNF").dropna()  # an instance proven without a relaxation has none
    assert len(v) >= 4 and (v == "equal").all(), v
    text = field.markdown(df, "f.csv")
    assert "| LNF vs LT | relaxation | fixed |" in text and "| log vs big-M |" in text
    names = {p.name for p in field.figures(df, tmp_path / "fig")}
    assert {"field-network.png", "field-bounds.png", "field-time.png"} <= names


@pytest.mark.fast
@pytest.mark.parametrize("argv", [["cross", "grid-a", "--random", "1", "--formula-seed", "1", "--encodings", "direct"],
                                  ["bench", "encoding-field"], ["bench", "encoding-field", "--resume"]])
def test_an_out_folder_that_cannot_be_made_is_one_line_before_any_run(capsys, monkeypatch, argv):
    """Both executors open the table before any run (bench used to end in a traceback)."""
    from footstep_ltl import api
    from footstep_ltl.cli import main
    monkeypatch.setattr(api, "solve", lambda *a, **k: pytest.fail("a run started"))
    code = main(argv + ["--out", "/proc/fuzz/x.csv"])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err and "/proc/fuzz/x.csv" in err and len(err.strip().splitlines()) == 1
