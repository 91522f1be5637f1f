"""The footstep model and the encodings build exactly the models recorded in
tests/data/model-fingerprints.json: the same variables (names, types, bounds, groups), rows
and quadratic rows (names, coefficients in order, sides) and objective, in the same order, for
every formulation string and every encoding. A refactoring must keep them; a deliberate change
of a model regenerates the file with ``python tests/test_model_fingerprints.py --write``.
"""
from __future__ import annotations

from functools import lru_cache
import hashlib
from itertools import combinations
import json
from pathlib import Path
import sys

import pytest

from footstep_ltl import api, load
from footstep_ltl.encodings.footstep import build as build_footstep

pytestmark = pytest.mark.fast  # the inner loop (pytest -m fast)

DATA = Path(__file__).parent / "data"
RECORD = DATA / "model-fingerprints.json"
SCENARIOS = {"quad": DATA / "quad.toml", "paper-until": "paper-until", "map-c-stride": "map-c-stride",
             "map-d-contact": "map-d-contact", "map-d-contact-free": "map-d-contact-free"}
#: every formulation string of today, one per lever set (the order of levers does not matter)
LEVER_NAMES = ("theta", "prune", "adj", "mc")
FORMULATIONS = ["paper", "tight"] + ["+".join(("tight",) + c) for n in range(1, 5)
                                     for c in combinations(LEVER_NAMES, n)]
#: the levers outside the default, alone and together on top of it
FORMULATIONS += [f"tight+theta+prune+adj+mc+sector+{x}" for x in ("hull", "log", "hull+log")]
ENCODED = ("quad", "paper-until", "map-d-contact-free")
ENCODINGS = tuple(e for e in api.exact_encodings() if e != "direct-tight-binary")  # the registry
DEFAULT = "tight+theta+prune+adj+mc"


def _expr(e) -> tuple:
    return tuple(e.coef.items()), e.const


def fingerprint(model) -> dict:
    """Counts and a hash of everything a backend reads from the model, in order."""
    h = hashlib.sha256()
    for i in range(model.n_vars):
        h.update(repr(("v", model.names[i], model.vtype[i], model.lb[i], model.ub[i], model.group[i])).encode())
    for r in model.rows:
        h.update(repr(("r", r.name, _expr(r.expr), r.lo, r.hi)).encode())
    for q in model.quad_rows:
        h.update(repr(("q", q.name, [(w, _expr(e)) for w, e in q.terms], _expr(q.rhs))).encode())
    for c in model.cone_rows:
        h.update(repr(("c", c.name, [_expr(e) for e in c.terms], _expr(c.rhs), c.relaxation_only)).encode())
    h.update(repr(("objective", _expr(model.objective))).encode())
    return {"vars": model.n_vars, "binaries": model.binaries, "rows": len(model.rows),
            "quad_rows": len(model.quad_rows), "hash": h.hexdigest()}


@lru_cache(maxsize=None)
def _scenario(name):
    return load(SCENARIOS[name])


def cases():
    """(key, thunk building the model) for every recorded model."""
    out = [(f"{s}|{f}", lambda s=s, f=f: build_footstep(_scenario(s), f).model)
           for s in SCENARIOS for f in FORMULATIONS]
    out += [(f"{s}|{e}|{DEFAULT}", lambda s=s, e=e: api.build(_scenario(s), e, DEFAULT).model)
            for s in ENCODED for e in ENCODINGS]
    return out


def test_every_model_is_the_recorded_one():
    record = json.loads(RECORD.read_text())
    keys = [k for k, _ in cases()]
    assert sorted(record) == sorted(keys)
    changed = [k for k, thunk in cases() if fingerprint(thunk()) != record[k]]
    assert not changed, f"{len(changed)} models differ from the record, e.g. {changed[:5]}"


def test_lever_order_in_the_string_does_not_matter():
    sc = _scenario("quad")
    assert fingerprint(build_footstep(sc, "tight+mc+adj+prune+theta").model) == \
        fingerprint(build_footstep(sc, DEFAULT).model)


if __name__ == "__main__":  # pragma: no cover - regenerate the record after a deliberate change
    if "--write" not in sys.argv:
        sys.exit("usage: python tests/test_model_fingerprints.py --write")
    RECORD.write_text(json.dumps({k: fingerprint(t()) for k, t in cases()}, indent=1, sort_keys=True) + "\n")
    print(f"wrote {RECORD}")


def test_a_cached_footstep_build_is_the_same_model_and_a_fresh_copy_each_time():
    """``build_cached`` hands out copies of one build per (scenario without its formula,
    formulation): each is the model ``build`` makes, carries the scenario it was asked for,
    and rows added to one (as an encoding adds them) are not in the next."""
    from footstep_ltl.encodings import footstep
    footstep._BUILT.clear()
    sc = _scenario("quad")
    first = footstep.build_cached(sc, DEFAULT)
    assert fingerprint(first.model) == fingerprint(build_footstep(sc, DEFAULT).model)
    n = first.model.constraints
    first.model.add_row(first.x[2] - first.y[2], hi=0.0, name="added")
    first.H[next(iter(first.H))].append(None)
    other = sc.with_(formula="G !R1")
    second = footstep.build_cached(other, DEFAULT)
    assert second.scenario is other and second.model.constraints == n
    assert fingerprint(second.model) == fingerprint(build_footstep(sc, DEFAULT).model)
    assert None not in second.H[next(iter(second.H))]
    assert len(footstep._BUILT) == 1  # the formula is not part of the key
    third = footstep.build_cached(sc.with_(goal=(0.1, 0.2, 0.0)), DEFAULT)  # another instance
    assert len(footstep._BUILT) == 2 and fingerprint(third.model) != fingerprint(second.model)
