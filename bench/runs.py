"""A benchmark run: one solve of one instance, as the harness executes it and the tables key it."""
from __future__ import annotations

import contextlib
from dataclasses import dataclass, field
import hashlib
import json
import math
from typing import ClassVar


@dataclass
class Run:
    """One (case, encoding, formulation, solver, repeat, solver seed) of a suite or a
    cross-check.

    ``scenario_data`` is the instance in the scenario file format (so that processes and Dask
    workers rebuild it without files); ``settings`` are solver settings in the suites' dialect
    (SCIP parameters), given to backends that accept it."""

    suite: str
    case: str
    encoding: str
    formulation: str
    repeat: int
    solver: str
    scenario_data: dict
    time_limit: float | None = None
    settings: dict = field(default_factory=dict)
    floor: bool = False
    semantics: str = "ltlf"
    #: the seed of a cross-check's random formulas
    seed: int | None = None
    #: the warm start's mode: auto, on or off (footstep_ltl.warmstart)
    warm_start: str = "auto"
    #: the solver's random seeds (0: its default path; None: not set, as in cross-checks)
    solver_seed: int | None = None
    #: how it was run: local processes (an int), or "dask:ADDRESS"
    jobs: int | str = 1
    #: the command that started the run, for the reports
    command: str = ""
    #: solve the continuous relaxation too (relaxation strength columns)
    relaxation: bool = True
    #: a race of this many solver seeds, one process each (footstep_ltl.portfolio); None: one
    portfolio: int | None = None

    def __post_init__(self):
        from ..encodings.footstep import canonical_formulation
        with contextlib.suppress(ValueError):  # a bad name is refused where it is checked
            self.formulation = canonical_formulation(self.formulation)
        from ..warmstart import mode_name
        self.warm_start = mode_name(self.warm_start)  # the API's True and False, as rows and keys name them

    #: the columns that identify a run in a table (for --resume): everything that makes two
    #: runs different, as the table writes it
    KEY: ClassVar[tuple[str, ...]] = ("suite", "case", "encoding", "formulation", "warm_start", "repeat",
                                      "solver", "semantics", "settings", "time_limit", "seed",
                                      "solver_seed", "formula", "instance_digest", "portfolio", "solver_defaults",
                                      "clock")

    @property
    def formula(self) -> str:
        """The specification as the run's row records it: the scenario's formula, with its
        missions conjoined (a key read from the file alone would be empty for a case of
        missions, and such a run would never be found done by ``--resume``)."""
        if not self.scenario_data.get("mission"):
            return self.scenario_data.get("formula", "")
        from ..scenario import from_dict
        return from_dict(self.scenario_data, self.case).formula

    @property
    def instance_digest(self) -> str:
        return instance_digest(self.scenario_data, self.semantics)

    @property
    def clock(self) -> str:
        """The run's clock, "cpu" or "wall" (:func:`footstep_ltl.solvers.clock_of`): runs on
        different clocks are different runs, and their times are not compared as one."""
        from ..solvers import clock_of
        return clock_of(self.solver, self.settings)

    @property
    def solver_defaults(self) -> str:
        """The revision of the backend's own defaults (:func:`footstep_ltl.solvers.defaults_of`):
        the same settings column under another revision is another configuration."""
        from ..solvers import defaults_of
        return defaults_of(self.solver)

    def key(self) -> tuple[str, ...]:
        values = {k: getattr(self, k) for k in self.KEY}
        values["settings"] = settings_text(self.settings)
        return Run.key_of(values)

    @staticmethod
    def key_of(row: dict) -> tuple[str, ...]:
        """The key of a run or of a table row (read back as text): None and NaN are empty; a
        formulation under its canonical name (a table may have written another order)."""
        return tuple(key_cell(canonical_name(row.get(k)) if k == "formulation" else row.get(k)) for k in Run.KEY)


#: the scenario file's keys that name or describe an instance without changing it
NAME_KEYS = ("name", "description")


def instance_digest(scenario_data: dict, semantics: str) -> str:
    """What the instance is, as 16 hex digits of SHA-256: the scenario's content (map, start,
    goal, costs, reachability, horizon, formula or missions, contact ordering) and the
    semantics, not its name. Two runs of one case name with different content differ."""
    content = {k: v for k, v in scenario_data.items() if k not in NAME_KEYS}
    text = json.dumps([content, semantics], sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def settings_text(settings: dict | None) -> str:
    """The settings as a table writes them (since table version 2): JSON with sorted keys
    ("{}" for none), so that one set of settings is one text in every row and key."""
    return json.dumps(dict(settings or {}), sort_keys=True)


def key_cell(v) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return ""
    if isinstance(v, float) and v.is_integer():
        return repr(v)
    return str(v)


def canonical_name(formulation):
    """A formulation's canonical name, or the value itself where it is not one (empty, foreign)."""
    if not isinstance(formulation, str) or not formulation:
        return formulation
    from ..encodings.footstep import canonical_formulation
    try:
        return canonical_formulation(formulation)
    except ValueError:
        return formulation
