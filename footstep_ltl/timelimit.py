"""A call bounded in time and memory: run in a forked process and killed at the limit. Spot
holds the GIL in long translations, so threads cannot bound them; processes can."""
from __future__ import annotations

import multiprocessing as mp
import resource

from .errors import TranslationTimeout


def _vm_bytes() -> int:
    """This process's current virtual memory size (0 when /proc is not there)."""
    try:
        with open("/proc/self/statm") as fh:
            return int(fh.read().split()[0]) * resource.getpagesize()
    except (OSError, ValueError, IndexError):
        return 0


def _child(conn, fn, args, memory_limit):
    try:
        if memory_limit is not None:
            cap = _vm_bytes() + int(memory_limit)
            resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
        conn.send(("ok", fn(*args)))
    except MemoryError:
        conn.send(("memory", "out of memory"))
    except Exception as exc:  # pragma: no cover - reported to the parent
        conn.send(("error", f"{exc.__class__.__name__}: {exc}"))
    finally:
        conn.close()


def with_time_limit(fn, args, time_limit: float | None, what: str, memory_limit: int | None = None):
    """fn(*args) in a forked process, killed after ``time_limit`` seconds, its address space
    allowed to grow by ``memory_limit`` bytes (TranslationTimeout when either is hit); called
    directly when both are None."""
    if time_limit is None and memory_limit is None:
        return fn(*args)
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(child, fn, args, memory_limit), daemon=True)
    proc.start()
    child.close()
    if not parent.poll(time_limit):
        proc.kill()
        proc.join()
        raise TranslationTimeout(f"Spot did not finish {what} within {time_limit:g} s")
    try:
        tag, payload = parent.recv()
    except EOFError:  # the child died without a word: killed for its memory (C++ abort)
        tag, payload = "memory", f"the process died (exit code {proc.exitcode})"
    proc.join()
    if tag == "memory":
        raise TranslationTimeout(f"{what} exceeded its memory limit of "
                                 f"{(memory_limit or 0) / 1024 ** 3:g} GiB ({payload})")
    if tag != "ok":
        raise RuntimeError(f"{what} failed: {payload}")
    return payload
