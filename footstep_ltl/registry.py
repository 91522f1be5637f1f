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
    """Names to classes. ``@REGISTRY.register`` on a class with a ``name`` adds it."""

    def __init__(self, kind: str):
        super().__init__()
        self.kind = kind

    def register(self, cls):
        name = getattr(cls, "name", "")
        if not name:
            raise TypeError(f"a registered {self.kind} needs a name: {cls.__qualname__}")
        old = self.get(name)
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
