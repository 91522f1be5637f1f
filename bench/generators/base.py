"""The generator interface and registry.

A generator is a subclass of :class:`Generator` in its own module of this package, with a
``name``, the case keys it reads (``keys``), and ``cases(case)``, registered with
``@GENERATORS.register``::

    @GENERATORS.register
    class Grid(Generator):
        name = "grid"
        keys = frozenset({"regions"})

        def cases(self, case):
            for N in horizons(case, 12):
                yield scenario_data, f"grid-N{N}"
"""
from __future__ import annotations

from typing import Iterator

from ...registry import Registry

#: name -> generator class, in registration order
GENERATORS = Registry("generator")


class Generator:
    name = ""
    #: the keys of a [[cases]] entry this generator reads, besides generator, name, horizon(s),
    #: encodings, formulations, time_limit and settings
    keys: frozenset[str] = frozenset()

    def cases(self, case: dict) -> Iterator[tuple[dict, str]]:
        """(scenario data in the file format, case name) for each generated scenario."""
        raise NotImplementedError  # pragma: no cover - interface


def as_list(v) -> list:
    return v if isinstance(v, list) else [v]


def horizons(case: dict, default: int) -> list:
    """The case's ``horizons`` (or its one ``horizon``), else ``default``."""
    return as_list(case.get("horizons", case.get("horizon", default)))
