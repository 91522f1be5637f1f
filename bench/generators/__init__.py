"""Suite generators, one file each: a ``[[cases]]`` entry with ``generator = "NAME"`` expands
into generated scenarios. Every module here is imported with the package, so each generator
registers itself in :data:`GENERATORS` (see ``base``)."""
from ...registry import discover
from .base import GENERATORS, Generator

discover(__name__, __path__)

__all__ = ["GENERATORS", "Generator"]
