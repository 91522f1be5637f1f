"""Result tables: one row per run, appended to CSV as each run finishes (nothing finished is
lost on interruption), read back with pandas; Parquet beside the CSV when pyarrow is there."""
from __future__ import annotations

from datetime import datetime, timezone
import csv
import io
import json
import math
import os
from pathlib import Path
import platform
from functools import lru_cache

import pandas as pd

from .columns import JSON_COLUMNS, NUMERIC_COLUMNS, missing_keys, upgrade
from .runs import Run

#: identity of a run, for --resume
KEY_COLUMNS = Run.KEY


@lru_cache(maxsize=1)
def machine() -> dict:
    cpu = platform.processor() or ""
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    import spot
    return {"machine": f"{cpu} ({os.cpu_count()} cores)", "host": platform.node(), "cpu_model": cpu,
            "cores": os.cpu_count(),
            "python_version": platform.python_version(), "spot_version": spot.version()}


def now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def _cell(v):
    if isinstance(v, (list, tuple, dict)):
        return json.dumps(v)
    if isinstance(v, float) and not math.isfinite(v):
        return "inf" if v > 0 else ("-inf" if v < 0 else "")
    if v is None:
        return ""
    return v


def appender(out: str | Path) -> "CsvAppender":
    """A :class:`CsvAppender` on ``out``, made before any run by both executors: a folder that
    cannot be made, or a file that cannot be read, is bad input (``--out``), not a crash."""
    from ..errors import InputError
    try:
        return CsvAppender(out)
    except OSError as exc:
        raise InputError(f"{out}: cannot write the table there ({exc.strerror or exc})", "out") from None


