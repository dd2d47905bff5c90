"""Each episode in its own child process, so that a crash costs that episode only.

PyBullet is C code: a fault in it (a segmentation fault) kills the process it runs in. Run in
the recording process, it would end the whole recording; run in a pool, it breaks the pool and
every episode in flight. Here each episode gets a fresh forked child; a child that dies
without a result becomes an error result built by the caller's `on_crash(exit code)`.

Children die with the recording (Linux `PR_SET_PDEATHSIG`): a killed recording leaves no
orphan that would finish an episode after it is gone. They ignore Ctrl-C; the parent kills
them when it stops.
"""

from __future__ import annotations

import ctypes
import gc
import multiprocessing as mp
import os
import signal
from collections.abc import Callable, Iterable, Iterator
from multiprocessing.connection import Connection, wait
from multiprocessing.process import BaseProcess
from typing import TypeVar

Result = TypeVar("Result")

PR_SET_PDEATHSIG = 1


def _die_with_parent(parent: int) -> None:
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):  # not Linux: orphans may finish their episode
        return
    if os.getppid() != parent:  # the parent died before prctl took effect
        os._exit(1)


def _child(parent: int, send: Connection, job: Callable[[], Result]) -> None:
    # What the parent left for its garbage collector is the parent's to collect: finalizers of
    # C libraries' objects (Arrow's, PyBullet's) may not run in a forked copy (a test run
    # whose parent had written episodes itself died in the child's first collection).
    gc.freeze()
    _die_with_parent(parent)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    send.send(job())
    send.close()


def run_isolated(
    jobs: Iterable[tuple[Callable[[], Result], Callable[[int | None], Result]]],
    workers: int,
) -> Iterator[Result]:
    """Run (job, on_crash) pairs, at most `workers` at once; yield results as they end."""
    context = mp.get_context("fork")
    queue = list(jobs)
    queue.reverse()
    running: dict[int, tuple[BaseProcess, Connection, Callable[[int | None], Result]]] = {}
    try:
        while queue or running:
            while queue and len(running) < max(1, workers):
                job, on_crash = queue.pop()
                receive, send = context.Pipe(duplex=False)
                child: BaseProcess = context.Process(target=_child, args=(os.getpid(), send, job))
                child.start()
                send.close()
                running[child.sentinel] = (child, receive, on_crash)
            for sentinel in wait(list(running)):
                assert isinstance(sentinel, int)
                process, receive, on_crash = running.pop(sentinel)
                process.join()
                try:  # a closed pipe also polls as readable: only recv tells
                    result = receive.recv() if receive.poll() else on_crash(process.exitcode)
                except EOFError:
                    result = on_crash(process.exitcode)
                receive.close()
                yield result
    finally:
        for process, receive, _ in running.values():
            process.kill()
            process.join()
            receive.close()
