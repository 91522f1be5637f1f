"""A call bounded in time: run in a forked process and killed at the limit. Spot holds the
GIL in long translations, so threads cannot bound them; processes can."""
from __future__ import annotations

import multiprocessing as mp

from .errors import TranslationTimeout


def _child(conn, fn, args):
    try:
        conn.send(("ok", fn(*args)))
    except Exception as exc:  # pragma: no cover - reported to the parent
        conn.send(("error", f"{exc.__class__.__name__}: {exc}"))
    finally:
        conn.close()


def with_time_limit(fn, args, time_limit: float | None, what: str):
    """fn(*args) in a forked process, killed after ``time_limit`` seconds (TranslationTimeout);
    called directly when ``time_limit`` is None."""
    if time_limit is None:
        return fn(*args)
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(child, fn, args), daemon=True)
    proc.start()
    child.close()
    if not parent.poll(time_limit):
        proc.kill()
        proc.join()
        raise TranslationTimeout(f"Spot did not finish {what} within {time_limit:g} s")
    tag, payload = parent.recv()
    proc.join()
    if tag != "ok":
        raise RuntimeError(f"{what} failed: {payload}")
    return payload