class CsvAppender:
    """Appends rows to a CSV file, one flushed line per row; new columns extend the header by
    rewriting the file once (rare: the first row fixes nearly all of them)."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        repair(self.path)
        self.columns: list[str] = []
        if self.path.exists() and self.path.stat().st_size > 0:
            with open(self.path, newline="") as fh:
                self.columns = next(csv.reader(fh), [])

    def append(self, row: dict) -> None:
        new = [k for k in row if k not in self.columns]
        if new:
            old = []
            if self.columns:  # the old rows as the text they are: nothing re-typed on the way
                with open(self.path, newline="") as fh:
                    old = list(csv.reader(fh))[1:]
            self.columns += new
            tmp = self.path.with_name(self.path.name + ".tmp")
            with open(tmp, "w", newline="") as fh:  # then renamed: a kill keeps the old table
                w = csv.writer(fh)
                w.writerow(self.columns)
                for rec in old:
                    w.writerow(rec + [""] * (len(self.columns) - len(rec)))
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, self.path)
        buf = io.StringIO()
        csv.DictWriter(buf, self.columns).writerow({k: _cell(row.get(k)) for k in self.columns})
        fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)
        try:  # one write per row: a kill leaves a whole row or a half line that repair() drops
            os.write(fd, buf.getvalue().encode())
            os.fsync(fd)
        finally:
            os.close(fd)


#: the largest results table read (bytes, uncompressed): the grid campaign's 10,000 rows are 26 MB
MAX_TABLE_BYTES = 1024 ** 3

def read(path: str | Path, where: str | None = None) -> pd.DataFrame:
    """Read a results table (a path: plain or gzip-compressed CSV; or an open text buffer,
    named ``where`` in errors), its rows of older table versions upgraded
    (:func:`columns.upgrade`); JSON columns are parsed back into lists/dicts."""
    where = where or (str(path) if isinstance(path, (str, Path)) else "results table")
    if isinstance(path, (str, Path)):
        from ..inputs import read_text_input
        path = io.StringIO(read_text_input(path, "results table", MAX_TABLE_BYTES))
    df = _upgraded(pd.read_csv(path, keep_default_na=True), where)  # an older table's rows as this version's
    for col in JSON_COLUMNS:
        if col in df.columns:
            df[col] = df[col].map(lambda s: json.loads(s) if isinstance(s, str) and s else None)
    return df


def _upgraded(df: pd.DataFrame, where: str, text: bool = False) -> pd.DataFrame:
    """:func:`columns.upgrade`, its refusal (a table version not this code's) naming the table."""
    from ..errors import InputError
    try:
        return upgrade(df, text)
    except InputError as exc:
        raise InputError(f"{where}: {exc.message}") from None


def done_keys(path: str | Path) -> set[tuple]:
    """Keys of the rows already in a table (for --resume); a table without the key columns
    (written before they were all recorded) has none."""
    return set(key_rows(path))


#: what identifies one translation across a table's rows: the formula, its semantics and the
#: automaton it gave (the letters, the map's regions, are not in the rows; the automaton's size
#: stands for them)
TRANSLATION = ("formula", "semantics", "automaton_states", "automaton_transitions")


def translation_charge(d: pd.DataFrame) -> pd.Series:
    """Per row, the time of the Spot translation its run used. A run that translated is charged
    its own time; one that reused the process's cached translation (``translation_cached``: 0 s
    in the row) is charged what that translation cost where it was computed, the largest over
    the table's uncached rows of the same :data:`TRANSLATION`, so that the order in which a
    worker ran the cases gives no encoding a free translation."""
    t = pd.to_numeric(d["translate_seconds"], errors="coerce")
    if "translation_cached" not in d.columns or not all(c in d.columns for c in TRANSLATION):
        return t
    cached = d["translation_cached"].map(lambda v: str(v).strip().lower() in ("true", "1", "1.0"))
    key = pd.Series(["|".join(map(str, v)) for v in d[list(TRANSLATION)].itertuples(index=False)], index=d.index)
    computed = t[~cached].groupby(key[~cached]).max()
    return t.where(~cached, key.map(computed)).fillna(t)


def key_rows(path: str | Path) -> dict[tuple, int]:
    """{run key: row number} of a table's rows, read as text."""
    p = Path(path)
    if not p.exists() or p.stat().st_size == 0:
        return {}
    df = pd.read_csv(p, dtype=str, keep_default_na=False)
    if missing_keys(df.columns, KEY_COLUMNS):
        return {}
    df = _upgraded(df, str(path), text=True)
    return {Run.key_of(rec): i for i, rec in enumerate(df[list(KEY_COLUMNS)].to_dict("records"))}


def drop_status(path: str | Path, status: str) -> int:
    """Remove the rows of ``status`` from a table (rewritten to a temporary file and renamed
    over it: a kill keeps the old table); returns how many were removed."""
    p = Path(path)
    if not p.exists() or p.stat().st_size == 0:
        return 0
    with open(p, newline="") as fh:
        recs = list(csv.reader(fh))
    if not recs or "status" not in recs[0]:
        return 0
    col = recs[0].index("status")
    keep = [r for r in recs[1:] if len(r) <= col or r[col] != status]
    dropped = len(recs) - 1 - len(keep)
    if dropped:
        tmp = p.with_name(p.name + ".tmp")
        with open(tmp, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerows([recs[0], *keep])
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, p)
    return dropped


def check_appendable(path: str | Path) -> None:
    """An existing table that rows may be appended to: a CSV whose header has every key
    column (the instance digest may be derived from the saved scenarios), of a table version
    this code reads. Refuses anything else (a foreign file, garbage, an older table without
    the keys, a newer table) without touching it."""
    from ..errors import TableRefused
    from ..inputs import read_text_input
    p = Path(path)
    if not p.exists() or (p.is_file() and p.stat().st_size == 0):
        return
    text = read_text_input(p, "results table")
    header = next(csv.reader(io.StringIO(text.split("\n", 1)[0])), [])
    missing = missing_keys(header, KEY_COLUMNS)
    if missing:
        raise TableRefused(path, missing)
    if "table_version" in header:
        _upgraded(pd.read_csv(io.StringIO(text), dtype=str, keep_default_na=False, usecols=["table_version"]),
                  str(path), text=True)


def prepare(path: str | Path, resume: bool, overwrite: bool) -> None:
    """The one rule for an existing table: appended to with ``resume`` (its infrastructure
    errors dropped, so that those runs run again), replaced with
    ``overwrite``, refused otherwise (one line naming the table). Call it once every other
    input has been checked: ``overwrite`` deletes the table here."""
    from ..errors import InputError, TableRefused
    p = Path(path)
    if resume and overwrite:
        raise InputError("resume (append the missing runs) or overwrite (replace the table), not both")
    exists = p.exists() and p.is_file() and p.stat().st_size > 0
    if not exists:
        return
    if overwrite:
        p.unlink()
    elif resume:
        from ..status import Status
        check_appendable(p)
        repair(p)
        drop_status(p, Status.INFRA_ERROR)  # what failed for the machine's sake runs again
    else:
        raise TableRefused(path)


def repair(path: str | Path) -> int:
    """Drop a half-written last line (a run killed while writing its row): the file is cut
    after its last complete line. Returns the number of bytes dropped."""
    p = Path(path)
    if not p.exists():
        return 0
    data = p.read_bytes()
    if not data or data.endswith(b"\n"):
        return 0
    keep = data[:data.rfind(b"\n") + 1]
    with open(p, "r+b") as fh:
        fh.truncate(len(keep))
    return len(data) - len(keep)


#: the columns a table needs for the figures and summaries (those declared numbers are checked
#: to hold numbers: :data:`columns.NUMERIC_COLUMNS`)
NEEDED_COLUMNS = ("case", "encoding", "status", "solve_seconds")


def read_checked(path: str | Path) -> pd.DataFrame:
    """A results table for the figures, every problem an InputError naming the file: not a
    regular UTF-8 file, not CSV, no rows, a needed column missing, an unknown status, a text
    where a number belongs, a plan that does not parse."""
    from ..errors import InputError
    from ..inputs import read_text_input
    from ..solvers import Status
    text = read_text_input(path, "results table", MAX_TABLE_BYTES)
    where = str(path)
    try:
        raw = pd.read_csv(io.StringIO(text), dtype=str, keep_default_na=False)
    except (pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise InputError(f"{where}: not a CSV results table ({' '.join(str(exc).split())[:120]})") from None
    missing = [c for c in NEEDED_COLUMNS if c not in raw.columns]
    if missing:
        raise InputError(f"{where}: not a results table of this tool (no column {', '.join(missing)})")
    if raw.empty:
        raise InputError(f"{where}: the table has no rows")
    bad = sorted(set(raw["status"]) - {s.value for s in Status})
    if bad:
        raise InputError(f"{where}: unknown status {bad[0]!r} (a truncated or foreign table?)")
    for col in (c for c in NUMERIC_COLUMNS if c in raw.columns):
        vals = raw[col][raw[col] != ""]
        if pd.to_numeric(vals, errors="coerce").isna().any():
            raise InputError(f"{where}: column {col} holds text where numbers belong")
    try:
        return read(io.StringIO(text), where)  # a table version it refuses names the file too
    except (ValueError, TypeError) as exc:  # a JSON column (plan, trace) that does not parse
        raise InputError(f"{where}: a plan or trace column does not parse ({exc.__class__.__name__})") from None


def write_parquet(path: str | Path) -> Path | None:
    """A Parquet copy of the CSV when pyarrow is installed; None otherwise."""
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        return None
    df = read(path)
    for col in JSON_COLUMNS:
        if col in df.columns:
            df[col] = df[col].map(lambda v: None if v is None else json.dumps(v))
    out = Path(path).with_suffix(".parquet")
    df.to_parquet(out)
    return out
