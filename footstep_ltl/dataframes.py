"""The Python API as pandas DataFrames: the same operations as the command line, over
``footstep_ltl.api`` (plain dicts) and the harness.

>>> import footstep_ltl as fl
>>> sc = fl.load("paper-until").with_(horizon=7)
>>> df = fl.compare(sc)                    # one row per encoding; df.attrs["agree"]
"""
from __future__ import annotations

import pandas as pd

from . import api
from .bench import harness
from .bench.suites import load_suite
from .bench.cross import cross as _cross
from .bench.table import read
from .scenario import Scenario, load


def _scenario(sc) -> Scenario:
    return sc if isinstance(sc, Scenario) else load(sc)


def solve(scenario, **kw) -> pd.DataFrame:
    """One verified solve as a one-row DataFrame (keywords as :func:`footstep_ltl.api.solve`)."""
    return pd.DataFrame([api.solve(_scenario(scenario), **kw)])


def compare(scenario, encodings=None, **kw) -> pd.DataFrame:
    """One row per encoding (default: every registered one), a ``direct`` row per lever the
    formulation lacks (``levers``, see :func:`footstep_ltl.api.compare`), and the reference
    formulation's row; ``attrs['verdict']`` (agree, disagree, cannot judge), ``attrs['agree']``,
    ``attrs['problems']`` and ``attrs['reasons']`` say whether they agree."""
    out = api.compare(_scenario(scenario), encodings, **kw)
    df = pd.DataFrame(out["rows"])
    df.attrs.update(agree=out["agree"], verdict=out["verdict"], problems=out["problems"],
                    reasons=out["reasons"])
    return df


def cross(scenario, random: int, seed: int, **kw) -> pd.DataFrame:
    """The random cross-check: one row per (formula, encoding); ``attrs['counts']`` and
    ``attrs['disagreements']`` as printed by ``footstep-ltl cross``."""
    res = _cross(_scenario(scenario), random, seed, quiet=kw.pop("quiet", True), **kw)
    df = pd.DataFrame(res["rows"])
    df.attrs.update(counts=res["counts"], disagreements=res["disagreements"], diversity=res["diversity"])
    return df


def run_suite(suite: str, out: str, repeat: int | None = None, time_limit: float | None = None,
              jobs: int = 1, cluster: str | None = None, resume: bool = False,
              seeds: int | None = None, overwrite: bool = False) -> pd.DataFrame:
    """Run a benchmark suite into the table ``out`` (appended row by row) and return the table;
    ``seeds`` runs each configuration with solver seeds 0..seeds-1. An existing ``out`` is
    continued with ``resume``, replaced with ``overwrite``, and refused otherwise."""
    from .bench.table import prepare
    s = load_suite(suite, repeat, time_limit, seeds,
                           command=f"footstep_ltl.run_suite({suite!r}, out={str(out)!r}, seeds={seeds!r})")
    prepare(out, resume, overwrite)
    harness.run_runs(s.runs, out, jobs=jobs, cluster=cluster, resume=resume, quiet=True)
    return read(out)


def reach(scenario, region: str, within: int, minimal: bool = False, **kw) -> pd.DataFrame:
    """The accessibility query: its one solve as a row; ``attrs['reachable']``, ``within`` and
    ``minimal_proven``."""
    res = api.reach(_scenario(scenario), region, within, minimal, **kw)
    df = pd.DataFrame(res["rows"])
    df.attrs.update(reachable=res["reachable"], within=res["within"], minimal_proven=res["minimal_proven"])
    return df


def read_table(path) -> pd.DataFrame:
    """A saved results table (plans and traces parsed back from JSON)."""
    return read(path)
