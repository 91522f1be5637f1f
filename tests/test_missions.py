"""Missions in scenarios and suites: the [[mission]] syntax, its validation, the formula it
expands to in every output, the patterns command, and a pattern's semantics seen by the solver."""
import json
from pathlib import Path

import pytest
import spot

from footstep_ltl import api, load
from footstep_ltl.bench import harness
from footstep_ltl.cli import main
from footstep_ltl.patterns import PATTERNS, Mission
from footstep_ltl.scenario import from_dict

DATA = Path(__file__).parent / "data"
QUAD = (DATA / "quad-fixed.toml").read_text()


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def _scenario(tmp_path, missions: str, formula: str | None = None) -> str:
    text = QUAD.replace('formula = "F R4"\n', "" if formula is None else f'formula = "{formula}"\n')
    p = tmp_path / "missions.toml"  # a plain key goes before the tables, [[mission]] after
    p.write_text(missions + text if not missions.startswith("[") else text + "\n" + missions)
    return str(p)


ORDERED = '[[mission]]\npattern = "ordered-visit"\nlocations = ["R2", "R4"]\n'
AVOID = '[[mission]]\npattern = "global-avoidance"\nlocations = ["R3"]\n'


@pytest.mark.fast
def test_missions_and_formula_are_conjoined_and_round_trip(tmp_path):
    sc = load(_scenario(tmp_path, ORDERED + AVOID, formula="F R1"))
    assert sc.formula == '(F R1) & (F("R2" & F "R4") & ((!"R4") U "R2")) & (G !"R3")'
    assert sc.mission_label == "ordered-visit(R2, R4) & global-avoidance(R3)"
    assert from_dict(sc.to_dict(), sc.source) == sc
    only = load(_scenario(tmp_path, AVOID))
    assert only.formula == 'G !"R3"' and from_dict(only.to_dict(), only.source) == only
    # another formula replaces the whole specification; missions may be given instead
    assert sc.with_(formula="F R2").formula == "F R2" and not sc.with_(formula="F R2").missions
    again = sc.with_(missions=[{"pattern": "visit", "locations": ["R1"]}])
    assert again.formula == 'F "R1"' and again.mission_label == "visit(R1)"


@pytest.mark.parametrize("missions, message", [
    ('[[mission]]\npattern = "ordered-vist"\nlocations = ["R2"]\n', "unknown pattern 'ordered-vist'"),
    ('[[mission]]\npattern = "exact-restricted-avoidance"\nlocations = ["R2", "R3"]\ntimes = 1\n',
     "exact-restricted-avoidance takes exactly 1 location, got 2"),
    ('[[mission]]\npattern = "visit"\nlocations = []\n', "visit takes at least 1 location, got 0"),
    ('[[mission]]\npattern = "visit"\nlocations = ["R9"]\n', "location 'R9' names no region"),
    ('[[mission]]\npattern = "visit"\nlocations = ["left"]\n', "location 'left' names no region"),
    ('[[mission]]\npattern = "visit"\nlocations = ["R2", "R2"]\n', "R2 given twice"),
    ('[[mission]]\npattern = "wait"\nlocations = ["R1"]\n', "wait needs a condition"),
    ('[[mission]]\npattern = "wait"\nlocations = ["R1"]\ncondition = "R7"\n', "condition 'R7' names no region"),
    ('[[mission]]\npattern = "visit"\nlocations = ["R2"]\ncondition = "R1"\n', "visit takes no condition"),
    ('[[mission]]\npattern = "upper-restricted-avoidance"\nlocations = ["R2"]\ntimes = 0\n', "needs times"),
    ('[[mission]]\npattern = "visit"\nlocations = ["R2"]\nwhere = "R1"\n', "unknown key(s): where"),
    ('mission = "visit"\n', "mission must be a non-empty array"),
    ("", "missing key(s): formula (or at least one [[mission]])"),
])
@pytest.mark.fast
def test_bad_missions_refused_in_one_line(capsys, tmp_path, missions, message):
    path = _scenario(tmp_path, missions)
    code, out, err = run(capsys, "solve", path)
    assert code == 2 and message in err and path in err, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_solve_and_compare_print_the_expansion(capsys, tmp_path):
    path = _scenario(tmp_path, ORDERED + AVOID)
    code, out, _ = run(capsys, "solve", path, "--encoding", "direct-tight", "--json")
    row = json.loads(out)
    assert code == 0 and row["status"] == "optimal" and row["trace_ok"]
    assert row["mission"] == "ordered-visit(R2, R4) & global-avoidance(R3)"
    assert row["formula"] == load(path).formula
    code, out, _ = run(capsys, "solve", path, "--encoding", "direct-tight")
    assert out.splitlines()[1] == f"expands to {load(path).formula}"


def test_paper_map_ordered_visit_with_avoidance_agrees(capsys):
    """The shipped scenario (map A, an ordered visit and a global avoidance), cut short."""
    code, out, _ = run(capsys, "compare", "map-a-ordered-avoid", "--horizon", "8")
    lines = out.splitlines()
    assert code == 0 and lines[-1] == "agree: yes"
    assert lines[0].startswith("map-a-ordered-avoid: ordered-visit(R2, R3) & global-avoidance(R5)")
    assert lines[1] == 'expands to (F("R2" & F "R3") & ((!"R3") U "R2")) & (G !"R5")'
    assert [ln.split()[-1] for ln in lines[3:7]] == ["1"] * 4  # every plan's trace verified


