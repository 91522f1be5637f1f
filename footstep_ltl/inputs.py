"""Input files and output paths, checked before anything is read in full or written.

An input (scenario, suite, formula file, table) must be a regular file of at most
MAX_INPUT_BYTES, in UTF-8; a FIFO, a device (/dev/zero), a directory, a path through a file,
a symlink loop or an over-long name is refused with one line naming the path. An output path
must name a file (not a directory) in a writable folder (one that can be made, where a
command writes a table).
"""
from __future__ import annotations

import gzip
import io
import os
from pathlib import Path
import stat

from .errors import InputError

#: the largest input file read (bytes)
MAX_INPUT_BYTES = 64 * 1024 * 1024
#: the first two bytes of a gzip file (RFC 1952)
GZIP_MAGIC = b"\x1f\x8b"


def _why(exc: OSError) -> str:
    return exc.strerror or exc.__class__.__name__


def read_text_input(path, what: str, max_bytes: int = MAX_INPUT_BYTES) -> str:
    """The text of an input file, or an InputError naming ``path`` and the problem."""
    where = str(path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise InputError(f"{where}: no such {what}") from None
    except OSError as exc:  # a path through a file, a symlink loop, a name too long, ...
        raise InputError(f"{where}: cannot read {what}: {_why(exc)}") from None
    if stat.S_ISDIR(st.st_mode):
        raise InputError(f"{where}: is a directory, not a {what}")
    if not stat.S_ISREG(st.st_mode):
        raise InputError(f"{where}: not a regular file (a FIFO, socket or device), not a {what}")
    if st.st_size > max_bytes:
        raise InputError(f"{where}: {st.st_size} bytes, more than the {max_bytes} a {what} may have")
    try:
        with open(path, "rb") as fh:
            data = fh.read(max_bytes + 1)
    except OSError as exc:
        raise InputError(f"{where}: cannot read {what}: {_why(exc)}") from None
    if data[:2] == GZIP_MAGIC:  # a gzip-compressed file (a large saved table): its text, capped too
        try:
            with gzip.GzipFile(fileobj=io.BytesIO(data)) as gz:
                data = gz.read(max_bytes + 1)
        except (OSError, EOFError) as exc:
            raise InputError(f"{where}: a damaged gzip file, not a {what} ({exc})") from None
        if len(data) > max_bytes:
            raise InputError(f"{where}: more than {max_bytes} bytes uncompressed, more than a {what} may have")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(f"{where}: the {what} is not UTF-8 text (byte {exc.start})") from None


def check_output(path, param: str | None, suffixes: tuple[str, ...] | None = None, create: bool = False) -> Path:
    """``path`` as a file to write: not a directory, its folder existing (made, with
    ``create``) and writable, its suffix one of ``suffixes`` (when given). InputError with
    ``param`` otherwise."""
    p = Path(path)
    if not str(path) or p.is_dir() or str(path).endswith(os.sep):
        raise InputError(f"{path}: is a directory; give a file name", param)
    if suffixes is not None and p.suffix.lower() not in suffixes:
        raise InputError(f"{path}: the file name must end in {' or '.join(suffixes)}", param)
    parent = p.parent if str(p.parent) else Path(".")
    try:
        if create and not parent.exists():  # made when the file is written: its nearest folder must allow it
            base = next(a for a in parent.parents if a.exists() or not str(a) or a == Path("."))
            if not base.is_dir():
                raise InputError(f"{path}: cannot make the folder {parent}: {base} is not a folder", param)
            parent = base
        if not parent.is_dir():
            raise InputError(f"{path}: {parent} is not a folder" if parent.exists() else
                             f"{path}: the folder {parent} does not exist", param)
    except OSError as exc:
        raise InputError(f"{path}: {_why(exc)}", param) from None
    if not os.access(parent, os.W_OK | os.X_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise InputError(f"{path}: cannot write there (permission denied)", param)
    if len(p.name.encode()) > 255:
        raise InputError(f"{path}: the file name is too long", param)
    return p
