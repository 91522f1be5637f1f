"""The encoding study's formula families and maps: formulas that parse over the map, Spot's
sizes, and horizons that are feasible (and, for the infeasible variant, infeasible) under
the fixed heading."""
import pytest

from footstep_ltl import api
from footstep_ltl.bench.generators import GENERATORS
from footstep_ltl.bench.generators.families import lanes, locations, minimal_horizon, MARGIN
from footstep_ltl.bench.harness import load_suite
from footstep_ltl.errors import InputError
from footstep_ltl.bench.families import FAMILIES, family, size
from footstep_ltl.scenario import from_dict


def test_at_least_eight_families_with_growing_formulas():
    assert len(FAMILIES) >= 8
    assert sum(f.source.startswith("spot:") for f in FAMILIES.values()) >= 4
    for name, f in FAMILIES.items():
        sizes = [size(f.formula(k, locations(k)))["formula_length"] for k in (1, 2, 3)]
        assert sizes[0] < sizes[1] < sizes[2], name
        sc = from_dict(lanes(3, 10, f.formula(3, locations(3))))  # parses, names map regions only
        assert len(sc.regions) == 8


def test_spot_family_renamed_onto_regions():
    assert family("u-right").formula(2, locations(2)) == '"B0" U ("A0" U "B1")'
    assert size('F "A1" & F "A2"') == {"formula_length": 5, "formula_subformulas": 5}
    with pytest.raises(InputError, match="needs 2k"):
        family("visit").formula(3, locations(2))
    with pytest.raises(InputError, match="unknown formula family"):
        family("patrolling")


@pytest.mark.parametrize("name", list(FAMILIES))
def test_horizon_rule_is_feasible_and_the_variant_infeasible(name):
    for k in (1, 2):
        text = family(name).formula(k, locations(k))
        low = minimal_horizon(name, k)
        ok = api.solve(from_dict(lanes(k, low + MARGIN, text)), "direct-tight", relaxation=False)
        assert ok["status"] == "optimal" and ok["plan_ok"], (name, k)
        if low - 1 >= 3 and name != "window":
            bad = api.solve(from_dict(lanes(k, low - 1, text)), "direct-tight", relaxation=False)
            assert bad["status"] == "infeasible", (name, k)


def test_generator_cases_and_errors():
    gen = GENERATORS["families"]()
    made = list(gen.cases({"family": "visit", "k": [2]}))
    assert [c for _, c in made] == ["visit-k2-feasible-fixed-N8", "visit-k2-feasible-free-N8",
                                    "visit-k2-infeasible-fixed-N5", "visit-k2-infeasible-free-N5"]
    assert made[1][0]["heading"] == "free" and len(made[0][0]["regions"]) == 6
    for bad in ({"family": "nope"}, {"k": 0}, {"heading": "turning"}, {"variant": "maybe"}):
        with pytest.raises(InputError):
            list(gen.cases(bad))


def test_encoding_study_suite_expands():
    suite = load_suite("encoding-study")
    runs = suite.runs
    assert {r.encoding for r in runs} == {"direct", "direct-tight", "product", "product-relaxed"}
    fixed = [r for r in runs if r.scenario_data.get("heading") == "fixed"]
    free = [r for r in runs if "heading" not in r.scenario_data]
    assert {r.solver_seed for r in fixed} == {0, 1, 2} and {r.solver_seed for r in free} == {0}
    cases = {r.case for r in runs}
    assert len({c.split("-k")[0] for c in cases}) == len(FAMILIES)
    assert any("-k8-" in c for c in cases)