def test_prompt_reaction_reads_the_end_differently_under_stutter(quad):
    """ltlf: the last footstep may be the stimulus (X is weak); stutter: not unless it is the
    reaction too. On this map the ltlf optimum ends in the stimulus."""
    sc = quad.with_(missions=[{"pattern": "prompt-reaction", "locations": ["R4"], "condition": "R2"}])
    assert spot.formula(sc.formula) == spot.formula("G(R2 -> X R4)")
    ltlf = api.solve(sc, "direct-tight", relaxation=False)
    stutter = api.solve(sc, "direct-tight", relaxation=False, semantics="stutter")
    assert ltlf["trace_ok"] and stutter["trace_ok"]
    assert ltlf["trace"][-1] == "R2" and stutter["trace"][-1] != "R2"
    assert ltlf["objective"] < stutter["objective"]


@pytest.mark.fast
def test_patterns_command_lists_the_catalogue(capsys):
    code, out, _ = run(capsys, "patterns")
    assert code == 0 and len(PATTERNS) >= 15
    for cls in PATTERNS.values():
        mark = "" if cls.origin == "catalogue" else f" [{cls.origin}]"
        assert f"  {cls.name}{mark} (" in out and f"      {cls.template}\n" in out
    assert out.startswith("22 patterns of the catalogue")
    code, out, _ = run(capsys, "patterns", "--json")
    assert [p["name"] for p in json.loads(out)] == list(PATTERNS)


@pytest.mark.fast
def test_patterns_command_shows_one_and_expands_it(capsys):
    code, out, _ = run(capsys, "patterns", "bound-delay")
    assert code == 0 and "stutter " in out and out.count("example ") == len(PATTERNS["bound-delay"].examples)
    code, out, _ = run(capsys, "patterns", "past-avoidance", "R5", "--condition", "R3")
    assert code == 0 and out.strip() == Mission("past-avoidance", ("R5",), "R3").formula()
    code, out, err = run(capsys, "patterns", "visit-all", "R1")
    assert code == 2 and "unknown pattern 'visit-all'" in err


def test_suite_cases_take_missions(tmp_path):
    p = tmp_path / "m.toml"
    p.write_text(f'''
name = "m"
encodings = ["direct-tight", "product"]

[[cases]]
name = "quad-ordered"
scenario = "{DATA / 'quad-fixed.toml'}"
horizon = 5
mission = [{{pattern = "ordered-visit", locations = ["R2", "R4"]}}]

[[cases]]
name = "stones-visit"
generator = "stones"
regions = 4
horizon = 5
mission = [{{pattern = "visit", locations = ["R2"]}}]

[[cases]]
name = "quad-patrolling"
scenario = "{DATA / 'quad-fixed.toml'}"
horizon = 5
mission = [{{pattern = "patrolling", locations = ["R2", "R4"]}}]
''')
    runs = harness.load_suite(str(p)).runs
    assert [r.case for r in runs[::2]] == ["quad-ordered", "stones-visit", "quad-patrolling"]
    assert [from_dict(r.scenario_data).mission_label for r in runs[::2]] == [
        "ordered-visit(R2, R4)", "visit(R2)", "patrolling(R2, R4)"]
    out, figdir = tmp_path / "m.csv", tmp_path / "fig"
    harness.run_runs(runs, out, quiet=True)
    assert main(["figures", str(out), "--out", str(figdir)]) == 0
    assert (figdir / "times-per-case.png").stat().st_size > 10_000
    rows = {ln.split(" | ")[1]: ln.split(" | ") for ln in (figdir / "patterns.md").read_text().splitlines()
            if ln.startswith("| ") and " case " not in ln}
    assert list(rows) == ["quad-ordered", "stones-visit", "quad-patrolling"]
    assert rows["quad-ordered"][0] == "| ordered-visit" and rows["quad-ordered"][4] == "optimal"
    assert rows["quad-patrolling"][4:7] == ["infeasible", "-", "empty"]  # no plan; an empty automaton
    assert rows["quad-ordered"][7].split(" / ")[0] == "0"  # direct-tight adds no binaries
    assert rows["quad-ordered"][9].split()[0] in ("direct-tight", "product", "all")
    assert {r[10] for r in rows.values()} == {"yes |"}


@pytest.mark.fast
def test_a_bad_mission_in_a_suite_names_the_case(tmp_path):
    p = tmp_path / "m.toml"
    p.write_text(f'''
name = "m"
[[cases]]
generator = "stones"
regions = 4
mission = [{{pattern = "visit", locations = ["R9"]}}]
''')
    with pytest.raises(Exception, match=r"cases\[0\]: mission\[0\]: location 'R9' names no region"):
        harness.load_suite(str(p))


@pytest.mark.fast
def test_the_patterns_suite_has_every_pattern_on_both_maps_with_every_encoding():
    runs = harness.load_suite("patterns").runs
    for prefix in ("mapA-", "stones9-"):
        mine = [r for r in runs if r.case.startswith(prefix)]
        assert {from_dict(r.scenario_data).missions[0].pattern for r in mine} == set(PATTERNS)
        assert {r.encoding for r in mine} == set(api.default_encodings()) and len(mine) == len(PATTERNS) * len(api.default_encodings())
