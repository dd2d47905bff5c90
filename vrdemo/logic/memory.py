"""How close the process is to its memory limit: the third measure of a query's budget check,
beside its steps and its time (docs/rules.md, "Budgets").

Python meets an exhausted address space (``ulimit -v``, ``ulimit -d``) as a MemoryError at
whichever allocation fails, and with nothing left to allocate it may be unable to report it
(an error term, a message, a traceback all need memory): a set-at-a-time query holding its
rows outside the engine spent minutes in failing ``mmap`` calls that way. So the budget
check stops a query while there is room left to report it, at :data:`SHARE` of the limit.
Without a limit (the default) the kernel decides, and the check costs two ``getrlimit``
calls. On Linux the use is read from ``/proc/self/statm`` (a few microseconds, at the budget
check's pace, at most every :data:`EVERY` seconds); elsewhere there is no reading and no check.
"""

from __future__ import annotations

import gc
import os
import resource
from collections.abc import Iterator
from contextlib import contextmanager

SHARE = 0.9  # of the limit: the query stops here, leaving the rest to report the error
EVERY = 0.02  # seconds: the budget check reads the use at most this often
STATM = "/proc/self/statm"  # opened each time: /proc/self of a forked child is its own
PAGE = os.sysconf("SC_PAGE_SIZE") if hasattr(os, "sysconf") else 4096

# (statm field, the limit on it, what a user calls that limit)
MEASURES = (
    (0, resource.RLIMIT_AS, "address space (ulimit -v)"),
    (5, resource.RLIMIT_DATA, "data size (ulimit -d)"),
)


def over_limit() -> str | None:
    """What the process has used of which limit, when that is past :data:`SHARE` of it
    (a phrase for an error message); None while there is room, or no limit, or no reading."""
    limits = [(field, soft, name) for field, kind, name in MEASURES if (soft := _soft(kind))]
    if not limits:
        return None
    fields = _statm()
    if fields is None:
        return None
    for field, soft, name in limits:
        used = fields[field] * PAGE
        if used > SHARE * soft:
            return f"it used {_gb(used)} of the {_gb(soft)} its {name} allows"
    return None


def _soft(kind: int) -> int | None:
    soft, _ = resource.getrlimit(kind)
    return None if soft == resource.RLIM_INFINITY else soft


def _statm() -> list[int] | None:
    try:
        fd = os.open(STATM, os.O_RDONLY)
    except OSError:
        return None
    try:
        return [int(x) for x in os.read(fd, 256).split()]
    finally:
        os.close(fd)


def _gb(size: int) -> str:
    return f"{size / 1e9:.1f} GB"


@contextmanager
def collector_paused() -> Iterator[None]:
    """Python's cyclic garbage collector off for a while, back on after (as it was).

    For work that makes many tuples, lists and dicts and no reference cycles (a store's
    index over decoded terms, a set-at-a-time evaluation's rows): a collection meanwhile
    finds nothing, yet each walks every container still young, and such work sets off
    hundreds (two thirds of the time of building the recognition's indexes at 1,000
    episodes; a tenth of the CPU of bench/query.py's shapes asked in turn). Allocation still
    counts, so the collector runs soon after, as it would have."""
    if not gc.isenabled():
        yield
        return
    gc.disable()
    try:
        yield
    finally:
        gc.enable()
