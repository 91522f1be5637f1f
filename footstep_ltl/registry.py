"""Registries: each encoding, footstep lever, solver backend and suite generator registers
itself from its own file, and every list of choices or defaults is read from the registry.

A package whose modules register things calls :func:`discover` at the end of its
``__init__``; importing the package then imports every module in it, so a new file is all
it takes to add a variant. A registry keeps the order in which its entries registered: module
by module in name order, and the order of the classes within a module.
"""
from __future__ import annotations

import importlib
import pkgutil

from .errors import InputError


class Registry(dict):
    """Names to classes. ``@REGISTRY.register`` on a class with a ``name`` adds it.

    ``providers`` are the packages whose modules register entries here (importing a package
    discovers its modules). They are imported the first time the registry is read, so that
    what it holds does not depend on what the caller happened to import before: the
    encodings live in two packages (the direct ones and the automaton ones), and
    ``from footstep_ltl.encodings import ENCODINGS`` lists both."""

    def __init__(self, kind: str, providers: tuple[str, ...] = ()):
        super().__init__()
        self.kind = kind
        self.providers = providers
        self._loaded = not providers

    def _load(self) -> None:
        if not self._loaded:
            self._loaded = True  # first: a provider's import reads the registry as it registers
            for package in self.providers:
                importlib.import_module(package)

    def __getitem__(self, name):
        self._load()
        return super().__getitem__(name)

    def __contains__(self, name) -> bool:
        self._load()
        return super().__contains__(name)

    def __iter__(self):
        self._load()
        return super().__iter__()

    def __len__(self) -> int:
        self._load()
        return super().__len__()

    def get(self, name, default=None):
        self._load()
        return super().get(name, default)

    def keys(self):
        self._load()
        return super().keys()

    def values(self):
        self._load()
        return super().values()

    def items(self):
        self._load()
        return super().items()

    def register(self, cls):
        name = getattr(cls, "name", "")
        if not name:
            raise TypeError(f"a registered {self.kind} needs a name: {cls.__qualname__}")
        old = dict.get(self, name)
        if old is not None and (old.__module__, old.__qualname__) != (cls.__module__, cls.__qualname__):
            raise TypeError(f"two {self.kind}s named {name!r}: {old.__module__}.{old.__qualname__} "
                            f"and {cls.__module__}.{cls.__qualname__}")
        self[name] = cls
        return cls

    def choices(self) -> str:
        return ", ".join(self)

    def check(self, name: str, param: str | None = None) -> str:
        """``name`` when registered; an InputError listing the choices otherwise."""
        if name not in self:
            raise InputError(f"unknown {self.kind} {name!r} (choose from {self.choices()})", param)
        return name


def discover(package: str, path) -> None:
    """Import every module and subpackage of ``package`` (``__name__``, ``__path__``)."""
    for info in pkgutil.iter_modules(path):
        importlib.import_module(f"{package}.{info.name}")
